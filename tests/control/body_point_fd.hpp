// Independent kinematic oracles of the contact-point tests: where a body-frame point is at a
// posture (forward kinematics only), and n^T J_v of that point by central differences of it.
#pragma once

#include <limits>

#include "lwr/common/types.hpp"
#include "lwr/model/algorithms.hpp"
#include "lwr/model/model.hpp"

namespace lwr::control::test {

// Base-frame position of the body-frame point p_body on `body` (0..7) at q; NaN if the
// forward kinematics refuses q.
inline Vec3<double> bodyPointAt(const Model<double>& model, const Vec7<double>& q, int body,
                                const Vec3<double>& p_body) {
  Data<double> d;
  if (!ok(forwardKinematics(model, d, q)))
    return Vec3<double>::Constant(std::numeric_limits<double>::quiet_NaN());
  return d.body_pose[body].p + d.body_pose[body].R * p_body;
}

// n^T J_v(p_body) by central differences, h = 1e-6 rad (truncation error <= 1e-8 for the
// LWR4's link lengths, test_arm_bodies).
inline Row7<double> projectedJacobianFd(const Model<double>& model, const Vec7<double>& q, int body,
                                        const Vec3<double>& p_body, const Vec3<double>& n) {
  constexpr double h = 1e-6;
  Row7<double> J;
  for (int j = 0; j < kDof; ++j) {
    Vec7<double> qp = q, qm = q;
    qp(j) += h;
    qm(j) -= h;
    J(j) = n.dot(bodyPointAt(model, qp, body, p_body) - bodyPointAt(model, qm, body, p_body)) /
           (2 * h);
  }
  return J;
}

}  // namespace lwr::control::test
