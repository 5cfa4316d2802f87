// The controller's lifecycle and the tick as a one-way pipeline (controller.hpp; the
// stages: docs/architecture.md §1; safe behaviours and faults: docs/controller.md).
#include "lwr/control/controller.hpp"

#include <cmath>

#include "lwr/control/braking.hpp"

namespace lwr::control {

Controller::Controller() : model_(makeLwr4Model<double>()) {}

Controller::Controller(const Model<double>& model) : model_(model) {}

Status Controller::configure(const ControllerConfig& cfg, const TrajectoryParams& traj) {
  configured_ = false;
  if (!valid(cfg)) return Status::kInvalidArgument;
  const Status st = traj_.configure(traj);
  if (!ok(st)) return st;
  cfg_ = cfg;
  qp_limits_ = cfg.limits;
  const double m = cfg.limit_margin;
  const Vec7<double> half = 0.5 * (cfg.limits.q_max_rad - cfg.limits.q_min_rad);
  qp_limits_.q_min_rad = cfg.limits.q_min_rad + m * half;
  qp_limits_.q_max_rad = cfg.limits.q_max_rad - m * half;
  qp_limits_.qd_max_rad_s = (1.0 - m) * cfg.limits.qd_max_rad_s;
  qp_limits_.velocity_hold_ticks = cfg.command_timing.hold_ticks;
  ObstacleTrackerParams tp;
  tp.max_plausible_speed_m_s = cfg.max_plausible_obstacle_speed_m_s;
  tp.filter_on = cfg.obstacle_position_sigma_m > 0.0 || cfg.obstacle_filter_time_constant_s > 0.0;
  tp.filter.time_constant_s = cfg.obstacle_filter_time_constant_s;
  tp.filter.sigma_m = cfg.obstacle_position_sigma_m;
  tp.filter.velocity_sigma_m_s = cfg.obstacle_velocity_sigma_m_s;
  tp.filter.max_speed_m_s = cfg.max_obstacle_speed_m_s;
  tp.filter.reinit_after_s = cfg.obstacle_timeout_s;
  tp.freeze = cfg.obstacle_freeze;
  obstacle_.configure(tp);
  BodyCapsule tool;
  tool.a_m = cfg.ee_capsule_a_m;
  tool.b_m = cfg.ee_capsule_b_m;
  tool.radius_m = cfg.ee_radius_m;
  std::array<double, kNumArmLinkBodies> link_radius_m{};
  link_radius_m.fill(cfg.whole_arm.link_radius_m);
  arm_bodies_ = makeArmBodies(model_, link_radius_m, tool);
  // The tick's work budget follows the energy variant and the whole-arm rows
  // (qp/instantiations.hpp; the cone variants refuse the rows).
  const bool cone = isConeVariant(cfg.energy.variant);
  qp_.settings.max_work = qp::controllerSettings(cone, cfg.whole_arm.enabled).max_work;
  qp_.retreat_reserve_work = qp::controllerRetreatReserveWork(cone, cfg.whole_arm.enabled);
  configured_ = true;
  reset();
  return Status::kOk;
}

void Controller::reset() {
  if (traj_.configured()) {
    const TrajectoryParams p = traj_.params();
    (void)traj_.configure(p);  // clears the start
  }
  qp_.problem.reset();
  qp_.solution = QpSolution{};
  qp_.workspace = QpWorkspace{};
  // The retreat QP's too: its warm start would carry the last configuration's working set.
  qp_.retreat_problem.reset();
  qp_.retreat_solution = QpSolution{};
  qp_.retreat_workspace = QpWorkspace{};
  history_ = History{};
  resetJointFreeze(joint_freeze_);
  dead_reckoning_ = DeadReckoningState{};
  obstacle_.reset();
  resetArmPairTerms(arm_pairs_);
  payload_ = PayloadTracking{};
  velocity_ = VelocityTracking{};
  task_.phase.reset(0.0);
  task_.phase_updated_at_s = 0.0;
  task_.rate_target = 1.0;
}

void Controller::step(const hal::JointStateMsg& js, const hal::ObstacleMsg& obs, double now_s,
                      hal::TorqueCommandMsg& command, StepReport& report) {
  TickTrace trace;
  // The held payload estimate (it is in last_g, used by the hold-last-valid paths); the
  // model stage overwrites it when it learns.
  if (configured_ && cfg_.payload_estimator.enabled) {
    trace.payload.estimate_kg = payload_.estimator.m_hat_kg;
    trace.payload.frozen = true;
  }
  Command selected;
  double t_s = std::isfinite(now_s) ? now_s : 0.0;
  if (!configured_) {
    selected.tau_Nm = history_.have_valid_state ? history_.last_g : Vec7<double>::Zero();
    selected.mode = Mode::kNotConfigured;
    selected.faults = kConfigInvalid;
  } else {
    std::uint32_t faults = 0;
    t_s = readClock(now_s, faults);
    selected = runTick(js, obs, t_s, faults, trace);
  }
  const Command out = postProcess(selected);
  decidePayloadFreeze(out, trace.obstacle);
  command.stamp_s = t_s;
  command.tau_Nm = out.tau_Nm;
  command.fault_flags = out.faults;
  command.status_word = packStatusWord(out.mode, static_cast<std::uint8_t>(trace.solve.status),
                                       trace.solve.iterations);
  writeReport(t_s, trace, out, report);
}

// Inputs are all read first; then the model, the snapshot and the control law.
Command Controller::runTick(const hal::JointStateMsg& js, const hal::ObstacleMsg& obs, double now_s,
                            std::uint32_t faults, TickTrace& trace) {
  JointReading joint = readJointState(js);
  hal::JointStateMsg state = js;  // with qd estimated from the positions if configured
  if (joint.usable && cfg_.velocity_estimator.enabled) estimateJointVelocity(js, state, joint);
  const ObstacleReading obstacle = obstacle_.read(obs, now_s);
  faults |= joint.faults | obstacle.faults;
  trace.obstacle.known = obstacle_.known();
  trace.obstacle.fresh = obstacle.fresh;
  trace.obstacle.age_s =
      obstacle_.known() ? now_s - obstacle_.freshAtS() : now_s - history_.start_s;
  if (!joint.usable) return holdLastValid(faults, now_s);
  if (!updateDynamics(state, joint.out_of_range, trace.payload)) {
    resetJointFreeze(joint_freeze_);  // no model for the reference reading
    return holdAfterModelFailure(faults);
  }
  keepValidState(state, now_s, trace);
  const TickDynamics dyn = dynamics(state);
  Command brake;
  brake.mode = Mode::kDampedBraking;
  brake.faults = faults;
  brake.tau_Nm = dampedBrakingTorque(dyn.g, dyn.b, dyn.M, dyn.qd_rad_s, cfg_.limits.tau_max_Nm,
                                     cfg_.brake_damping_1_s);
  // Implausible state, or no velocity estimate yet (qd = 0 in the model: gravity
  // compensation): do not track, only remove energy.
  if (joint.out_of_range || !joint.velocity_known) return brake;
  return controlLaw(dyn, now_s, obstacle.fresh, brake, trace);
}

// Task -> QP -> energy constraint -> whole-arm rows -> solve -> selection. Every stage that cannot
// produce its part of the QP ends the tick in damped braking with its fault.
Command Controller::controlLaw(const TickDynamics& dyn, double now_s, bool obstacle_fresh,
                               const Command& brake, TickTrace& trace) {
  Command fallback = brake;
  if (!taskStage(dyn, now_s, trace.task)) {
    fallback.faults |= kTrajectoryInvalid;
    return fallback;
  }
  const TickDynamics at_command = dynamicsAtCommandStart(dyn);
  if (!assembleTrackingQp(dyn, at_command, trace.task.xdd_c)) {
    fallback.faults |= kModelFailure;
    return fallback;
  }
  if (!energyStage(dyn, at_command, now_s, obstacle_fresh, fallback.faults, trace.obstacle))
    return fallback;
  if (!armRowsStage(dyn, now_s, trace.obstacle, fallback.faults, trace.arm)) return fallback;
  trace.solve = solveTrackingQp(fallback.faults);
  const Command selected = selectCommand(dyn, fallback, trace, trace.retreat);
  trace.applied = appliedTrace(at_command, trace.obstacle, selected.tau_Nm);
  return selected;
}

// Post-processing in a fixed order: finite -> torque limits -> rate limit.
Command Controller::postProcess(const Command& selected) {
  Command out = selected;
  const Vec7<double> fallback = history_.have_valid_state ? history_.last_g : Vec7<double>::Zero();
  if (replaceNonFiniteTorque(out.tau_Nm, fallback)) out.faults |= kCommandNonFinite;
  bool clamped = clampTorque(out.tau_Nm, cfg_.limits.tau_max_Nm);
  if (cfg_.max_torque_rate_Nm_s > 0.0 && history_.have_last_tau)
    clamped |=
        limitTorqueRate(out.tau_Nm, history_.last_tau, cfg_.max_torque_rate_Nm_s * cfg_.dt_s);
  if (clamped) out.faults |= kCommandClamped;
  history_.last_tau = out.tau_Nm;
  history_.have_last_tau = true;
  const int delay = cfg_.command_timing.delay_ticks;
  history_.acting_tau = delay > 0 ? history_.pending.tau_Nm[0] : out.tau_Nm;
  integrateModelAcceleration(history_.acting_tau);
  history_.pending.push(out.tau_Nm, delay);
  return out;
}

// The velocity estimator's model acceleration over the coming tick: the torque that acts
// over it (the one written now, or the oldest pending one under a delay) through the last
// valid model (eq. 13). A lost command (the drive repeats the last one) is not known here:
// its effect is part of the stated model acceleration error.
void Controller::integrateModelAcceleration(const Vec7<double>& acting_tau_Nm) {
  if (!cfg_.velocity_estimator.enabled || !history_.have_valid_state) return;
  const Vec7<double> qdd = mass_inverse_.Minv * (acting_tau_Nm - history_.last_b);
  accumulateModelAcceleration(velocity_.window, qdd, cfg_.dt_s);
}

// Payload estimator freeze rule for the NEXT tick (its residual covers the torque written
// now): no learning while the obstacle is (conservatively) near the tool -- a contact
// force would be read as payload -- nor after a tick whose state or model was not
// trusted. The distance is the one used by the energy constraint (margins, age).
// Without an evaluated obstacle the rule can only freeze if the constraint is on.
void Controller::decidePayloadFreeze(const Command& out, const ObstacleTrace& obstacle) {
  constexpr std::uint32_t kUntrusted = kJointStateInvalid | kJointStateNonFinite |
                                       kJointStateOutOfRange | kJointStateTimeout |
                                       kTimestampNotAdvancing | kModelFailure |
                                       kObstacleInsideRobot | kCommandNonFinite | kJointStateFrozen;
  const bool energy_on = cfg_.energy.variant != EnergyVariant::kNone;
  const bool near = obstacle.evaluated && obstacle.known
                        ? !(obstacle.d_used_m >= cfg_.payload_estimator.freeze_distance_m)
                        : energy_on;
  payload_.freeze_next =
      (out.faults & kUntrusted) != 0U || near || out.mode == Mode::kNotConfigured;
}

}  // namespace lwr::control
