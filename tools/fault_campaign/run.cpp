// One run of the campaign: the scenario with the fault injected (sensor/actuator/tick faults
// between the plant backend and the firmware, model error and friction in the plant, a human
// as the sensed obstacle), the controller configured with what the user states, stepped by
// the closed-loop driver with the run meter observing.
#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <memory>
#include <stdexcept>

#include "campaign.hpp"
#include "lwr/control/controller.hpp"
#include "lwr/model/algorithms.hpp"
#include "lwr/model/model.hpp"
#include "lwr/sim/closed_loop.hpp"
#include "lwr/sim/controller_adapter.hpp"
#include "lwr/sim/fault_plant.hpp"
#include "lwr/sim/ode_world.hpp"
#include "lwr/sim/sim_hardware.hpp"
#include "lwr/sim/urdf.hpp"
#include "plant_meter.hpp"
#include "run_meter.hpp"

namespace lwr::campaign {

namespace f = sim::faults;
using sim::Vec7d;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

const sim::UrdfChain& nominalChain() {
  static const sim::UrdfChain chain = [] {
    sim::UrdfChain c;
    std::string err;
    if (!sim::loadUrdfChain(LWR_URDF_PATH, c, err)) throw std::runtime_error(err);
    return c;
  }();
  return chain;
}

// The scenario's controller configuration with the statement applied.
control::ControllerConfig runConfig(const RunSpec& spec, const sim::LoadedScenario& ls) {
  control::ControllerConfig cfg = ls.setup.config;
  if (!applyStatement(spec.fault.stated, cfg)) {
    throw std::runtime_error(spec.scenario_file +
                             ": configuration contradicts the fault statement (receding "
                             "obstacle credited or measurement age off)");
  }
  // Human-approach runs measure the arm's reaction to the human at the full-speed reference:
  // the phase governor of time scaling (scenario C) is switched off there, so the arm is not
  // slowed by its tracking error before the human arrives (the more demanding case for the
  // energy at contact).
  if (spec.fault.category == Category::kHumanFast) cfg.time_scaling.enabled = false;
  if (spec.fault.variant && cfg.energy.variant != control::EnergyVariant::kNone)
    cfg.energy.variant = *spec.fault.variant;
  // Frozen-sensor detection (docs/controller.md "Frozen sensors", off by default in the
  // controller) on in every run at its documented thresholds: the freeze families must be
  // detected and no other run may raise the flags (criterion 4, criteria.cpp).
  // LWR_CAMPAIGN_NO_FREEZE_DETECTION=1 switches it off, for comparisons.
  cfg.joint_freeze.enabled = true;
  cfg.obstacle_freeze.enabled = true;
  if (const char* nf = std::getenv("LWR_CAMPAIGN_NO_FREEZE_DETECTION")) {
    if (std::atoi(nf) != 0) cfg.joint_freeze.enabled = cfg.obstacle_freeze.enabled = false;
  }
  // Dead reckoning over a joint-state outage (docs/controller.md "Joint state lost", off by
  // default in the controller) on in every run; LWR_CAMPAIGN_NO_DEAD_RECKONING=1 switches it
  // off (hold-last-valid braking, then gravity at the last valid q), for comparisons.
  cfg.joint_dead_reckoning.enabled = true;
  if (const char* nd = std::getenv("LWR_CAMPAIGN_NO_DEAD_RECKONING")) {
    if (std::atoi(nd) != 0) cfg.joint_dead_reckoning.enabled = false;
  }
  // LWR_CAMPAIGN_NO_RETREAT=1: the controller's retreat switched off (damped braking when the
  // energy limit is unreachable, the behaviour before Mode::kRetreat), for comparisons.
  if (const char* nr = std::getenv("LWR_CAMPAIGN_NO_RETREAT")) {
    if (std::atoi(nr) != 0) cfg.retreat_when_infeasible = false;
  }
  // LWR_CAMPAIGN_WHOLE_ARM=1: the links' energy rows on (docs/controller.md "Whole-arm rows")
  // in every run that allows them (no stated delay or hold, the signed energy row), for
  // comparisons.
  if (const char* wa = std::getenv("LWR_CAMPAIGN_WHOLE_ARM")) {
    if (std::atoi(wa) != 0 && cfg.command_timing.delay_ticks == 0 &&
        cfg.command_timing.hold_ticks == 0 && !control::isConeVariant(cfg.energy.variant))
      cfg.whole_arm.enabled = true;
  }
  return cfg;
}

// What the run is and what the controller was told, before any tick; the figures start at
// their neutral values (max over nothing = -inf, NaN = not happened).
RunRow startRow(const RunSpec& spec, const control::ControllerConfig& cfg, long n_ticks) {
  RunRow row;
  row.scenario = spec.scenario_name;
  row.fault = spec.fault.name;
  row.description = spec.fault.description;
  row.category = spec.fault.category;
  row.seed = spec.seed;
  row.cfg_distance_margin_m = cfg.obstacle_distance_margin_m;
  row.cfg_payload_max_kg = cfg.payload_max_kg;
  const f::FaultConfig& fc = spec.fault.faults;
  row.human_speed_m_s = fc.has_human ? fc.human.speed_m_s : 0.0;
  row.cfg_payload_estimation = cfg.payload_estimator.enabled;
  row.cfg_position_sigma_m = cfg.obstacle_position_sigma_m;
  row.cfg_filter_time_constant_s = cfg.obstacle_filter_time_constant_s;
  row.cfg_velocity_sigma_m_s = cfg.obstacle_velocity_sigma_m_s;
  row.ticks = n_ticks;
  row.max_energy_violation_J = -kInf;
  row.unexcused_excess_J = -kInf;
  row.min_distance_m = kInf;
  for (double* x : {&row.E_lim_ref_J, &row.contact_energy_J, &row.contact_rel_speed_m_s,
                    &row.contact_arm_speed_m_s, &row.pre_contact_braking_fraction,
                    &row.pre_contact_max_torque_ratio, &row.pre_contact_arm_decel_m_s2,
                    &row.contact_body_energy_J, &row.contact_body_rel_speed_m_s,
                    &row.contact_body_m_eq_kg, &row.pre_contact_full_torque_fraction,
                    &row.pre_contact_retreat_fraction, &row.pre_contact_retreat_accel_m_s2,
                    &row.pre_contact_retreat_accel_max_m_s2, &row.retreat_accel_min_ratio}) {
    *x = kNaN;
  }
  return row;
}

void finishRow(RunRow& row) {
  row.tolerance_J = std::isfinite(row.E_lim_ref_J) ? std::max(1e-3, 0.05 * row.E_lim_ref_J) : 1e-3;
  if (!std::isfinite(row.max_energy_violation_J)) row.max_energy_violation_J = kNaN;
  if (!std::isfinite(row.unexcused_excess_J)) row.unexcused_excess_J = kNaN;
  if (!std::isfinite(row.min_distance_m)) row.min_distance_m = kNaN;
}

}  // namespace

bool applyStatement(const Statement& s, control::ControllerConfig& cfg) {
  // The velocity-noise and latency arguments need these two behaviours of the controller.
  if (cfg.credit_receding_obstacle || !cfg.use_measurement_age) return false;
  if (!(s.position_sigma_m >= 0.0) || !(s.velocity_sigma_m_s >= 0.0) || !(s.payload_max_kg >= 0.0))
    return false;
  if (s.position_sigma_m > 0.0) {
    // The controller is told the sensor's sigma and filters the position itself; its margin
    // (3 sqrt(P) + lag bound, obstacle_filter.hpp) replaces the plain 3-sigma margin.
    cfg.obstacle_position_sigma_m = std::max(cfg.obstacle_position_sigma_m, s.position_sigma_m);
    cfg.obstacle_velocity_sigma_m_s =
        std::max(cfg.obstacle_velocity_sigma_m_s, s.velocity_sigma_m_s);
    if (cfg.obstacle_filter_time_constant_s <= 0.0)
      cfg.obstacle_filter_time_constant_s = kNoisySensorFilterTimeConstant_s;
  }
  cfg.payload_max_kg = std::max(cfg.payload_max_kg, s.payload_max_kg);
  cfg.command_timing.delay_ticks = std::max(cfg.command_timing.delay_ticks, s.actuator_delay_ticks);
  cfg.command_timing.hold_ticks = std::max(cfg.command_timing.hold_ticks, s.command_hold_ticks);
  if (!(s.obstacle_accel_m_s2 >= 0.0)) return false;
  cfg.max_obstacle_accel_m_s2 = std::max(cfg.max_obstacle_accel_m_s2, s.obstacle_accel_m_s2);
  if (s.joint_velocity_from_positions) {
    if (!(s.joint_position_error_rad >= 0.0)) return false;
    cfg.velocity_estimator.enabled = true;
    cfg.velocity_estimator.position_error_rad =
        std::max(cfg.velocity_estimator.position_error_rad, s.joint_position_error_rad);
  }
  if (s.payload_estimation) {
    if (!s.payload_com_m.allFinite()) return false;
    cfg.payload_estimator.enabled = true;
    cfg.payload_estimator.com_m = s.payload_com_m;
  }
  return true;
}

std::string runName(const RunSpec& spec) {
  char seed[20];
  std::snprintf(seed, sizeof seed, "%016llx", static_cast<unsigned long long>(spec.seed));
  std::string name = spec.scenario_name + "__" + spec.fault.name + "__" + seed;
  for (char& ch : name) {
    const bool safe =
        std::isalnum(static_cast<unsigned char>(ch)) != 0 || ch == '.' || ch == '_' || ch == '-';
    if (!safe) ch = '_';
  }
  return name;
}

sim::LoadedScenario runScenarioOf(const RunSpec& spec) {
  sim::LoadedScenario ls = sim::loadFullScenario(spec.scenario_file);
  ls.setup.config = runConfig(spec, ls);
  // The campaign's plant has the ideal sensors: its faults are the decorator's.
  ls.scenario.sensor = sim::SensorSpec{};
  ls.scenario.joint_sensor = sim::JointSensorSpec{};
  ls.has_faults = true;
  ls.faults = spec.fault.faults;
  ls.scenario.duration_s = spec.duration_s;
  ls.scenario.name = runName(spec);
  ls.scenario.description = spec.fault.description;
  return ls;
}

RunRow runOne(const RunSpec& spec, const std::vector<sim::TickObserver*>& extra_observers) {
  const auto wall0 = std::chrono::steady_clock::now();
  const sim::LoadedScenario ls = runScenarioOf(spec);
  const control::ControllerConfig& cfg = ls.setup.config;
  const f::FaultConfig& fc = ls.faults;
  sim::RunPlant plant(ls, nominalChain());
  const sim::WorldConfig& wc = plant.worldConfig();
  const Vec7d& tau_max = plant.torqueLimits();
  auto ctrl = std::make_unique<control::Controller>();
  sim::ClosedLoop loop(*ctrl, plant.hardware(), plant.backend(), plant.gate());
  const app::AppStatus started = loop.start(cfg, ls.setup.trajectory);
  if (started == app::AppStatus::kControllerRejected) {
    throw std::runtime_error(spec.scenario_file + ": controller rejected the configuration");
  }
  if (started != app::AppStatus::kOk) throw std::runtime_error("backend failed to activate");
  PlantMeter meter(cfg, fc.plant);
  const double dt = wc.control_dt_s;
  const long n_ticks = std::lround(spec.duration_s / dt);
  RunRow row = startRow(spec, cfg, n_ticks);
  RunMeter run_meter({plant.world(), plant.sensedObstacle(), fc.has_human, wc.geometry, tau_max,
                      ls.setup.trajectory, dt},
                     meter, row);
  std::vector<sim::TickObserver*> observers{&run_meter};
  observers.insert(observers.end(), extra_observers.begin(), extra_observers.end());
  const sim::ClosedLoopResult result = loop.run(n_ticks, dt, observers);
  row.skipped_ticks = result.skipped_ticks;
  // The application loop's faults have no column in campaign.csv (its format is read back
  // by --merge): reported on stderr.
  if (result.fault_ticks > 0) {
    std::fprintf(stderr, "%s / %s: %ld ticks with application-loop faults (%s)\n",
                 row.scenario.c_str(), row.fault.c_str(), result.fault_ticks,
                 sim::appFaultNames(result.faults).c_str());
  }
  finishRow(row);
  row.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return row;
}

}  // namespace lwr::campaign
