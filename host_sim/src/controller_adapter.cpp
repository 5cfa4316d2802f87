#include "lwr/sim/controller_adapter.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "lwr/model/robot_params.hpp"
#include "lwr/sim/scenario_faults.hpp"

namespace lwr::sim {

namespace {

Vec6<double> vec6OrScalar(const TomlReader& r, const std::string& key, const Vec6<double>& def) {
  if (!r.has(key)) return def;
  const TomlValue& v = r.raw(key);
  if (v.type == TomlValue::Type::kNumber) return Vec6<double>::Constant(v.number);
  const std::vector<double> x = r.numbers(key, 6);
  Vec6<double> out;
  for (int i = 0; i < 6; ++i) out[i] = x[static_cast<std::size_t>(i)];
  return out;
}

Vec3<double> vec3Or(const TomlReader& r, const std::string& key, const Vec3<double>& def) {
  if (!r.has(key)) return def;
  const std::vector<double> x = r.numbers(key, 3);
  return Vec3<double>(x[0], x[1], x[2]);
}

double nonNegative(const TomlReader& r, const std::string& key, double def) {
  const double v = r.number(key, def);
  if (!(v >= 0.0)) r.fail(key, "must be >= 0");
  return v;
}

// When the command acts (command_timing.hpp, docs/controller.md "Command timing").
control::CommandTimingParams commandTiming(const TomlReader& r, control::EnergyVariant variant) {
  control::CommandTimingParams t;
  t.delay_ticks = r.integer("actuator_delay_ticks", 0);
  if (t.delay_ticks < 0 || t.delay_ticks > control::kMaxActuatorDelayTicks)
    r.fail("actuator_delay_ticks", "must be 0, 1 or 2");
  t.hold_ticks = r.integer("command_hold_ticks", 0);
  if (t.hold_ticks < 0 || t.hold_ticks > control::kMaxCommandHoldTicks)
    r.fail("command_hold_ticks", "must be 0..3");
  if (control::isConeVariant(variant) && t.hold_ticks > 0)
    r.fail("command_hold_ticks",
           "needs variant = \"signed_directional\" (a cone cannot cover the holds)");
  return t;
}

// Joint velocity from the positions (velocity_estimator.hpp): on with a position-only joint
// sensor ([joint_sensor]), whose position error is half its resolution.
control::VelocityEstimatorParams velocityEstimator(const TomlReader& r, const JointSensorSpec& js) {
  control::VelocityEstimatorParams p;
  p.window_ticks = r.integer("velocity_window_ticks", p.window_ticks);
  if (p.window_ticks < 1 || p.window_ticks > control::kMaxVelocityWindowTicks)
    r.fail("velocity_window_ticks", "must be 1..16");
  p.model_accel_error_rad_s2 =
      nonNegative(r, "model_accel_error_rad_s2", p.model_accel_error_rad_s2);
  p.enabled = r.boolean("joint_velocity_from_positions", js.position_only);
  p.position_error_rad =
      nonNegative(r, "joint_position_error_rad", 0.5 * js.position_resolution_rad);
  return p;
}

// What the user states about the obstacle sensor and the payload (docs/controller.md
// "Obstacle position filter", "Payload"), and whether the retreat may run.
void readSensorStatement(const TomlReader& r, control::ControllerConfig& c) {
  c.obstacle_position_sigma_m =
      nonNegative(r, "obstacle_position_sigma_m", c.obstacle_position_sigma_m);
  c.obstacle_velocity_sigma_m_s =
      nonNegative(r, "obstacle_velocity_sigma_m_s", c.obstacle_velocity_sigma_m_s);
  c.obstacle_filter_time_constant_s =
      nonNegative(r, "obstacle_filter_time_constant_s", c.obstacle_filter_time_constant_s);
  c.payload_max_kg = nonNegative(r, "payload_max_kg", c.payload_max_kg);
  c.payload_estimator.enabled = r.boolean("payload_estimation", c.payload_estimator.enabled);
  c.payload_estimator.com_m = vec3Or(r, "payload_com_m", c.payload_estimator.com_m);
  c.retreat_when_infeasible = r.boolean("retreat_when_infeasible", c.retreat_when_infeasible);
}

// Energy rows for the links (docs/controller.md "Whole-arm rows").
void readWholeArm(const TomlReader& r, control::ControllerConfig& c) {
  c.whole_arm.enabled = r.boolean("whole_arm_rows", c.whole_arm.enabled);
  c.whole_arm.link_radius_m = nonNegative(r, "whole_arm_link_radius_m", c.whole_arm.link_radius_m);
  c.whole_arm.max_equivalent_mass_kg =
      nonNegative(r, "whole_arm_max_equivalent_mass_kg", c.whole_arm.max_equivalent_mass_kg);
  c.whole_arm.lead_decel_m_s2 =
      nonNegative(r, "whole_arm_lead_decel_m_s2", c.whole_arm.lead_decel_m_s2);
  c.whole_arm.lead_speed_m_s =
      nonNegative(r, "whole_arm_lead_speed_m_s", c.whole_arm.lead_speed_m_s);
}

// The input checks' thresholds (docs/controller.md, parameter table); the controller's
// configure() refuses values outside their ranges.
void readInputChecks(const TomlReader& r, control::ControllerConfig& c) {
  c.q_tolerance_rad = nonNegative(r, "q_tolerance_rad", c.q_tolerance_rad);
  c.qd_plausible_factor = nonNegative(r, "qd_plausible_factor", c.qd_plausible_factor);
  c.joint_state_timeout_s = nonNegative(r, "joint_state_timeout_s", c.joint_state_timeout_s);
  c.obstacle_timeout_s = nonNegative(r, "obstacle_timeout_s", c.obstacle_timeout_s);
  c.obstacle_distance_margin_m =
      nonNegative(r, "obstacle_distance_margin_m", c.obstacle_distance_margin_m);
  c.max_plausible_obstacle_speed_m_s =
      nonNegative(r, "max_plausible_obstacle_speed_m_s", c.max_plausible_obstacle_speed_m_s);
  c.use_measurement_age = r.boolean("use_measurement_age", c.use_measurement_age);
  c.credit_receding_obstacle = r.boolean("credit_receding_obstacle", c.credit_receding_obstacle);
  c.accept_tolerance = nonNegative(r, "accept_tolerance", c.accept_tolerance);
}

// The initial state must be one the robot can be in: q0 within the joint limits, qd0 within
// the velocity limits (robot_params.hpp, from the URDF).
void checkInitialState(const Scenario& sc) {
  TomlReader r(sc.doc, *sc.doc.find("robot"));
  const Vec7d& q0 = sc.q0;
  const Vec7d& qd0 = sc.qd0;
  char buf[160];
  for (int i = 0; i < 7; ++i) {
    const robot_params::JointParams& j = robot_params::joints[i];
    if (!(q0[i] >= j.position_min_rad && q0[i] <= j.position_max_rad)) {
      std::snprintf(buf, sizeof buf, "joint %d at %g rad is outside its limits [%.4f, %.4f]", i,
                    q0[i], j.position_min_rad, j.position_max_rad);
      r.fail("q0_rad", buf);
    }
    if (!(std::abs(qd0[i]) <= j.velocity_max_rad_s)) {
      std::snprintf(buf, sizeof buf, "joint %d at %g rad/s is beyond its velocity limit %.4f", i,
                    qd0[i], j.velocity_max_rad_s);
      r.fail("qd0_rad_s", buf);
    }
  }
}

}  // namespace

void usePositionOnlyJointSensor(LoadedScenario& ls) {
  JointSensorSpec& js = ls.scenario.joint_sensor;
  js.position_only = true;
  if (!(js.position_resolution_rad > 0.0))
    js.position_resolution_rad = kLwr4JointPositionResolution_rad;
  control::VelocityEstimatorParams& p = ls.setup.config.velocity_estimator;
  p.enabled = true;
  p.position_error_rad = 0.5 * js.position_resolution_rad;
}

ControllerSetup buildControllerSetup(const Scenario& sc) {
  ControllerSetup s;
  control::ControllerConfig& c = s.config;
  c.dt_s = sc.world.control_dt_s;
  const TomlTable* t = sc.doc.find("controller");
  static const TomlTable kEmpty{"controller", 1, {}, {}};
  TomlReader r(sc.doc, t != nullptr ? *t : kEmpty);
  s.energy_constraint = r.boolean("energy_constraint", false);
  const std::string variant = r.string("variant", "signed_directional");
  using control::EnergyVariant;
  EnergyVariant v = EnergyVariant::kSignedDirectional;
  if (variant == "signed_directional") {
    v = EnergyVariant::kSignedDirectional;
  } else if (variant == "point_cone") {
    v = EnergyVariant::kPointKineticCone;
  } else if (variant == "arm_cone") {
    v = EnergyVariant::kArmKineticCone;
  } else {
    r.fail("variant", "expected \"signed_directional\", \"point_cone\" or \"arm_cone\"");
  }
  c.energy.variant = s.energy_constraint ? v : EnergyVariant::kNone;
  c.energy.E_safe_J = nonNegative(r, "E_safe_J", c.energy.E_safe_J);
  c.energy.k_N = nonNegative(r, "k_N", c.energy.k_N);
  c.energy.d_safe_m = nonNegative(r, "d_safe_m", c.energy.d_safe_m);
  c.energy.d_max_m = nonNegative(r, "d_max_m", c.energy.d_max_m);
  if (c.energy.d_max_m < c.energy.d_safe_m) r.fail("d_max_m", "must be >= d_safe_m");
  c.gains.kp = vec6OrScalar(r, "kp", c.gains.kp);
  c.gains.kd = vec6OrScalar(r, "kd", c.gains.kd);
  c.Qt = vec6OrScalar(r, "task_weight", c.Qt);
  c.epsilon = nonNegative(r, "epsilon", c.epsilon);
  c.regularize_to_damped_gravity =
      r.boolean("regularize_to_damped_gravity", c.regularize_to_damped_gravity);
  c.null_damping_1_s = nonNegative(r, "null_damping_1_s", c.null_damping_1_s);
  c.brake_damping_1_s = nonNegative(r, "brake_damping_1_s", c.brake_damping_1_s);
  c.max_obstacle_speed_m_s = nonNegative(r, "max_obstacle_speed_m_s", c.max_obstacle_speed_m_s);
  c.max_obstacle_accel_m_s2 = nonNegative(r, "max_obstacle_accel_m_s2", c.max_obstacle_accel_m_s2);
  readSensorStatement(r, c);
  readWholeArm(r, c);
  readInputChecks(r, c);
  // Frozen-sensor detection and dead reckoning at their documented thresholds
  // (docs/controller.md "Frozen sensors", "Joint state lost"); off by default.
  c.joint_freeze.enabled = r.boolean("joint_freeze_detection", c.joint_freeze.enabled);
  c.obstacle_freeze.enabled = r.boolean("obstacle_freeze_detection", c.obstacle_freeze.enabled);
  c.joint_dead_reckoning.enabled =
      r.boolean("joint_dead_reckoning", c.joint_dead_reckoning.enabled);
  const std::string lm = r.string("limit_mode", "braking");
  if (lm == "braking") {
    c.limits.mode = control::LimitMode::kBraking;
  } else if (lm == "one_step") {
    c.limits.mode = control::LimitMode::kOneStep;
  } else {
    r.fail("limit_mode", "expected \"braking\" or \"one_step\"");
  }
  if (r.has("brake_decel_rad_s2")) {
    const std::vector<double> a = r.numbers("brake_decel_rad_s2", 7);
    for (int i = 0; i < 7; ++i) {
      const double decel_rad_s2 = a[static_cast<std::size_t>(i)];
      if (!(decel_rad_s2 > 0.0)) r.fail("brake_decel_rad_s2", "must be > 0");
      c.limits.brake_decel_rad_s2[i] = decel_rad_s2;
    }
  }
  // Time scaling (reference governor): on by default where the energy constraint is on.
  {
    control::TimeScalingParams& ts = c.time_scaling;
    ts.enabled = r.boolean("time_scaling", s.energy_constraint);
    ts.error_start_m = nonNegative(r, "time_scaling_error_start_m", ts.error_start_m);
    ts.error_stop_m = nonNegative(r, "time_scaling_error_stop_m", ts.error_stop_m);
    if (!(ts.error_stop_m > ts.error_start_m))
      r.fail("time_scaling_error_stop_m", "must be > time_scaling_error_start_m");
    ts.rate_min = nonNegative(r, "time_scaling_rate_min", ts.rate_min);
    if (!(ts.rate_min < 1.0)) r.fail("time_scaling_rate_min", "must be < 1");
  }
  c.limit_margin = nonNegative(r, "limit_margin", c.limit_margin);
  if (!(c.limit_margin < 0.5)) r.fail("limit_margin", "must be < 0.5");
  c.ee_capsule_a_m = vec3Or(r, "ee_capsule_a_m", c.ee_capsule_a_m);
  c.ee_capsule_b_m = vec3Or(r, "ee_capsule_b_m", c.ee_capsule_b_m);
  c.ee_radius_m = nonNegative(r, "ee_radius_m", c.ee_radius_m);
  if (!(c.ee_radius_m <= 0.5)) r.fail("ee_radius_m", "must be <= 0.5 m");
  c.command_timing = commandTiming(r, c.energy.variant);
  c.velocity_estimator = velocityEstimator(r, sc.joint_sensor);

  control::TrajectoryParams& tp = s.trajectory;
  const TrajectorySpec& ts = sc.trajectory;
  tp.num_waypoints = static_cast<int>(ts.waypoints.size());
  for (int i = 0; i < tp.num_waypoints; ++i) {
    const auto k = static_cast<std::size_t>(i);
    tp.position_m[i] = ts.waypoints[k].position_m;
    tp.rotation[i] = ts.waypoints[k].R;
    tp.segment_duration_s[i] = ts.segment_duration_s[k];
  }
  tp.dwell_s = ts.dwell_s;
  tp.approach_duration_s = ts.approach_duration_s;
  return s;
}

ArmGeometry armGeometryFor(const control::ControllerConfig& cfg, const UrdfChain& chain,
                           double link_radius_m) {
  ArmGeometry g;
  if (link_radius_m > 0.0) {
    // link_i spans from its own origin to the next joint's origin (link_0: the base).
    for (int i = 0; i < 7; ++i) {
      CapsuleSpec c;
      c.link = i;
      c.p0_m = Eigen::Vector3d::Zero();
      c.p1_m = chain.joints[static_cast<std::size_t>(i)].origin_xyz_m;
      c.radius_m = link_radius_m;
      g.capsules.push_back(c);
    }
  }
  CapsuleSpec ee;  // the controller's end-effector capsule (obstacle_geometry.hpp)
  ee.link = 7;
  ee.p0_m = cfg.ee_capsule_a_m;
  ee.p1_m = cfg.ee_capsule_b_m;
  ee.radius_m = cfg.ee_radius_m;
  if ((ee.p1_m - ee.p0_m).norm() < 1e-9) {
    g.spheres.push_back(SphereSpec{7, ee.p0_m, ee.radius_m});
  } else {
    g.capsules.push_back(ee);
  }
  return g;
}

LoadedScenario parseFullScenario(const std::string& text, const std::string& file) {
  LoadedScenario out;
  out.scenario = parseScenario(text, file);
  checkInitialState(out.scenario);
  out.setup = buildControllerSetup(out.scenario);
  if (const TomlTable* sim = out.scenario.doc.find("sim")) {
    TomlReader r(out.scenario.doc, *sim);
    out.link_radius_m = r.number("link_radius_m", out.link_radius_m);
    if (!(out.link_radius_m >= 0.0)) r.fail("link_radius_m", "must be >= 0");
    if (!(out.link_radius_m <= 0.5)) r.fail("link_radius_m", "must be <= 0.5 m");
  }
  out.has_faults = readFaultTables(out.scenario.doc, out.faults);
  if (out.has_faults && out.faults.has_human && out.scenario.world.human) {
    const TomlTable* human = out.scenario.doc.find("human");
    throw ParseError(out.scenario.doc.where(human->line) +
                     "[human] and [faults.human] are two people; give one");
  }
  rejectUnusedKeys(out.scenario.doc);
  return out;
}

LoadedScenario loadFullScenario(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ParseError(path + ":0: cannot open file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parseFullScenario(ss.str(), path);
}

}  // namespace lwr::sim
