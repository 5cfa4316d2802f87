// Cartesian acceleration task (paper eq. 10, 11, 16; docs/method.md).
//
//   xdd_c = xdd* + K_d (xd* - xd) + K_p e(X*, X)                          (eq. 11)
//   g(tau) = xdd_c - (J M^-1 (tau - b) + Jdot qd)                          (eq. 10)
//   minimise ||g(tau)||^2_Qt + eps ||tau - tau_ref||^2_Qr                  (eq. 16)
//
// The paper regularises towards tau_ref = 0. A 7-DOF arm with a 6-D task has a
// one-dimensional null space that the task cost does not see, so the regulariser alone
// decides the self-motion; tau_ref = g(q) - D_null qd (damped gravity compensation)
// makes that self-motion damped instead of "minimum torque". The choice is a config
// switch (ControllerConfig::regularize_to_damped_gravity); tau_ref = 0 is the paper's.
//
// Errors: position e_p = p* - p; orientation e_o = 1/2 sum_i r_i x r_i* (r_i, r_i* the
// columns of R, R*; Luh-Walker-Paul). For R* = Exp([phi]x) R with small phi (base frame)
// e_o = phi + O(|phi|^2); for large errors |e_o| = sin(angle) saturates, which is what a
// PD on orientation wants (no discontinuity at angle = pi).
#pragma once

#include "lwr/common/status.hpp"
#include "lwr/common/types.hpp"
#include "lwr/control/tick_dynamics.hpp"
#include "lwr/control/trajectory.hpp"
#include "lwr/math/finite.hpp"

namespace lwr::control {

// Diagonal task gains (linear first, then angular).
struct TaskGains {
  Vec6<double> kp = (Vec6<double>() << 400, 400, 400, 400, 400, 400).finished();  // 1/s^2
  Vec6<double> kd = (Vec6<double>() << 40, 40, 40, 40, 40, 40).finished();        // 1/s
};

// 6-D pose error (e_p [m], e_o [rad-like]) of `actual` with respect to `desired`.
inline Vec6<double> poseError(const Pose<double>& desired, const Pose<double>& actual) {
  Vec6<double> e;
  e.head<3>() = desired.p - actual.p;
  Vec3<double> eo = Vec3<double>::Zero();
  for (int i = 0; i < 3; ++i) eo += actual.R.col(i).cross(desired.R.col(i));
  e.tail<3>() = 0.5 * eo;
  return e;
}

// eq. 11: commanded Cartesian acceleration. x_dot is the measured twist J qd.
[[nodiscard]] inline Status taskAcceleration(const TrajectorySample& ref,
                                             const Pose<double>& actual, const Vec6<double>& x_dot,
                                             const TaskGains& gains, Vec6<double>& xdd_c) {
  const Vec6<double> e = poseError(ref.pose, actual);
  xdd_c = ref.acceleration + gains.kd.cwiseProduct(ref.velocity - x_dot) + gains.kp.cwiseProduct(e);
  return lwr::allFinite(xdd_c) ? Status::kOk : Status::kNonFiniteInput;
}

// Weights of eq. 16: diagonals of Qt (6) and Qr (7), and eps.
struct TaskWeights {
  Vec6<double> Qt = Vec6<double>::Ones();
  double epsilon = 1e-3;
  Vec7<double> Qr = Vec7<double>::Ones();
};

// eq. 16 written as the QP objective 1/2 tau^T H tau + f^T tau (+ const) over tau (7):
// with A = J M^-1 and r = xdd_c + A b - Jdot qd, g = r - A tau, so
//   H = 2 (A^T Qt A + eps Qr),   f = -2 (A^T Qt r + eps Qr tau_ref).
[[nodiscard]] inline Status taskCost(const TickDynamics& dyn, const TaskWeights& w,
                                     const Vec6<double>& xdd_c, const Vec7<double>& tau_ref,
                                     Mat7<double>& H, Vec7<double>& f) {
  const Mat6x7<double> A = dyn.J_ee * dyn.Minv;
  const Vec6<double> r = xdd_c + A * dyn.b - dyn.Jdot_qd_ee;
  const Mat6x7<double> QA = w.Qt.asDiagonal() * A;
  H.noalias() = 2.0 * (A.transpose() * QA);
  H.diagonal() += 2.0 * w.epsilon * w.Qr;
  H = 0.5 * (H + H.transpose()).eval();  // exact symmetry for the solver
  f.noalias() = -2.0 * (QA.transpose() * r);
  f -= 2.0 * w.epsilon * w.Qr.cwiseProduct(tau_ref);
  return (lwr::allFinite(H) && lwr::allFinite(f)) ? Status::kOk : Status::kNonFiniteInput;
}

// The task residual g(tau) itself (for tests and logs).
inline Vec6<double> taskResidual(const TickDynamics& dyn, const Vec6<double>& xdd_c,
                                 const Vec7<double>& tau) {
  return xdd_c - (dyn.J_ee * (dyn.Minv * (tau - dyn.b)) + dyn.Jdot_qd_ee);
}

}  // namespace lwr::control
