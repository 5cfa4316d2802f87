// Joint velocity from joint positions (docs/controller.md "Joint velocity from positions").
//
// The LWR4's FRI sends joint angles and no joint velocity, so a position-only sensor needs
// qd estimated. The plain difference (q_k - q_{k-1}) / dt has two errors: the position
// quantisation divided by dt (0.17 rad/s for a 0.01 deg sensor at 1 kHz) and half a tick
// of acceleration (the difference is the velocity half a tick back). Over a window of N
// sample intervals, with the accelerations the model predicts from the torques that acted
// (eq. 13), the velocity at the newest sample is exact for the model:
//   q_k - q_{k-N} = sum_i (h_i qd_i + P_i),   qd_i = qd_k - W_i,   W_i = sum_{j >= i} U_j
//   =>  qd_k = (q_k - q_{k-N} - sum_i P_i + sum_i h_i W_i) / H,      H = sum_i h_i,
// where interval i lasts h_i, U_i is the model's velocity change over it and P_i its
// position change beyond h_i qd_i (integrated tick by tick from the model acceleration).
// With |q_measured - q_true| <= e_q and |qdd_true - qdd_model| <= A on every joint:
//   |qd_hat_i - qd_i| <= 2 e_q / H + A H / 2
// (the two end positions; the acceleration error weighted by (s - t_{k-N}) / H integrates
// to H / 2). N trades the first term against the second: N* = (2 / dt) sqrt(e_q / A).
// The bound enters the joint-limit rows and the energy constraint (controller.md).
#pragma once

#include <cmath>

#include "lwr/common/types.hpp"
#include "lwr/control/joint_prediction.hpp"
#include "lwr/math/finite.hpp"

namespace lwr::control {

inline constexpr int kMaxVelocityWindowTicks = 16;

struct VelocityEstimatorParams {
  bool enabled = false;                   // false: qd as the joint-state message reports it
  double position_error_rad = 0.0;        // e_q: bound on |q_measured - q_true| (half a count)
  int window_ticks = 8;                   // N: sample intervals averaged, 1..16
  double model_accel_error_rad_s2 = 2.0;  // A: bound on |qdd_true - qdd_model| per joint
  // A gap between two samples longer than this restarts the window (no estimate until the
  // next sample): the model acceleration over a long gap is not trusted.
  double max_gap_s = 0.01;
};

[[nodiscard]] inline bool valid(const VelocityEstimatorParams& p) {
  return std::isfinite(p.position_error_rad) && p.position_error_rad >= 0.0 &&
         p.window_ticks >= 1 && p.window_ticks <= kMaxVelocityWindowTicks &&
         std::isfinite(p.model_accel_error_rad_s2) && p.model_accel_error_rad_s2 >= 0.0 &&
         std::isfinite(p.max_gap_s) && p.max_gap_s > 0.0;
}

// One interval between two samples: its length, the model's velocity change U and its
// position change beyond h qd_start, P.
struct VelocityInterval {
  double h_s = 0.0;
  Vec7<double> U_rad_s = Vec7<double>::Zero();
  Vec7<double> P_rad = Vec7<double>::Zero();
};

struct VelocityEstimatorState {
  int samples = 0;  // in the window, 0..N+1; sample 0 is the oldest
  double stamp_s[kMaxVelocityWindowTicks + 1] = {};
  Vec7<double> q_rad[kMaxVelocityWindowTicks + 1];
  VelocityInterval interval[kMaxVelocityWindowTicks];  // interval i: sample i -> i + 1
  VelocityInterval open{};  // since the newest sample, integrated tick by tick
  Vec7<double> last_accel_rad_s2 = Vec7<double>::Zero();

  VelocityEstimatorState() {
    for (Vec7<double>& q : q_rad) q.setZero();  // Eigen leaves fixed vectors uninitialised
  }
};

struct VelocityEstimate {
  bool ok = false;  // false: fewer than two samples in the window
  Vec7<double> qd_rad_s = Vec7<double>::Zero();
  Vec7<double> error_bound_rad_s = Vec7<double>::Zero();
};

// The model acceleration over the coming tick (M^-1 (tau_acting - b), eq. 13) into the
// open interval: exact integration of a piecewise-constant acceleration.
inline void accumulateModelAcceleration(VelocityEstimatorState& s, const Vec7<double>& qdd_rad_s2,
                                        double dt_s) {
  VelocityInterval& o = s.open;
  advanceJointState(dt_s, qdd_rad_s2, o.P_rad, o.U_rad_s);
  o.h_s += dt_s;
  s.last_accel_rad_s2 = qdd_rad_s2;
}

// A new sample closes the open interval. Time the controller did not integrate (missed
// ticks: the drive held the last command) is filled with the last acceleration; the
// interval's length is the stamps' difference.
inline void addPositionSample(const VelocityEstimatorParams& p, VelocityEstimatorState& s,
                              double stamp_s, const Vec7<double>& q_rad) {
  const int N = p.window_ticks;
  const double h_s = s.samples > 0 ? stamp_s - s.stamp_s[s.samples - 1] : 0.0;
  if (s.samples > 0 && !(h_s > 0.0 && h_s <= p.max_gap_s)) s.samples = 0;  // restart
  if (s.samples > 0) {
    VelocityInterval closed = s.open;
    const double missing_s = h_s - closed.h_s;
    if (missing_s > 0.0) {
      closed.P_rad +=
          missing_s * closed.U_rad_s + (0.5 * missing_s * missing_s) * s.last_accel_rad_s2;
      closed.U_rad_s += missing_s * s.last_accel_rad_s2;
    }
    closed.h_s = h_s;
    if (s.samples == N + 1) {  // window full: drop the oldest sample and interval
      for (int i = 0; i < N; ++i) {
        s.stamp_s[i] = s.stamp_s[i + 1];
        s.q_rad[i] = s.q_rad[i + 1];
        if (i + 1 < N) s.interval[i] = s.interval[i + 1];
      }
      s.samples = N;
    }
    s.interval[s.samples - 1] = closed;
  }
  s.stamp_s[s.samples] = stamp_s;
  s.q_rad[s.samples] = q_rad;
  ++s.samples;
  s.open = VelocityInterval{};
}

// qd at the newest sample and its error bound (header formula).
inline VelocityEstimate estimateVelocity(const VelocityEstimatorParams& p,
                                         const VelocityEstimatorState& s) {
  VelocityEstimate e;
  if (s.samples < 2) return e;
  const int intervals = s.samples - 1;
  Vec7<double> W = Vec7<double>::Zero();  // suffix sum of U, from the newest interval back
  Vec7<double> sum = s.q_rad[intervals] - s.q_rad[0];
  double H_s = 0.0;
  for (int i = intervals - 1; i >= 0; --i) {
    const VelocityInterval& in = s.interval[i];
    W += in.U_rad_s;
    sum += in.h_s * W - in.P_rad;
    H_s += in.h_s;
  }
  e.qd_rad_s = sum / H_s;
  e.error_bound_rad_s.setConstant(2.0 * p.position_error_rad / H_s +
                                  0.5 * p.model_accel_error_rad_s2 * H_s);
  e.ok = lwr::allFinite(e.qd_rad_s);
  return e;
}

}  // namespace lwr::control
