// Cartesian way-point trajectory of the end effector (docs/scenarios.md §3, paper
// section IV): rest at way-point 1, move to 2, rest, ... 4, rest, move back to 1, repeat.
//
// Each move uses the quintic minimum-jerk time scaling s(u) = 10u^3 - 15u^4 + 6u^5,
// u = tau/T in [0, 1]: s, s' and s'' are 0/1, 0, 0 at the ends, so position, velocity
// and acceleration are continuous everywhere (C^2; the jerk jumps at way-points).
// Position: p(s) = p_a + s (p_b - p_a). Orientation: R(s) = R_a Exp(s theta a) with
// (theta, a) = Log(R_a^T R_b) (geodesic = slerp with the same scaling), so the angular
// velocity in the base frame is omega = R_a a theta s' and the angular acceleration is
// alpha = R_a a theta s'' (a is invariant under Exp(. a)). theta must stay < pi
// (configure() checks this so the geodesic is unique).
//
// An optional approach segment goes from the pose measured at start (setStart) to
// way-point 1 with the same scaling, so the controller never starts with a large error.
#pragma once

#include <cmath>

#include "lwr/common/status.hpp"
#include "lwr/common/types.hpp"
#include "lwr/math/finite.hpp"
#include "lwr/math/portable_math.hpp"

namespace lwr::control {

inline constexpr int kMaxWaypoints = 8;

// Parameters of the repeating way-point cycle. Base frame, SI units.
struct TrajectoryParams {
  int num_waypoints = 4;                          // 2..kMaxWaypoints, cycle 1->2->...->n->1
  Vec3<double> position_m[kMaxWaypoints] = {};    // way-point positions (tool point)
  Mat3<double> rotation[kMaxWaypoints] = {};      // way-point orientations (tool frame in base)
  double segment_duration_s[kMaxWaypoints] = {};  // move i -> i+1 (mod n), > 0
  double dwell_s = 0.5;                           // rest at each way-point before moving on, >= 0
  double approach_duration_s = 3.0;               // start pose -> way-point 1, > 0
};

// Desired pose and its first two derivatives: twist = (linear velocity, angular
// velocity), both in the base frame; same for the acceleration.
struct TrajectorySample {
  Pose<double> pose;
  Vec6<double> velocity = Vec6<double>::Zero();      // m/s, rad/s
  Vec6<double> acceleration = Vec6<double>::Zero();  // m/s^2, rad/s^2
  int segment = -1;  // -1 before start, 0 approach, 1 + 2i dwell at i, 2 + 2i move i -> i+1
};

// Minimum-jerk scaling: value, first and second time derivative for tau in [0, T].
struct TimeScaling {
  double s = 0.0, sd = 0.0, sdd = 0.0;
};

inline TimeScaling minimumJerk(double tau_s, double T_s) {
  TimeScaling r;
  if (!(T_s > 0.0)) return r;
  double u = tau_s / T_s;
  u = u < 0.0 ? 0.0 : (u > 1.0 ? 1.0 : u);
  const double u2 = u * u, u3 = u2 * u;
  r.s = u3 * (10.0 - 15.0 * u + 6.0 * u2);
  r.sd = 30.0 * u2 * (1.0 - 2.0 * u + u2) / T_s;
  r.sdd = 60.0 * u * (1.0 - 3.0 * u + 2.0 * u2) / (T_s * T_s);
  return r;
}

// Log map of a rotation matrix: angle in [0, pi] and unit axis (axis = e_z at angle 0).
inline void rotationLog(const Mat3<double>& R, double& angle_rad, Vec3<double>& axis) {
  // Eigen's AngleAxis(R) (via its quaternion), with the portable atan2 instead of libm's
  // (lwr/math/portable_math.hpp: the same bits on every target).
  const Eigen::Quaternion<double> q(R);
  double n = q.vec().norm();
  if (n < Eigen::NumTraits<double>::epsilon()) n = q.vec().stableNorm();
  if (n != 0.0) {
    angle_rad = 2.0 * math::atan2Portable(n, std::abs(q.w()));
    axis = q.vec() / (q.w() < 0.0 ? -n : n);
  } else {
    angle_rad = 0.0;
    axis = Vec3<double>::UnitX();
  }
  if (angle_rad < 0.0) {
    angle_rad = -angle_rad;
    axis = -axis;
  }
  if (!(angle_rad > 1e-12)) {
    angle_rad = 0.0;
    axis = Vec3<double>::UnitZ();
  }
}

inline Mat3<double> rotationExp(double angle_rad, const Vec3<double>& axis) {
  // Eigen's AngleAxis::toRotationMatrix (Rodrigues) with the portable sin/cos.
  const math::SinCos sc = math::sinCosRad(angle_rad);
  const Vec3<double> sin_axis = sc.sin * axis;
  const Vec3<double> cos1_axis = (1.0 - sc.cos) * axis;
  Mat3<double> R;
  double tmp = cos1_axis.x() * axis.y();
  R(0, 1) = tmp - sin_axis.z();
  R(1, 0) = tmp + sin_axis.z();
  tmp = cos1_axis.x() * axis.z();
  R(0, 2) = tmp + sin_axis.y();
  R(2, 0) = tmp - sin_axis.y();
  tmp = cos1_axis.y() * axis.z();
  R(1, 2) = tmp - sin_axis.x();
  R(2, 1) = tmp + sin_axis.x();
  R.diagonal() = (cos1_axis.cwiseProduct(axis)).array() + sc.cos;
  return R;
}

class Trajectory {
 public:
  // Validates and stores the parameters. Not configured -> sample() fails.
  [[nodiscard]] Status configure(const TrajectoryParams& p) {
    configured_ = false;
    if (p.num_waypoints < 2 || p.num_waypoints > kMaxWaypoints) return Status::kInvalidArgument;
    if (!(std::isfinite(p.dwell_s) && p.dwell_s >= 0.0)) return Status::kInvalidArgument;
    if (!(std::isfinite(p.approach_duration_s) && p.approach_duration_s > 0.0))
      return Status::kInvalidArgument;
    double period = 0.0;
    for (int i = 0; i < p.num_waypoints; ++i) {
      if (!lwr::allFinite(p.position_m[i]) || !lwr::allFinite(p.rotation[i]))
        return Status::kNonFiniteInput;
      const double orth = (p.rotation[i].transpose() * p.rotation[i] - Mat3<double>::Identity())
                              .cwiseAbs()
                              .maxCoeff();
      if (!(orth < 1e-6) || !(p.rotation[i].determinant() > 0.0)) return Status::kInvalidArgument;
      if (!(std::isfinite(p.segment_duration_s[i]) && p.segment_duration_s[i] > 0.0))
        return Status::kInvalidArgument;
      period += p.segment_duration_s[i] + p.dwell_s;
    }
    for (int i = 0; i < p.num_waypoints; ++i) {
      const int j = (i + 1) % p.num_waypoints;
      rotationLog(p.rotation[i].transpose() * p.rotation[j], angle_[i], axis_[i]);
      if (!(angle_[i] < 3.0)) return Status::kInvalidArgument;  // keep away from theta = pi
    }
    params_ = p;
    period_s_ = period;
    configured_ = true;
    started_ = false;
    return Status::kOk;
  }

  // Start the approach segment at time t0_s from the measured pose.
  [[nodiscard]] Status setStart(const Pose<double>& start, double t0_s) {
    if (!lwr::allFinite(start.R) || !lwr::allFinite(start.p) || !std::isfinite(t0_s))
      return Status::kNonFiniteInput;
    start_ = start;
    t0_s_ = t0_s;
    rotationLog(start.R.transpose() * params_.rotation[0], start_angle_, start_axis_);
    started_ = configured_;
    return started_ ? Status::kOk : Status::kInvalidArgument;
  }

  bool configured() const { return configured_; }
  bool started() const { return started_; }
  double cyclePeriod() const { return period_s_; }
  double startTime() const { return t0_s_; }
  const TrajectoryParams& params() const { return params_; }

  // Desired pose, twist and acceleration at time t_s (same clock as setStart).
  [[nodiscard]] Status sample(double t_s, TrajectorySample& out) const {
    if (!started_) return Status::kInvalidArgument;
    if (!std::isfinite(t_s)) return Status::kNonFiniteInput;
    double tau = t_s - t0_s_;
    if (tau < 0.0) {
      holdAt(start_.p, start_.R, out);
      out.segment = -1;
      return Status::kOk;
    }
    if (tau < params_.approach_duration_s) {
      move(start_.p, start_.R, params_.position_m[0], start_angle_, start_axis_, tau,
           params_.approach_duration_s, out);
      out.segment = 0;
      return Status::kOk;
    }
    tau = std::fmod(tau - params_.approach_duration_s, period_s_);
    const int n = params_.num_waypoints;
    for (int i = 0; i < n; ++i) {  // bounded by kMaxWaypoints
      if (tau < params_.dwell_s) {
        holdAt(params_.position_m[i], params_.rotation[i], out);
        out.segment = 1 + 2 * i;
        return Status::kOk;
      }
      tau -= params_.dwell_s;
      const double T = params_.segment_duration_s[i];
      if (tau < T || i == n - 1) {
        move(params_.position_m[i], params_.rotation[i], params_.position_m[(i + 1) % n], angle_[i],
             axis_[i], tau, T, out);
        out.segment = 2 + 2 * i;
        return Status::kOk;
      }
      tau -= T;
    }
    return Status::kInvalidArgument;  // unreachable
  }

 private:
  static void holdAt(const Vec3<double>& p, const Mat3<double>& R, TrajectorySample& out) {
    out.pose.p = p;
    out.pose.R = R;
    out.velocity.setZero();
    out.acceleration.setZero();
  }

  static void move(const Vec3<double>& pa, const Mat3<double>& Ra, const Vec3<double>& pb,
                   double angle, const Vec3<double>& axis, double tau, double T,
                   TrajectorySample& out) {
    const TimeScaling ts = minimumJerk(tau, T);
    const Vec3<double> dp = pb - pa;
    out.pose.p = pa + ts.s * dp;
    out.pose.R = Ra * rotationExp(ts.s * angle, axis);
    const Vec3<double> w_dir = Ra * axis * angle;  // base-frame rotation vector of the move
    out.velocity.head<3>() = ts.sd * dp;
    out.velocity.tail<3>() = ts.sd * w_dir;
    out.acceleration.head<3>() = ts.sdd * dp;
    out.acceleration.tail<3>() = ts.sdd * w_dir;
  }

  TrajectoryParams params_{};
  double angle_[kMaxWaypoints] = {};
  Vec3<double> axis_[kMaxWaypoints] = {};
  double period_s_ = 0.0;
  bool configured_ = false;
  bool started_ = false;
  Pose<double> start_{};
  double t0_s_ = 0.0;
  double start_angle_ = 0.0;
  Vec3<double> start_axis_ = Vec3<double>::UnitZ();
};

}  // namespace lwr::control
