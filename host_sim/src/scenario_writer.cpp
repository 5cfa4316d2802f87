#include "lwr/sim/scenario_writer.hpp"

#include <cinttypes>
#include <cstdio>
#include <vector>

namespace lwr::sim {

namespace {

namespace f = faults;

// One table's lines; numbers as %.17g, which strtod reads back exactly.
class TableText {
 public:
  explicit TableText(std::string& out) : out_(out) {}
  void header(const std::string& name) { out_ += "\n[" + name + "]\n"; }
  void number(const char* key, double v) { line(key, num(v)); }
  void integer(const char* key, long v) { line(key, std::to_string(v)); }
  void boolean(const char* key, bool v) { line(key, v ? "true" : "false"); }
  void string(const char* key, const std::string& v) { line(key, quoted(v)); }
  template <class Vec>
  void numbers(const char* key, const Vec& v, int n) {
    std::string s = "[";
    for (int i = 0; i < n; ++i) s += (i ? ", " : "") + num(v[i]);
    line(key, s + "]");
  }
  void numbers(const char* key, const std::vector<double>& v) {
    std::string s = "[";
    for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + num(v[i]);
    line(key, s + "]");
  }
  void rows(const char* key, const std::vector<std::vector<double>>& rows) {
    std::string s = "[";
    for (std::size_t i = 0; i < rows.size(); ++i) {
      s += i ? ",\n  [" : "\n  [";
      for (std::size_t k = 0; k < rows[i].size(); ++k) s += (k ? ", " : "") + num(rows[i][k]);
      s += "]";
    }
    line(key, s + (rows.empty() ? "]" : ",\n]"));
  }

 private:
  static std::string num(double v) {
    char b[40];
    std::snprintf(b, sizeof b, "%.17g", v);
    return b;
  }
  static std::string quoted(const std::string& v) {
    std::string s = "\"";
    for (char c : v) {
      if (c == '"' || c == '\\') {
        s += '\\';
        s += c;
      } else if (c == '\n') {
        s += "\\n";
      } else {
        s += c;
      }
    }
    return s + "\"";
  }
  void line(const char* key, const std::string& value) {
    out_ += std::string(key) + " = " + value + "\n";
  }
  std::string& out_;
};

const char* variantName(control::EnergyVariant v) {
  switch (v) {
    case control::EnergyVariant::kPointKineticCone:
      return "point_cone";
    case control::EnergyVariant::kArmKineticCone:
      return "arm_cone";
    default:
      return "signed_directional";
  }
}

void writeHead(TableText& t, const LoadedScenario& ls) {
  const Scenario& sc = ls.scenario;
  t.string("name", sc.name);
  t.string("description", sc.description);
  t.number("duration_s", sc.duration_s);
  t.header("robot");
  t.numbers("q0_rad", sc.q0, 7);
  t.numbers("qd0_rad_s", sc.qd0, 7);
  t.header("trajectory");
  std::vector<std::vector<double>> wp;
  for (const WaypointSpec& w : sc.trajectory.waypoints) {
    wp.push_back({w.position_m.x(), w.position_m.y(), w.position_m.z(), w.rpy_rad.x(),
                  w.rpy_rad.y(), w.rpy_rad.z()});
  }
  t.rows("waypoints", wp);
  t.numbers("segment_duration_s", sc.trajectory.segment_duration_s);
  t.number("dwell_s", sc.trajectory.dwell_s);
  t.number("approach_duration_s", sc.trajectory.approach_duration_s);
}

void writeController(TableText& t, const ControllerSetup& s) {
  const control::ControllerConfig& c = s.config;
  t.header("controller");
  t.boolean("energy_constraint", s.energy_constraint);
  t.string("variant", variantName(c.energy.variant));
  t.number("E_safe_J", c.energy.E_safe_J);
  t.number("k_N", c.energy.k_N);
  t.number("d_safe_m", c.energy.d_safe_m);
  t.number("d_max_m", c.energy.d_max_m);
  t.numbers("kp", c.gains.kp, 6);
  t.numbers("kd", c.gains.kd, 6);
  t.numbers("task_weight", c.Qt, 6);
  t.number("epsilon", c.epsilon);
  t.boolean("regularize_to_damped_gravity", c.regularize_to_damped_gravity);
  t.number("null_damping_1_s", c.null_damping_1_s);
  t.number("brake_damping_1_s", c.brake_damping_1_s);
  t.string("limit_mode", c.limits.mode == control::LimitMode::kOneStep ? "one_step" : "braking");
  t.numbers("brake_decel_rad_s2", c.limits.brake_decel_rad_s2, 7);
  t.number("limit_margin", c.limit_margin);
  t.number("max_obstacle_speed_m_s", c.max_obstacle_speed_m_s);
  t.number("max_obstacle_accel_m_s2", c.max_obstacle_accel_m_s2);
  t.number("obstacle_position_sigma_m", c.obstacle_position_sigma_m);
  t.number("obstacle_velocity_sigma_m_s", c.obstacle_velocity_sigma_m_s);
  t.number("obstacle_filter_time_constant_s", c.obstacle_filter_time_constant_s);
  t.boolean("joint_freeze_detection", c.joint_freeze.enabled);
  t.boolean("obstacle_freeze_detection", c.obstacle_freeze.enabled);
  t.boolean("joint_dead_reckoning", c.joint_dead_reckoning.enabled);
  t.boolean("retreat_when_infeasible", c.retreat_when_infeasible);
  t.boolean("whole_arm_rows", c.whole_arm.enabled);
  t.number("whole_arm_link_radius_m", c.whole_arm.link_radius_m);
  t.number("whole_arm_max_equivalent_mass_kg", c.whole_arm.max_equivalent_mass_kg);
  t.number("whole_arm_lead_decel_m_s2", c.whole_arm.lead_decel_m_s2);
  t.number("whole_arm_lead_speed_m_s", c.whole_arm.lead_speed_m_s);
  t.number("q_tolerance_rad", c.q_tolerance_rad);
  t.number("qd_plausible_factor", c.qd_plausible_factor);
  t.number("joint_state_timeout_s", c.joint_state_timeout_s);
  t.number("obstacle_timeout_s", c.obstacle_timeout_s);
  t.number("obstacle_distance_margin_m", c.obstacle_distance_margin_m);
  t.number("max_plausible_obstacle_speed_m_s", c.max_plausible_obstacle_speed_m_s);
  t.boolean("use_measurement_age", c.use_measurement_age);
  t.boolean("credit_receding_obstacle", c.credit_receding_obstacle);
  t.number("accept_tolerance", c.accept_tolerance);
  t.boolean("time_scaling", c.time_scaling.enabled);
  t.number("time_scaling_error_start_m", c.time_scaling.error_start_m);
  t.number("time_scaling_error_stop_m", c.time_scaling.error_stop_m);
  t.number("time_scaling_rate_min", c.time_scaling.rate_min);
  t.numbers("ee_capsule_a_m", c.ee_capsule_a_m, 3);
  t.numbers("ee_capsule_b_m", c.ee_capsule_b_m, 3);
  t.number("ee_radius_m", c.ee_radius_m);
  t.number("payload_max_kg", c.payload_max_kg);
  t.boolean("payload_estimation", c.payload_estimator.enabled);
  t.numbers("payload_com_m", c.payload_estimator.com_m, 3);
  t.integer("actuator_delay_ticks", c.command_timing.delay_ticks);
  t.integer("command_hold_ticks", c.command_timing.hold_ticks);
  t.boolean("joint_velocity_from_positions", c.velocity_estimator.enabled);
  t.number("joint_position_error_rad", c.velocity_estimator.position_error_rad);
  t.integer("velocity_window_ticks", c.velocity_estimator.window_ticks);
  t.number("model_accel_error_rad_s2", c.velocity_estimator.model_accel_error_rad_s2);
}

void writeObstacles(TableText& t, const Scenario& sc) {
  const auto& obstacles = sc.world.obstacles;
  for (std::size_t i = 0; i < obstacles.size(); ++i) {
    const ObstacleSpec& o = obstacles[i];
    t.header(o.name == "obstacle" ? "obstacle" : "obstacle." + o.name);
    if (o.kind == ObstacleKind::kBox) {
      t.string("shape", "box");
      t.numbers("half_extents_m", o.half_extents_m, 3);
    } else {
      t.string("shape", "sphere");
      t.number("radius_m", o.radius_m);
    }
    if (o.path_t_s.empty()) {
      t.numbers("position_m", o.position_m, 3);
    } else {
      t.numbers("path_t_s", o.path_t_s);
      std::vector<std::vector<double>> p;
      for (const auto& x : o.path_p_m) p.push_back({x.x(), x.y(), x.z()});
      t.rows("path_positions_m", p);
    }
    t.boolean("sensed", static_cast<int>(i) == sc.sensed_obstacle);
  }
}

const char* handName(HumanHand h) {
  switch (h) {
    case HumanHand::kRight:
      return "right";
    case HumanHand::kLeft:
      return "left";
    default:
      return "none";
  }
}

void writeHuman(TableText& t, const Scenario& sc) {
  if (!sc.world.human) return;
  const HumanSpec& h = *sc.world.human;
  t.header("human");
  std::vector<std::vector<double>> p;
  for (const auto& x : h.path_m) p.push_back({x.x(), x.y(), x.z()});
  t.rows("path_positions_m", p);
  t.number("walk_start_time_s", h.walk_start_time_s);
  t.number("walk_speed_m_s", h.walk_speed_m_s);
  t.number("walk_accel_m_s2", h.walk_accel_m_s2);
  t.number("heading_rad", h.heading_rad);
  t.string("reach_hand", handName(h.reach_hand));
  t.numbers("reach_target_m", h.reach_target_m, 3);
  t.number("reach_start_time_s", h.reach_start_time_s);
  t.number("reach_speed_m_s", h.reach_speed_m_s);
  t.number("reach_accel_m_s2", h.reach_accel_m_s2);
  t.boolean("sensed", sc.human_sensed);
}

void writeSimAndSensors(TableText& t, const LoadedScenario& ls) {
  const Scenario& sc = ls.scenario;
  t.header("sim");
  t.integer("substeps", sc.world.substeps);
  t.number("contact_stiffness_N_m", sc.world.contact.stiffness_N_m);
  t.number("contact_damping_N_s_m", sc.world.contact.damping_N_s_m);
  t.number("friction_mu", sc.world.contact.friction_mu);
  t.boolean("joint_stops", sc.world.joint_stops);
  t.number("link_radius_m", ls.link_radius_m);
  t.header("sensor");
  t.integer("latency_ticks", sc.sensor.latency_ticks);
  t.number("position_noise_m", sc.sensor.position_noise_m);
  t.number("dropout_probability", sc.sensor.dropout_probability);
  t.integer("seed", static_cast<long>(sc.sensor.seed));
  t.header("joint_sensor");
  t.string("velocity", sc.joint_sensor.position_only ? "none" : "measured");
  t.number("position_resolution_rad", sc.joint_sensor.position_resolution_rad);
}

std::vector<std::vector<double>> windowRows(const std::vector<f::TimeWindow>& w) {
  std::vector<std::vector<double>> rows;
  for (const auto& x : w) rows.push_back({x.start_s, x.duration_s});
  return rows;
}

void writeSensorFaults(TableText& t, const f::FaultConfig& c) {
  const f::ObstacleSensorFaults& o = c.obstacle;
  t.header("faults.obstacle_sensor");
  t.number("position_noise_sigma_m", o.position_noise_sigma_m);
  t.number("velocity_noise_sigma_m_s", o.velocity_noise_sigma_m_s);
  t.boolean("drop_velocity", o.drop_velocity);
  t.number("dropout_probability", o.dropout_probability);
  t.rows("dropout_bursts", windowRows(o.dropout_bursts));
  t.number("random_burst_rate_hz", o.random_burst_rate_hz);
  t.number("random_burst_max_s", o.random_burst_max_s);
  t.number("latency_s", o.latency_s);
  t.rows("freeze_windows", windowRows(o.freeze_windows));
  t.boolean("freeze_stamp_advances", o.freeze_stamp_advances);
  t.number("outlier_probability", o.outlier_probability);
  t.number("outlier_magnitude_m", o.outlier_magnitude_m);
  t.number("jump_time_s", o.jump_time_s);
  t.numbers("jump_offset_m", o.jump_offset_m, 3);
  const f::JointSensorFaults& j = c.joint;
  t.header("faults.joint_sensor");
  t.number("q_noise_sigma_rad", j.q_noise_sigma_rad);
  t.number("qd_noise_sigma_rad_s", j.qd_noise_sigma_rad_s);
  t.integer("encoder_counts_per_rev", j.encoder_counts_per_rev);
  t.boolean("qd_from_quantised_difference", j.qd_from_quantised_difference);
  t.number("invalid_probability", j.invalid_probability);
  t.boolean("position_only", j.position_only);
  t.rows("freeze_windows", windowRows(j.freeze_windows));
}

void writeDriveAndPlantFaults(TableText& t, const f::FaultConfig& c) {
  t.header("faults.actuator");
  t.number("saturation_fraction", c.actuator.saturation_fraction);
  t.number("lag_time_constant_s", c.actuator.lag_time_constant_s);
  t.integer("delay_ticks", c.actuator.delay_ticks);
  t.number("hold_probability", c.actuator.hold_probability);
  t.integer("hold_max_ticks", c.actuator.hold_max_ticks);
  t.header("faults.ticks");
  std::vector<std::vector<double>> missed;
  for (const auto& m : c.ticks.scheduled)
    missed.push_back({m.time_s, static_cast<double>(m.ticks)});
  t.rows("missed", missed);
  t.number("random_miss_probability", c.ticks.random_miss_probability);
  t.integer("random_max_ticks", c.ticks.random_max_ticks);
  const f::PlantModelError& p = c.plant;
  t.header("faults.plant");
  t.number("payload_kg", p.payload_kg);
  t.numbers("payload_com_m", p.payload_com_m, 3);
  t.numbers("link_mass_scale", p.link_mass_scale, 7);
  t.numbers("viscous_Nms_rad", p.viscous_Nms_rad, 7);
  t.numbers("coulomb_Nm", p.coulomb_Nm, 7);
  t.number("coulomb_smoothing_rad_s", p.coulomb_smoothing_rad_s);
  if (!c.has_human) return;
  const f::HumanApproach& h = c.human;
  t.header("faults.human");
  t.numbers("start_m", h.start_m, 3);
  t.numbers("target_m", h.target_m, 3);
  t.number("speed_m_s", h.speed_m_s);
  t.number("start_time_s", h.start_time_s);
  t.number("radius_m", h.radius_m);
  t.number("max_accel_m_s2", h.max_accel_m_s2);
}

void writeFaults(TableText& t, const f::FaultConfig& c) {
  t.header("faults");
  char seed[24];
  std::snprintf(seed, sizeof seed, "0x%016" PRIx64, c.seed);
  t.string("seed", seed);
  writeSensorFaults(t, c);
  writeDriveAndPlantFaults(t, c);
}

}  // namespace

std::string scenarioText(const LoadedScenario& ls) {
  std::string out =
      "# Scenario file (docs/scenarios.md). Every key is written out, also those at their\n"
      "# default, so that this file alone says what runs.\n";
  TableText t(out);
  writeHead(t, ls);
  writeController(t, ls.setup);
  writeObstacles(t, ls.scenario);
  writeHuman(t, ls.scenario);
  writeSimAndSensors(t, ls);
  if (ls.has_faults) writeFaults(t, ls.faults);
  return out;
}

}  // namespace lwr::sim
