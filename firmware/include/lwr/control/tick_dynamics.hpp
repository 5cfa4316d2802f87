// One tick's dynamics, built once after the model update (and the payload terms) and
// passed by const reference to every building block of the QP: joint state, M (with the
// payload estimate), its Cholesky factor L, M^-1, b, g, the tool pose, the task Jacobian J
// and Jdot qd at the tool point, the tick length. A view on storage owned by the caller (Data, the
// controller's M^-1): it is valid while that storage is not written, i.e. for the rest of
// the tick (docs/architecture.md §1).
#pragma once

#include "lwr/common/types.hpp"

namespace lwr::control {

struct TickDynamics {
  const Vec7<double>& q_rad;
  const Vec7<double>& qd_rad_s;
  const Mat7<double>& M;           // joint-space inertia (+ payload, eq. 13), kg m^2
  const Mat7<double>& L;           // lower Cholesky factor, M = L L^T
  const Mat7<double>& Minv;        // M^-1
  const Vec7<double>& b;           // C(q, qd) qd + g(q) (+ payload), N m
  const Vec7<double>& g;           // g(q) (+ payload), N m
  const Pose<double>& ee_pose;     // tool point frame in the base frame
  const Mat6x7<double>& J_ee;      // task Jacobian at the tool point (linear rows first)
  const Vec6<double>& Jdot_qd_ee;  // Jdot qd at the tool point, m/s^2, rad/s^2
  double dt_s;                     // the one-step prediction's horizon (eq. 13, 14)
  double payload_in_M_kg;          // payload estimate already in M (0: nominal M)
};

}  // namespace lwr::control
