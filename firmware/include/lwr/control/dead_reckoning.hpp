// Dead reckoning over a joint-state outage (docs/controller.md "Joint state lost"): while no
// usable joint sample arrives (invalid, non-finite, stamp not advancing, frozen), the
// controller does not know where the arm is. Holding the last valid state brakes the arm
// for joint_state_timeout_s and then holds gravity at a pose the arm has already left: an
// arm in motion keeps its kinetic energy (a 1 s freeze in motion: several J above E_lim).
// Predicting the state with the model instead (eq. 13: qdd = M^-1 (tau - b) with the torque
// that acted, q and qd advanced as the one-step prediction does) lets the damped braking act on
// where the arm is predicted to be, so it keeps removing the kinetic energy until the prediction is
// at rest.
//
// The prediction is open loop: its error grows with the model error and the outage's length
// (a payload not in the model, friction, contact), so it runs for at most max_duration_s;
// after that the command is gravity at the predicted pose. Off by default (the paper's
// controller holds the last valid state). Plain state, no heap, fixed-size loops.
#pragma once

#include <cmath>

#include "lwr/common/types.hpp"
#include "lwr/control/joint_prediction.hpp"
#include "lwr/math/finite.hpp"

namespace lwr::control {

struct DeadReckoningParams {
  bool enabled = false;
  double max_duration_s = 1.0;  // predict this long after the last valid sample at most
};

[[nodiscard]] inline bool valid(const DeadReckoningParams& p) {
  return std::isfinite(p.max_duration_s) && p.max_duration_s > 0.0 && p.max_duration_s <= 60.0;
}

// The predicted joint state, the time it has reached (controller clock) and the model at it
// (M^-1, b for the next advance, g for the hold after max_duration_s; the caller updates
// them after each advance).
struct DeadReckoningState {
  bool active = false;
  double started_s = 0.0;  // controller time of the state it started from
  double t_s = 0.0;
  Vec7<double> q_rad = Vec7<double>::Zero();
  Vec7<double> qd_rad_s = Vec7<double>::Zero();
  Mat7<double> Minv = Mat7<double>::Identity();
  Vec7<double> b = Vec7<double>::Zero();
  Vec7<double> g = Vec7<double>::Zero();
};

inline void startDeadReckoning(DeadReckoningState& s, const Vec7<double>& q_rad,
                               const Vec7<double>& qd_rad_s, const Mat7<double>& Minv,
                               const Vec7<double>& b, const Vec7<double>& g, double t_s) {
  s.active = true;
  s.started_s = t_s;
  s.t_s = t_s;
  s.q_rad = q_rad;
  s.qd_rad_s = qd_rad_s;
  s.Minv = Minv;
  s.b = b;
  s.g = g;
}

// Advance to now_s with the torque that acted since s.t_s (M^-1 and b held over the step, as
// eq. 13 holds them over a tick). False if the result is not finite (the caller stops
// predicting then).
[[nodiscard]] inline bool advanceDeadReckoning(DeadReckoningState& s,
                                               const Vec7<double>& acting_tau_Nm, double now_s) {
  const double dt_s = now_s - s.t_s;
  if (!(dt_s > 0.0)) return lwr::allFinite(s.q_rad) && lwr::allFinite(s.qd_rad_s);
  const Vec7<double> qdd = s.Minv * (acting_tau_Nm - s.b);
  advanceJointState(dt_s, qdd, s.q_rad, s.qd_rad_s);
  s.t_s = now_s;
  return lwr::allFinite(s.q_rad) && lwr::allFinite(s.qd_rad_s);
}

}  // namespace lwr::control
