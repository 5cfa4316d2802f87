// Validation of a ControllerConfig (controller_config.hpp), grouped by what the values
// parameterise.
#include "lwr/control/controller_config.hpp"

#include <cmath>

#include "lwr/math/finite.hpp"

namespace lwr::control {

namespace {

bool finite(double x) { return std::isfinite(x); }
bool nonNegative(double x) { return finite(x) && x >= 0.0; }
// x in [0, upper)
bool inRange(double x, double upper) { return nonNegative(x) && x < upper; }

bool validTask(const ControllerConfig& c) {
  if (!lwr::allFinite(c.gains.kp) || !lwr::allFinite(c.gains.kd) ||
      (c.gains.kp.array() < 0.0).any() || (c.gains.kd.array() < 0.0).any())
    return false;
  if (!lwr::allFinite(c.Qt) || (c.Qt.array() < 0.0).any()) return false;
  if (!lwr::allFinite(c.Qr) || !(c.Qr.array() > 0.0).all()) return false;
  if (!(finite(c.epsilon) && c.epsilon > 0.0)) return false;
  if (!nonNegative(c.null_damping_1_s)) return false;
  return !c.time_scaling.enabled || valid(c.time_scaling);
}

bool validLimits(const JointLimitParams& l) {
  if (!lwr::allFinite(l.q_min_rad) || !lwr::allFinite(l.q_max_rad) ||
      !lwr::allFinite(l.qd_max_rad_s) || !lwr::allFinite(l.tau_max_Nm) ||
      !lwr::allFinite(l.brake_decel_rad_s2))
    return false;
  if (!(l.q_max_rad.array() > l.q_min_rad.array()).all()) return false;
  if (!(l.qd_max_rad_s.array() > 0.0).all() || !(l.tau_max_Nm.array() > 0.0).all() ||
      !(l.brake_decel_rad_s2.array() > 0.0).all())
    return false;
  return nonNegative(l.return_gain_1_s);
}

bool validSafety(const ControllerConfig& c) {
  if (!inRange(c.limit_margin, 0.5)) return false;
  if (!valid(c.energy)) return false;
  if (!valid(c.command_timing)) return false;
  if (isConeVariant(c.energy.variant) && c.command_timing.hold_ticks > 0) return false;
  if (!lwr::allFinite(c.ee_capsule_a_m) || !lwr::allFinite(c.ee_capsule_b_m)) return false;
  if (!nonNegative(c.ee_radius_m)) return false;
  if (!(nonNegative(c.brake_damping_1_s) && c.brake_damping_1_s * c.dt_s < 1.0)) return false;
  if (!nonNegative(c.q_tolerance_rad)) return false;
  if (!(finite(c.qd_plausible_factor) && c.qd_plausible_factor >= 1.0)) return false;
  if (!nonNegative(c.joint_state_timeout_s)) return false;
  if (c.velocity_estimator.enabled && !valid(c.velocity_estimator)) return false;
  if (!valid(c.joint_freeze)) return false;
  if (!valid(c.joint_dead_reckoning)) return false;
  if (!nonNegative(c.payload_max_kg)) return false;
  return !c.payload_estimator.enabled || valid(c.payload_estimator);
}

bool validObstacle(const ControllerConfig& c) {
  if (!nonNegative(c.max_obstacle_speed_m_s)) return false;
  if (!inRange(c.max_obstacle_accel_m_s2, 1000.0)) return false;
  if (!nonNegative(c.obstacle_timeout_s)) return false;
  if (!valid(c.obstacle_freeze)) return false;
  if (!nonNegative(c.obstacle_distance_margin_m)) return false;
  if (!(finite(c.max_plausible_obstacle_speed_m_s) && c.max_plausible_obstacle_speed_m_s > 0.0))
    return false;
  if (!inRange(c.obstacle_position_sigma_m, 1.0)) return false;
  if (!inRange(c.obstacle_velocity_sigma_m_s, 10.0)) return false;
  return inRange(c.obstacle_filter_time_constant_s, 10.0);
}

// The link rows look one tick ahead (arm_pairs.hpp): no delayed or held command; and only
// with the signed energy row for the tool.
bool validWholeArm(const ControllerConfig& c) {
  if (!c.whole_arm.enabled) return true;
  if (!(nonNegative(c.whole_arm.link_radius_m) && c.whole_arm.link_radius_m <= 0.5)) return false;
  if (!(finite(c.whole_arm.max_equivalent_mass_kg) && c.whole_arm.max_equivalent_mass_kg > 0.0))
    return false;
  if (!inRange(c.whole_arm.lead_decel_m_s2, 1000.0) || !inRange(c.whole_arm.lead_speed_m_s, 100.0))
    return false;
  // With a cone variant the tick would not fit the step budget (docs/targets.md §4: the
  // cones' work budget and the link pairs together measured 329 600 instructions).
  if (isConeVariant(c.energy.variant)) return false;
  return c.command_timing.delay_ticks == 0 && c.command_timing.hold_ticks == 0;
}

bool validCommandChecks(const ControllerConfig& c) {
  if (!nonNegative(c.max_torque_rate_Nm_s)) return false;
  return finite(c.accept_tolerance) && c.accept_tolerance > 0.0 && c.accept_tolerance < 1.0;
}

}  // namespace

bool valid(const ControllerConfig& c) {
  if (!(c.dt_s > 0.0 && c.dt_s < 1.0)) return false;
  return validTask(c) && validLimits(c.limits) && validSafety(c) && validObstacle(c) &&
         validWholeArm(c) && validCommandChecks(c);
}

}  // namespace lwr::control
