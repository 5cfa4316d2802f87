// Trajectory time scaling (a reference governor; docs/controller.md "Time scaling").
//
// The way-point trajectory x*(s) is sampled at a phase s [s of trajectory time] instead
// of the controller clock t, with rate r = ds/dt in [0, 1]. By the chain rule
//   xdot* = x'(s) r,   xddot* = x''(s) r^2 + x'(s) rdot                      (TS-1)
// (x' and x'' are the trajectory's own velocity and acceleration at s; the same holds
// for the angular velocity and acceleration of the geodesic orientation: both are
// linear in the minimum-jerk scaling's derivatives, trajectory.hpp).
//
// Why: with the energy constraint binding, a time-indexed reference runs away from the
// robot (the constraint holds the robot back: 0.15 m tracking error in scenario C), so
// the task is not "completed, slower" but tracked badly. The governor lowers the rate
// when the tracking position error grows beyond error_start_m (r_target = 1 below,
// falling linearly to rate_min at error_stop_m): the reference waits for the robot, and
// the cycle takes longer instead.
//
// Smoothness: r follows r_target through a critically damped second-order filter
//   rddot = omega^2 (r_target - r) - 2 omega rdot,
// integrated semi-implicitly, with rdot clamped to [-max_rate_decrease, max_rate_increase]
// (bounded recovery rate) and r to [0, 1]. r and rdot are continuous states, so s is C^2
// in t and (TS-1) is continuous wherever x*(s) is C^2: the feed-forward never jumps.
// With r = 1, rdot = 0 (disabled, or r_target = 1 at rest) the sampled reference is the
// untimed one.
#pragma once

#include <cmath>

namespace lwr::control {

struct TimeScalingParams {
  bool enabled = false;                // off: the reference is time-indexed (r = 1)
  double error_start_m = 0.005;        // tracking position error where slowing starts
  double error_stop_m = 0.03;          // error where the rate reaches rate_min
  double rate_min = 0.0;               // lowest rate r in [0, 1)
  double omega_1_s = 20.0;             // bandwidth of the rate filter
  double max_rate_decrease_1_s = 4.0;  // |rdot| bound when slowing down
  double max_rate_increase_1_s = 1.0;  // rdot bound when recovering
};

[[nodiscard]] inline bool valid(const TimeScalingParams& p) {
  return std::isfinite(p.error_start_m) && std::isfinite(p.error_stop_m) &&
         std::isfinite(p.rate_min) && std::isfinite(p.omega_1_s) &&
         std::isfinite(p.max_rate_decrease_1_s) && std::isfinite(p.max_rate_increase_1_s) &&
         p.error_start_m >= 0.0 && p.error_stop_m > p.error_start_m && p.rate_min >= 0.0 &&
         p.rate_min < 1.0 && p.omega_1_s > 0.0 && p.max_rate_decrease_1_s > 0.0 &&
         p.max_rate_increase_1_s > 0.0;
}

// r_target from the tracking position error [m]: 1 below error_start, linear down to
// rate_min at error_stop, rate_min beyond (continuous in the error). Non-finite: rate_min.
inline double rateTarget(const TimeScalingParams& p, double position_error_m) {
  if (!std::isfinite(position_error_m)) return p.rate_min;
  if (position_error_m <= p.error_start_m) return 1.0;
  if (position_error_m >= p.error_stop_m) return p.rate_min;
  const double u = (position_error_m - p.error_start_m) / (p.error_stop_m - p.error_start_m);
  return 1.0 - u * (1.0 - p.rate_min);
}

// The phase clock: s (trajectory time on the controller clock's scale), r, rdot.
class PhaseClock {
 public:
  void reset(double t0_s) {
    phase_s_ = t0_s;
    rate_ = 1.0;
    rate_dot_ = 0.0;
  }
  double phase() const { return phase_s_; }
  double rate() const { return rate_; }
  double rateDot() const { return rate_dot_; }

  // Advance by dt_s [s] towards r_target. dt_s <= 0 or non-finite: no change.
  void advance(const TimeScalingParams& p, double r_target, double dt_s) {
    if (!(dt_s > 0.0) || !std::isfinite(dt_s)) return;
    if (!std::isfinite(r_target)) r_target = p.rate_min;
    r_target = std::fmin(std::fmax(r_target, 0.0), 1.0);
    // Phase first with the current rate (trapezoid with the new rate below would need
    // the future rate; the error is O(dt^2 rdot) and s stays monotone).
    phase_s_ += dt_s * rate_;
    const double w = p.omega_1_s;
    double rdd = w * w * (r_target - rate_) - 2.0 * w * rate_dot_;
    double rd = rate_dot_ + dt_s * rdd;
    rd = std::fmin(std::fmax(rd, -p.max_rate_decrease_1_s), p.max_rate_increase_1_s);
    double r = rate_ + dt_s * rd;
    if (r >= 1.0) {
      r = 1.0;
      if (rd > 0.0) rd = 0.0;
    } else if (r <= 0.0) {
      r = 0.0;
      if (rd < 0.0) rd = 0.0;
    }
    rate_ = r;
    rate_dot_ = rd;
  }

 private:
  double phase_s_ = 0.0;
  double rate_ = 1.0;
  double rate_dot_ = 0.0;
};

}  // namespace lwr::control
