// Filter of the measured obstacle position (noisy distance sensor, docs/reliability.md §3) and the
// distance margin that bounds its error (docs/controller.md "Obstacle position filter").
//
// Why: a noisy obstacle position moves the closest point C and the normal n of
// eq. 2, 3 every tick; m_eq and the direction of the energy row (eq. 14, 15) then jump tick
// to tick and the arm chatters against a limit that changes direction (docs/reliability.md
// section 3). A distance margin alone cannot bound that; a low-pass of the position can,
// provided the margin also covers the filter's lag.
//
// Filter (per fresh sample, h = stamp - previous stamp > 0, alpha = min(1, h / tau_f)):
//   predict  p- = p^ + h u            (u: measured obstacle velocity when the message has
//                                      one, else 0)
//   correct  p^ = p- + alpha (z - p-)  (z: measured point: sphere/box centre, capsule ends)
// (Re)initialised to the measurement (p^ = z) on the first sample, after a gap longer than
// the reinit time, and when the shape or its size (radius, half extents) changes.
//
// Error of the estimate, e = p_true - p^, per axis: e_k = (1 - alpha)(e_{k-1} + h (v - u))
// - alpha w_k, with w the position noise (white, per-axis sigma, stated) and v the true mean
// velocity over the sample interval. Split into a noise part (variance P, 3 sigma margin)
// and a bounded lag part L:
//  * noise: P_k = (1 - alpha)^2 (P_{k-1} + h^2 sigma_v^2) + alpha^2 sigma^2, P = sigma^2
//    right after (re)initialisation (exact for white position noise and, when the velocity
//    is used, white velocity noise of per-axis sigma_v, independent). Without velocity
//    noise and for constant alpha it converges to sigma^2 alpha / (2 - alpha) (geometric
//    series), never above sigma^2.
//  * lag: with |v - E[u]| <= v_e, L_k = (1 - alpha)(L_{k-1} + h v_e) bounds the rest of the
//    error at every sample (induction), L = 0 after (re)initialisation; it never exceeds
//    v_e tau_f for ANY sample spacing: (1 - h/tau)(v_e tau + h v_e) = v_e (tau - h^2/tau)
//    <= v_e tau. Steady state for constant h: v_e h (1 - alpha) / alpha = v_e (tau_f - h).
//    v_e without a velocity in the message: u = 0 and v_e = the worst-case obstacle speed
//    (rigorous for ANY motion at that speed). With a measured velocity (used in the
//    prediction, its white noise is in P): v_e = min(a_max h / 2, 2 v_max), the difference
//    between the velocity at the stamp and the mean velocity over the interval for an
//    acceleration up to a_max (kObstacleMaxAccel_m_s2). Assumption, stated: the velocity
//    measurement is unbiased, its error is within the stated sigma_v (a velocity sensor
//    outside its statement is a fault the filter does not cover; the fuzzed/implausible
//    velocities are rejected by the controller before).
// The signed distance is 1-Lipschitz in a translation of the obstacle, so |d^ - d_true| <=
// |e|; to first order the distance error is the projection n . e, N(0, P) + [-L, L] for
// isotropic per-axis noise. The controller uses
//   d_used = d(p^) - c_sigma sqrt(P) - L - (its other margins),
// c_sigma = kObstacleSigmaMultiplier (3: 99.87 % one-sided per tick on the projection).
//
// Direction of n (obstacleNormalBound): u = closest-point vector between the robot core
// (segment) and the obstacle core (point / segment / box). For a translation e of a convex
// obstacle core, u is the minimum-norm point of (B + e) - A = (B - A) + e, i.e.
// u(e) = -(I - P_K)(-e) with K = B - A, and I - P_K is 1-Lipschitz (projection onto a convex
// set), so |u(e) - u(0)| <= |e|; then |n' - n| = |u'/|u'| - u/|u|| <= |e| / (|u| - |e|).
// For |e| the bound uses the 2-D error perpendicular to n: 3 sqrt(2) sqrt(P) + L
// (Rayleigh tail exp(-9) ~ 1.2e-4 for the noise part). For a capsule whose two ends have
// independent errors the same bound is first order only.
//
// Pinocchio-style: immutable parameters, plain state struct, free functions, no heap, no
// exceptions, bounded (no loops at all), fail safe on non-finite input (state unchanged).
#pragma once

#include <cmath>

#include "lwr/common/status.hpp"
#include "lwr/common/types.hpp"
#include "lwr/hal/messages.hpp"
#include "lwr/math/finite.hpp"

namespace lwr::control {

// Multiplier of the filtered per-axis sigma in the distance margin: the first-order distance
// error n . e of isotropic per-axis Gaussian noise is N(0, P) whatever n is, and 3 sigma is
// the 99.87 % one-sided quantile (the same multiplier the unfiltered 3-sigma margin used).
inline constexpr double kObstacleSigmaMultiplier = 3.0;

// Acceleration allowance of the lag bound when the velocity is measured (m/s^2): about 5 g.
// A chosen assumption (not from a standard): ample for a walking human's torso, not for
// every hand motion (a fist strike can exceed it). At 1 kHz it adds a_max h tau_f / 2 =
// 1.2 mm to L for tau_f = 50 ms.
inline constexpr double kObstacleMaxAccel_m_s2 = 50.0;

struct ObstacleFilterParams {
  double time_constant_s = 0.0;     // tau_f; 0: no filtering (estimate = measurement)
  double sigma_m = 0.0;             // stated per-axis sigma of the position sensor
  double velocity_sigma_m_s = 0.0;  // stated per-axis sigma of the velocity (when measured)
  double max_speed_m_s = 0.0;       // v_e of the lag bound without velocity (worst-case speed)
  double max_accel_m_s2 = kObstacleMaxAccel_m_s2;  // a_max of the lag bound with velocity
  double reinit_after_s = 0.1;  // a gap between samples longer than this: reinitialise
};

[[nodiscard]] inline bool valid(const ObstacleFilterParams& p) {
  return std::isfinite(p.time_constant_s) && p.time_constant_s >= 0.0 && std::isfinite(p.sigma_m) &&
         p.sigma_m >= 0.0 && std::isfinite(p.velocity_sigma_m_s) && p.velocity_sigma_m_s >= 0.0 &&
         std::isfinite(p.max_speed_m_s) && p.max_speed_m_s >= 0.0 &&
         std::isfinite(p.max_accel_m_s2) && p.max_accel_m_s2 >= 0.0 &&
         std::isfinite(p.reinit_after_s) && p.reinit_after_s >= 0.0;
}

struct ObstacleFilterState {
  bool initialized = false;
  bool reinitialized = false;  // the last update (re)initialised the estimate
  hal::ObstacleShape shape = hal::ObstacleShape::kSphere;
  double radius_m = 0.0;
  Vec3<double> half_extents_m = Vec3<double>::Zero();
  double stamp_s = 0.0;                      // stamp of the last sample used
  Vec3<double> p0_m = Vec3<double>::Zero();  // estimate: sphere/box centre, capsule start
  Vec3<double> p1_m = Vec3<double>::Zero();  // estimate: capsule end (= p0 otherwise)
  double variance_m2 = 0.0;                  // P: per-axis variance of the noise part of e
  double lag_bound_m = 0.0;                  // L: bound on |n . e| from the obstacle motion
};

inline void resetObstacleFilter(ObstacleFilterState& s) { s = ObstacleFilterState{}; }

// Filtered per-axis standard deviation sqrt(P) [m].
inline double filteredSigma(const ObstacleFilterState& s) {
  return std::sqrt(s.variance_m2 > 0.0 ? s.variance_m2 : 0.0);
}

// Distance margin c_sigma sqrt(P) + L [m] for the current estimate.
inline double filterDistanceMargin(const ObstacleFilterState& s) {
  return kObstacleSigmaMultiplier * filteredSigma(s) + s.lag_bound_m;
}

// Bound on the perpendicular position error used for the direction of n [m].
inline double perpendicularErrorBound(const ObstacleFilterState& s) {
  return kObstacleSigmaMultiplier * 1.4142135623730951 * filteredSigma(s) + s.lag_bound_m;
}

// Bound on |n_true - n| for a closest-point vector of length core_distance_m = |u| (robot
// core to obstacle core, = d + radii) and a position error bound err_m (see header). 2 (any
// direction) when the error may reach the core distance.
inline double obstacleNormalBound(double core_distance_m, double err_m) {
  if (!(err_m >= 0.0) || !std::isfinite(core_distance_m)) return 2.0;
  if (err_m == 0.0) return 0.0;
  if (!(core_distance_m > err_m)) return 2.0;
  return std::fmin(2.0, err_m / (core_distance_m - err_m));
}

// Steady-state per-axis std of the first-order filter of white noise of std sigma.
inline double steadyStateFilteredSigma(double sigma_m, double alpha) {
  return sigma_m * std::sqrt(alpha / (2.0 - alpha));
}

// One fresh measurement (the caller decides freshness: stamp increased, content valid).
// Non-finite input, a stamp that does not advance, or invalid params: kNonFiniteInput /
// kOutOfRange / kInvalidArgument and the state is left unchanged.
[[nodiscard]] inline Status updateObstacleFilter(const ObstacleFilterParams& prm,
                                                 ObstacleFilterState& s,
                                                 const hal::ObstacleMsg& m) {
  if (!valid(prm)) return Status::kInvalidArgument;
  const bool capsule = m.shape == hal::ObstacleShape::kCapsule;
  const bool box = m.shape == hal::ObstacleShape::kBox;
  if (!std::isfinite(m.stamp_s) || !lwr::allFinite(m.position_m) ||
      (capsule && !lwr::allFinite(m.segment_end_m)) ||
      (m.has_velocity && !lwr::allFinite(m.velocity_m_s)) || (!box && !std::isfinite(m.radius_m)) ||
      (box && !lwr::allFinite(m.half_extents_m)))
    return Status::kNonFiniteInput;
  const Vec3<double> z1 = capsule ? m.segment_end_m : m.position_m;
  const double radius = box ? 0.0 : m.radius_m;
  const Vec3<double> half = box ? m.half_extents_m : Vec3<double>::Zero();
  const double sigma2 = prm.sigma_m * prm.sigma_m;

  const double h = m.stamp_s - s.stamp_s;
  if (s.initialized && !(h > 0.0)) return Status::kOutOfRange;
  const bool reinit = !s.initialized || h > prm.reinit_after_s || m.shape != s.shape ||
                      radius != s.radius_m || half != s.half_extents_m;
  if (reinit) {
    // Nothing to average with: the estimate is the measurement, with the full sensor noise
    // and no lag.
    s.initialized = true;
    s.shape = m.shape;
    s.radius_m = radius;
    s.half_extents_m = half;
    s.p0_m = m.position_m;
    s.p1_m = z1;
    s.variance_m2 = sigma2;
    s.lag_bound_m = 0.0;
  } else {
    const double alpha = prm.time_constant_s > 0.0 ? std::fmin(1.0, h / prm.time_constant_s) : 1.0;
    const Vec3<double> u = m.has_velocity ? m.velocity_m_s : Vec3<double>::Zero();
    const Vec3<double> pred0 = s.p0_m + h * u;
    const Vec3<double> pred1 = s.p1_m + h * u;
    // alpha = 1 (no filter, or a gap >= tau_f): exactly the measurement.
    s.p0_m = alpha < 1.0 ? Vec3<double>(pred0 + alpha * (m.position_m - pred0)) : m.position_m;
    s.p1_m = alpha < 1.0 ? Vec3<double>(pred1 + alpha * (z1 - pred1)) : z1;
    const double one_m_a = 1.0 - alpha;
    // Velocity noise enters the prediction (h u); without a velocity the prediction is
    // exact up to the motion, which the lag bound covers at the worst-case speed.
    const double pred_var =
        m.has_velocity ? h * h * prm.velocity_sigma_m_s * prm.velocity_sigma_m_s : 0.0;
    const double v_e = m.has_velocity
                           ? std::fmin(0.5 * prm.max_accel_m_s2 * h, 2.0 * prm.max_speed_m_s)
                           : prm.max_speed_m_s;
    s.variance_m2 = one_m_a * one_m_a * (s.variance_m2 + pred_var) + alpha * alpha * sigma2;
    s.lag_bound_m = one_m_a * (s.lag_bound_m + h * v_e);
  }
  s.reinitialized = reinit;
  s.stamp_s = m.stamp_s;
  return Status::kOk;
}

}  // namespace lwr::control
