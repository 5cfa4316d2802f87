// Independent kinematic oracles of the contact-point tests: where a body-frame point is at a
// posture (forward kinematics only), and its J_v and n^T J_v by central differences of it.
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

// J_v(p_body), the point's linear Jacobian, by central differences, h = 1e-6 rad (truncation
// error <= 1e-8 for the LWR4's link lengths, test_arm_bodies).
inline Mat3x7<double> linearJacobianFd(const Model<double>& model, const Vec7<double>& q, int body,
                                       const Vec3<double>& p_body) {
  constexpr double h = 1e-6;
  Mat3x7<double> J;
  for (int j = 0; j < kDof; ++j) {
    Vec7<double> qp = q, qm = q;
    qp(j) += h;
    qm(j) -= h;
    J.col(j) =
        (bodyPointAt(model, qp, body, p_body) - bodyPointAt(model, qm, body, p_body)) / (2.0 * h);
  }
  return J;
}

// n^T J_v(p_body) by the same differences.
inline Row7<double> projectedJacobianFd(const Model<double>& model, const Vec7<double>& q, int body,
                                        const Vec3<double>& p_body, const Vec3<double>& n) {
  return n.transpose() * linearJacobianFd(model, q, body, p_body);
}

}  // namespace lwr::control::test
