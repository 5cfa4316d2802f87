// Online estimate of an unknown payload mass at the tool (model error "payload 0-3 kg
// unknown to the controller"; docs/controller.md "Payload estimation").
//
// Model. A point mass m rigidly attached to link_7 at p (com_m, link_7 frame) adds to the
// rigid-body dynamics of the nominal arm (eq. 13: M qdd + b = tau)
//   M' = M + m J_p^T J_p,   b' = b + m J_p^T (Jdot_p qd - g_vec),
// J_p the 3x7 linear Jacobian of p, g_vec the gravity vector (0, 0, -9.81) m/s^2. Hence the
// residual of the NOMINAL model over one tick is linear in m:
//   r = tau_{k-1} - M (qd_k - qd_{k-1}) / dt - b  =  m y,
//   y = J_p^T (a_p - g_vec),   a_p = J_p qdd + Jdot_p qd   (the payload's acceleration),
// i.e. y is the joint torque per kilogram needed to carry and accelerate the point.
// Estimator: exponentially weighted least squares on m (scalar regression r = m y):
//   N <- N + a (y^T r - N),  D <- D + a (y^T y - D),  a = dt / (T + dt)  (first-order
//   low pass with time constant T on both moments),  m_raw = N / D,
// then m_hat moves towards clamp(m_raw, 0, m_max) by at most max_rate * dt per tick.
// The gravity part of y (|J_p^T g_vec| ~ 1-5 N m/kg in the workspace) dominates, so the
// estimate is excited whenever the tool point is not above the base axis.
//
// Limitations (stated): any unmodelled torque that projects on y is read as payload:
// contact forces (hence the freeze rule below, decided by the caller), joint friction,
// link mass errors, actuator saturation/lag (tau_{k-1} is the COMMAND, not the applied
// torque), a payload COM other than com_m (the estimate is then an effective mass). The
// finite-difference acceleration amplifies joint-velocity noise (the low pass averages
// it; it is unbiased only if the noise is). Clamping to [0, m_max] bounds the damage of
// any of these to the rated payload range.
//
// POD state + free functions; no heap, no exceptions, bounded (no loops but the 7x7
// products).
#pragma once

#include <cmath>

#include "lwr/common/status.hpp"
#include "lwr/common/types.hpp"
#include "lwr/math/finite.hpp"
#include "lwr/model/algorithms.hpp"
#include "lwr/model/model.hpp"

namespace lwr::control {

struct PayloadEstimatorParams {
  bool enabled = false;                       // off: m_hat = 0, nominal model (paper)
  Vec3<double> com_m = Vec3<double>::Zero();  // payload COM point in the link_7 frame
  double time_constant_s = 0.2;               // T of the least-squares low pass
  double max_rate_kg_s = 10.0;                // |d m_hat / dt| bound
  double freeze_distance_m = 0.1;             // obstacle closer (d used): do not learn
  double min_excitation_Nm_kg = 0.5;          // sqrt(D) below: do not update m_hat
  bool add_inertia = true;                    // also M += m_hat J_p^T J_p (prediction)
};

[[nodiscard]] inline bool valid(const PayloadEstimatorParams& p) {
  return lwr::allFinite(p.com_m) && p.com_m.norm() < 1.0 && std::isfinite(p.time_constant_s) &&
         p.time_constant_s > 0.0 && std::isfinite(p.max_rate_kg_s) && p.max_rate_kg_s > 0.0 &&
         std::isfinite(p.freeze_distance_m) && p.freeze_distance_m >= 0.0 &&
         std::isfinite(p.min_excitation_Nm_kg) && p.min_excitation_Nm_kg > 0.0;
}

struct PayloadEstimatorState {
  double m_hat_kg = 0.0;  // current estimate, in [0, m_max]
  double num = 0.0;       // low-passed y^T r, N^2 m^2 / kg
  double den = 0.0;       // low-passed y^T y, N^2 m^2 / kg^2
  bool primed = false;    // the moments hold at least one sample
  bool frozen = false;    // the last update was frozen (or skipped)
};

inline void resetPayloadEstimator(PayloadEstimatorState& s) { s = PayloadEstimatorState{}; }

// The payload point's terms at the current model state: J_p (3x7, base frame) and
// Jdot_p qd (m/s^2) of com_m on link_7.
struct PayloadPoint {
  Mat3x7<double> J_p = Mat3x7<double>::Zero();
  Vec3<double> jdot_qd_m_s2 = Vec3<double>::Zero();
};

// Needs updateModel on data; `chain`: pointBiasChain at the same state.
[[nodiscard]] inline Status payloadPointTerms(const Model<double>& model, const Data<double>& data,
                                              const PointBiasChain<double>& chain,
                                              const Vec3<double>& com_m, PayloadPoint& point) {
  Vec6<double> jd6;
  Status st = pointLinearJacobian(model, data, kDof, com_m, point.J_p);
  if (!ok(st)) return st;
  st = pointJdotQdot(data, chain, kDof, com_m, jd6);
  if (!ok(st)) return st;
  point.jdot_qd_m_s2 = jd6.head<3>();
  return Status::kOk;
}

// The same at qd (its own pointBiasChain).
[[nodiscard]] inline Status payloadPointTerms(const Model<double>& model, const Data<double>& data,
                                              const Vec3<double>& com_m, const Vec7<double>& qd,
                                              PayloadPoint& point) {
  PointBiasChain<double> chain;
  const Status st = pointBiasChain(model, data, qd, chain);
  if (!ok(st)) return st;
  return payloadPointTerms(model, data, chain, com_m, point);
}

// One tick of the NOMINAL model (M, b at tick k) and the previous command tau_prev applied
// over [k-1, k] of length dt_s, from qd_prev to qd.
struct PayloadSample {
  const Mat7<double>& M;
  const Vec7<double>& b;
  const Vec7<double>& qd;
  const Vec7<double>& qd_prev;
  const Vec7<double>& tau_prev;
  double dt_s;
};

// Residual r and regressor y of one tick (see the header comment).
[[nodiscard]] inline Status payloadResidual(const PayloadSample& s, const PayloadPoint& point,
                                            const Vec3<double>& gravity_m_s2, Vec7<double>& r,
                                            Vec7<double>& y) {
  if (!(std::isfinite(s.dt_s) && s.dt_s > 0.0)) return Status::kInvalidArgument;
  if (!lwr::allFinite(s.M) || !lwr::allFinite(s.b) || !lwr::allFinite(point.J_p) ||
      !lwr::allFinite(point.jdot_qd_m_s2) || !lwr::allFinite(gravity_m_s2) ||
      !lwr::allFinite(s.qd) || !lwr::allFinite(s.qd_prev) || !lwr::allFinite(s.tau_prev))
    return Status::kNonFiniteInput;
  const Vec7<double> qdd = (s.qd - s.qd_prev) / s.dt_s;
  const Vec3<double> a_p = point.J_p * qdd + point.jdot_qd_m_s2;
  const Vec7<double> rr = s.tau_prev - s.M * qdd - s.b;
  const Vec7<double> yy = point.J_p.transpose() * (a_p - gravity_m_s2);
  if (!lwr::allFinite(rr) || !lwr::allFinite(yy)) return Status::kNonFiniteInput;
  r = rr;
  y = yy;
  return Status::kOk;
}

// One estimator tick. freeze: do not learn this tick (obstacle close, contact suspected,
// joint state not trusted; decided by the caller): the estimate is held. Non-finite input
// or invalid parameters: the state is left unchanged and an error returned (the caller
// keeps using the held estimate). m_max_kg: the rated payload (clamp).
[[nodiscard]] inline Status updatePayloadEstimate(const PayloadEstimatorParams& p, double m_max_kg,
                                                  double dt_s, const Vec7<double>& r,
                                                  const Vec7<double>& y, bool freeze,
                                                  PayloadEstimatorState& s) {
  if (!valid(p) || !(std::isfinite(m_max_kg) && m_max_kg >= 0.0) ||
      !(std::isfinite(dt_s) && dt_s > 0.0))
    return Status::kInvalidArgument;
  if (!lwr::allFinite(r) || !lwr::allFinite(y)) return Status::kNonFiniteInput;
  const double yr = y.dot(r), yy = y.squaredNorm();
  if (!std::isfinite(yr) || !std::isfinite(yy)) return Status::kNonFiniteInput;
  s.frozen = freeze;
  if (freeze) return Status::kOk;
  const double a = dt_s / (p.time_constant_s + dt_s);
  if (!s.primed) {
    s.num = yr;
    s.den = yy;
    s.primed = true;
  } else {
    s.num += a * (yr - s.num);
    s.den += a * (yy - s.den);
  }
  const double e = p.min_excitation_Nm_kg;
  if (!(s.den >= e * e)) return Status::kOk;  // not excited: hold
  double target = s.num / s.den;
  target = std::fmin(std::fmax(target, 0.0), m_max_kg);
  const double step = p.max_rate_kg_s * dt_s;
  const double delta = std::fmin(std::fmax(target - s.m_hat_kg, -step), step);
  s.m_hat_kg = std::fmin(std::fmax(s.m_hat_kg + delta, 0.0), m_max_kg);
  return Status::kOk;
}

// The estimated payload added to the nominal model at this tick (gravity, bias and
// inertia of the point mass, see the header comment): g += m J_p^T (-g_vec),
// b += m J_p^T (Jdot_p qd - g_vec), M += m J_p^T J_p (if add_inertia).
inline void addPayloadToModel(double m_kg, const PayloadPoint& point,
                              const Vec3<double>& gravity_m_s2, bool add_inertia,
                              Data<double>& data) {
  if (!(m_kg > 0.0)) return;
  const Mat3x7<double>& J_p = point.J_p;
  data.g += m_kg * (J_p.transpose() * (-gravity_m_s2));
  data.b += m_kg * (J_p.transpose() * (point.jdot_qd_m_s2 - gravity_m_s2));
  if (add_inertia) data.M += m_kg * (J_p.transpose() * J_p);
}

}  // namespace lwr::control
