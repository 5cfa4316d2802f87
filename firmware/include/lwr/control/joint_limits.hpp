// Physical limits written as rows on tau through the one-tick prediction
// (paper eq. 12, 13; docs/method.md):
//   qdd = M^-1 (tau - b),  qd+ = qd + dt qdd,  q+ = q + dt qd + 1/2 dt^2 qdd.
//
// Every joint-limit row is a bound on the same linear function of tau, qdd_i =
// (M^-1 tau)_i - (M^-1 b)_i, so the velocity row (eq. 12, qd_min <= qd+ <= qd_max), the
// position row (q_min <= q+ <= q_max) and the braking row below are intersected into ONE
// two-sided row per joint: lo_i <= (M^-1 tau)_i <= hi_i, in rad/s^2 (well scaled for the
// solver; the paper's 28 one-sided rows are 7 two-sided rows here, same feasible set).
//
// Why a braking row: the one-step position row only sees 1 ms ahead, so a joint moving
// at speed towards a limit is caught when it can no longer stop (the QP turns infeasible
// or the limit is crossed). LimitMode::kBraking instead bounds the predicted velocity by
// the speed from which the joint can still stop before the limit with deceleration a_i:
//   qd+ <= sqrt(2 a (q_max - q+)),   q+ = q + dt (qd + qd+)/2   (exact for constant qdd).
// Since q+ depends on tau only through qd+, this is a scalar condition on u = qd+:
//   u^2 + a dt u - 2 a D' <= 0,  D' = q_max - q - dt qd / 2  =>
//   u <= u_max = (-a dt + sqrt(a^2 dt^2 + 8 a D')) / 2          (for D' > 0)
// and it implies q+ <= q_max. It is recursively feasible: if u_k = u_max(k) then
// u_{k+1} = u_k - a dt satisfies the next bound with equality (see tests), so a joint
// that can decelerate at a_i (a_i * M_ii + |b_i| within tau_max) never makes the QP
// infeasible through its limit rows. When D' <= 0 the bound is
// u_max = max(2 D'/dt, -a dt + return_gain D'): on the last tick of a stop (tiny D') this
// is the exact one-step condition q+ <= q_max (needs at most ~2 a, so choose a_i at most
// half of what the joint can really do); after a real overshoot (a fault) it asks to move
// back at a speed that grows with the overshoot. The lower limit is the mirror image.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>

#include "lwr/common/status.hpp"
#include "lwr/common/types.hpp"
#include "lwr/control/tick_dynamics.hpp"
#include "lwr/math/finite.hpp"
#include "lwr/model/robot_params.hpp"

namespace lwr::control {

enum class LimitMode : std::uint8_t {
  kOneStep = 0,  // paper eq. 12: q+ and qd+ within limits (one tick ahead)
  kBraking = 1,  // velocity rows tightened by the braking-distance bound above (default)
};

struct JointLimitParams {
  Vec7<double> q_min_rad, q_max_rad, qd_max_rad_s, tau_max_Nm;
  Vec7<double> brake_decel_rad_s2;  // a_i in the braking bound
  double return_gain_1_s = 10.0;    // speed back into range per rad of overshoot (kBraking)
  LimitMode mode = LimitMode::kBraking;
  // The command may be held (repeated by the drive) for this many more ticks
  // (command_timing.hpp hold_ticks): qd after each of the 1..H+1 ticks of the same qdd
  // stays within qd_max. 0: one tick (the paper's eq. 12). Controller::configure sets it
  // from ControllerConfig::command_timing.hold_ticks.
  int velocity_hold_ticks = 0;
};

// Limits from the generated robot table (robot_params.hpp is the single source).
inline JointLimitParams defaultJointLimits() {
  JointLimitParams p;
  for (int i = 0; i < kDof; ++i) {
    p.q_min_rad(i) = robot_params::joints[i].position_min_rad;
    p.q_max_rad(i) = robot_params::joints[i].position_max_rad;
    p.qd_max_rad_s(i) = robot_params::joints[i].velocity_max_rad_s;
    p.tau_max_Nm(i) = robot_params::joints[i].torque_max_Nm;
  }
  // Conservative deceleration: well inside what tau_max gives on the proximal joints
  // (~176 N.m / ~3.5 kg.m^2 ~ 50 rad/s^2 minus gravity); wrist joints are lighter.
  p.brake_decel_rad_s2 << 10.0, 10.0, 15.0, 15.0, 20.0, 20.0, 20.0;
  return p;
}

// Largest predicted velocity qd+ [rad/s] compatible with braking before a limit that is
// `dist_rad` = q_max - q ahead (sign convention: moving towards the limit is positive).
inline double brakingVelocityBound(double dist_rad, double qd_rad_s, double dt_s, double a_rad_s2,
                                   double return_gain_1_s) {
  const double d_prime = dist_rad - 0.5 * dt_s * qd_rad_s;
  if (d_prime <= 0.0) {
    // Last tick of a stop (|D'| < dt qd / 2): q+ <= q_max needs u <= 2 D' / dt, which
    // costs at most ~2 a of deceleration. A real overshoot (after a fault): come back
    // slowly, at most a dt + return_gain |D'| per tick.
    return std::fmax(2.0 * d_prime / dt_s, -a_rad_s2 * dt_s + return_gain_1_s * d_prime);
  }
  const double adt = a_rad_s2 * dt_s;
  return 0.5 * (-adt + std::sqrt(adt * adt + 8.0 * a_rad_s2 * d_prime));
}

// How far the joint state the rows are written from may be from the true one (per joint):
// zero for a measured state; the velocity estimator's bounds for one estimated from the
// positions (velocity_estimator.hpp).
struct JointStateUncertainty {
  Vec7<double> q_rad = Vec7<double>::Zero();
  Vec7<double> qd_rad_s = Vec7<double>::Zero();
};

// A held command (command_timing.hpp hold_ticks = H): the same qdd may act for j = 1..H+1
// ticks, so qd + j dt qdd must stay within +-qd_max for j = 2..H+1 as well. Only the
// velocity limit is carried over the held ticks (the braking bound is the first tick's,
// docs/controller.md "Command timing"). Where no qdd within the one-tick bounds keeps every
// held velocity within the limit (a joint moving fast right at its position limit, or
// beyond qd_max), the one-tick bounds stay: the position limit comes first.
// (+-qd_max - qd) / (j dt) is monotone in j, so its extremes over j = 2..H+1 are at the two
// ends: no loop (a loop here made aarch64 GCC 12's vectoriser fail with an internal error).
inline void heldVelocityBounds(const JointLimitParams& p, int i, double qd_down, double qd_up,
                               double dt_s, double& lo, double& hi) {
  const int last = p.velocity_hold_ticks + 1;
  if (last < 2) return;
  const double qd_max = p.qd_max_rad_s(i);
  const double t_first_s = 2 * dt_s, t_last_s = last * dt_s;
  const double lo_held =
      std::fmax(lo, std::fmax((-qd_max - qd_down) / t_first_s, (-qd_max - qd_down) / t_last_s));
  const double hi_held =
      std::fmin(hi, std::fmin((qd_max - qd_up) / t_first_s, (qd_max - qd_up) / t_last_s));
  if (lo_held <= hi_held) {
    lo = lo_held;
    hi = hi_held;
  }
}

// Bounds lo <= qdd <= hi [rad/s^2] implied by the joint limits at state (q, qd), for every
// true state within u of it. Both bounds on qd+ = qd + dt qdd, and the room to a limit,
// shrink as the true qd grows towards that limit, so the worst case is the end of the
// interval closest to the limit: hi at q + u.q, qd + u.qd, lo at q - u.q, qd - u.qd. When
// the uncertainty leaves no qdd for every state (lo > hi: a joint held at its limit), the
// middle is taken, as the braking bound does for a degenerate range.
inline void jointAccelerationBounds(const JointLimitParams& p, const Vec7<double>& q,
                                    const Vec7<double>& qd, double dt_s,
                                    const JointStateUncertainty& u, Vec7<double>& lo,
                                    Vec7<double>& hi) {
  for (int i = 0; i < kDof; ++i) {
    const double qd_up = qd(i) + u.qd_rad_s(i), qd_down = qd(i) - u.qd_rad_s(i);
    const double room_up = p.q_max_rad(i) - q(i) - u.q_rad(i);
    const double room_down = q(i) - p.q_min_rad(i) - u.q_rad(i);
    double v_hi = p.qd_max_rad_s(i), v_lo = -p.qd_max_rad_s(i);
    if (p.mode == LimitMode::kBraking) {
      const double a = p.brake_decel_rad_s2(i);
      v_hi = std::fmin(v_hi, brakingVelocityBound(room_up, qd_up, dt_s, a, p.return_gain_1_s));
      v_lo =
          std::fmax(v_lo, -brakingVelocityBound(room_down, -qd_down, dt_s, a, p.return_gain_1_s));
      if (v_lo > v_hi) v_lo = v_hi = 0.5 * (v_lo + v_hi);  // only if the range is degenerate
    }
    lo(i) = (v_lo - qd_down) / dt_s;
    hi(i) = (v_hi - qd_up) / dt_s;
    if (p.mode == LimitMode::kOneStep) {
      const double k = 2.0 / (dt_s * dt_s);
      lo(i) = std::fmax(lo(i), k * (-room_down - dt_s * qd_down));
      hi(i) = std::fmin(hi(i), k * (room_up - dt_s * qd_up));
    }
    const bool uncertain = u.q_rad(i) > 0.0 || u.qd_rad_s(i) > 0.0;
    if (uncertain && lo(i) > hi(i)) lo(i) = hi(i) = 0.5 * (lo(i) + hi(i));
    heldVelocityBounds(p, i, qd_down, qd_up, dt_s, lo(i), hi(i));
  }
}

// The measured state (no uncertainty).
inline void jointAccelerationBounds(const JointLimitParams& p, const Vec7<double>& q,
                                    const Vec7<double>& qd, double dt_s, Vec7<double>& lo,
                                    Vec7<double>& hi) {
  jointAccelerationBounds(p, q, qd, dt_s, JointStateUncertainty{}, lo, hi);
}

// The 7 joint-limit rows on tau: lbA <= A tau <= ubA with A = M^-1 and
// lbA = lo + M^-1 b, ubA = hi + M^-1 b (units rad/s^2). Also the torque box.
struct JointLimitRows {
  Mat7<double> A = Mat7<double>::Identity();
  Vec7<double> lbA = Vec7<double>::Zero(), ubA = Vec7<double>::Zero();
  Vec7<double> tau_lb = Vec7<double>::Zero(), tau_ub = Vec7<double>::Zero();
};

[[nodiscard]] inline Status jointLimitRows(const JointLimitParams& p, const TickDynamics& dyn,
                                           const JointStateUncertainty& u, JointLimitRows& rows) {
  const double dt_s = dyn.dt_s;
  if (!(dt_s > 0.0) || !lwr::allFinite(dyn.q_rad) || !lwr::allFinite(dyn.qd_rad_s) ||
      !lwr::allFinite(dyn.Minv) || !lwr::allFinite(dyn.b) || !lwr::allFinite(u.q_rad) ||
      !lwr::allFinite(u.qd_rad_s))
    return Status::kNonFiniteInput;
  Vec7<double> lo, hi;
  jointAccelerationBounds(p, dyn.q_rad, dyn.qd_rad_s, dt_s, u, lo, hi);
  const Vec7<double> minv_b = dyn.Minv * dyn.b;
  rows.A = dyn.Minv;
  rows.lbA = lo + minv_b;
  rows.ubA = hi + minv_b;
  rows.tau_lb = -p.tau_max_Nm;
  rows.tau_ub = p.tau_max_Nm;
  return Status::kOk;
}

[[nodiscard]] inline Status jointLimitRows(const JointLimitParams& p, const TickDynamics& dyn,
                                           JointLimitRows& rows) {
  return jointLimitRows(p, dyn, JointStateUncertainty{}, rows);
}

// One-tick prediction (eq. 13), for checks and tests.
struct Prediction {
  Vec7<double> qdd, qd_next, q_next;
};
inline Prediction predict(const Vec7<double>& q, const Vec7<double>& qd, const Mat7<double>& Minv,
                          const Vec7<double>& b, const Vec7<double>& tau, double dt_s) {
  Prediction r;
  r.qdd = Minv * (tau - b);
  r.qd_next = qd + dt_s * r.qdd;
  r.q_next = q + dt_s * qd + 0.5 * dt_s * dt_s * r.qdd;
  return r;
}

}  // namespace lwr::control
