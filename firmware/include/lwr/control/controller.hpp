// The energy-constrained torque controller: ONE step per tick, a one-way pipeline
// (docs/architecture.md §1):
//   read inputs (clock, joint state, the obstacle message into the ObstacleTracker) ->
//   model update and one TickDynamics snapshot -> task (eq. 10, 11, 16) -> QP assembly
//   (joint-limit rows eq. 12, 13 + braking, energy row/cone eq. 14, 15) -> solve ->
//   command selection {tau, mode, faults} (tracking, best point, retreat, braking) ->
//   post-processing (finite, torque limits, rate limit) -> command, then the report.
// No heap, no exceptions, bounded loops. step() ALWAYS writes a finite torque within
// the torque limits and reports why it chose it (fault flags, mode). Safe behaviours
// and fault semantics: docs/controller.md.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>

#include "lwr/common/status.hpp"
#include "lwr/common/types.hpp"
#include "lwr/control/arm_pairs.hpp"
#include "lwr/control/command.hpp"
#include "lwr/control/command_timing.hpp"
#include "lwr/control/contact_point.hpp"
#include "lwr/control/controller_config.hpp"
#include "lwr/control/dead_reckoning.hpp"
#include "lwr/control/energy_constraint.hpp"
#include "lwr/control/fault_flags.hpp"
#include "lwr/control/frozen_sensor.hpp"
#include "lwr/control/obstacle_filter.hpp"
#include "lwr/control/obstacle_geometry.hpp"
#include "lwr/control/obstacle_tracker.hpp"
#include "lwr/control/payload_estimator.hpp"
#include "lwr/control/tick_dynamics.hpp"
#include "lwr/control/tick_trace.hpp"
#include "lwr/control/time_scaling.hpp"
#include "lwr/control/trajectory.hpp"
#include "lwr/control/velocity_estimator.hpp"
#include "lwr/hal/messages.hpp"
#include "lwr/model/algorithms.hpp"
#include "lwr/model/model.hpp"
#include "lwr/qp/instantiations.hpp"
#include "lwr/qp/problem.hpp"
#include "lwr/qp/text_format.hpp"

namespace lwr::control {

// QP layout: 7 variables (tau); rows 0..6 joint limits (bounds on M^-1 tau, rad/s^2),
// row 7 the tool's signed energy row (m/s^2, +-inf when unused), rows 8..15 the links'
// signed energy rows (ControllerConfig::whole_arm; +-inf when unused); one cone of
// dimension 7 (point cone uses its first 3 rows; disabled when unused).
inline constexpr int kQpVars = kDof;
inline constexpr int kQpEnergyRow = kDof;
inline constexpr int kQpArmRows = kMaxEnergyRows;
inline constexpr int kQpArmRow0 = kQpEnergyRow + 1;
inline constexpr int kQpRows = kQpArmRow0 + kQpArmRows;
inline constexpr int kQpCones = 1;
inline constexpr int kQpConeDim = kDof;

using QpProblem = qp::Problem<kQpVars, kQpRows, kQpCones, kQpConeDim>;
using QpSolution = qp::Solution<kQpVars, kQpRows, kQpCones, kQpConeDim>;
using QpWorkspace = qp::Workspace<kQpVars, kQpRows, kQpCones, kQpConeDim>;

// Everything the simulator logs per tick. SI units, base frame.
struct StepReport {
  double t_s = 0.0;  // controller time of the tick
  Mode mode = Mode::kNotConfigured;
  std::uint32_t faults = 0;  // FaultFlag bits

  // Obstacle / energy (eq. 2-9). d, d_measured, v, m_eq, S and E_lim are NaN (zone -1) on a
  // tick that did not compute them (braking before the energy stage, no geometry), and so
  // is the task's ee_desired / tracking_error / xdd_c on a tick without the task stage.
  bool obstacle_known = false;      // a valid measurement has been received at some point
  bool obstacle_fresh = false;      // this tick's measurement was fresh
  double obstacle_age_s = 0.0;      // time since the last fresh measurement
  double d_m = 0.0;                 // signed surface distance used (worst-case shrunk if stale)
  double d_measured_m = 0.0;        // distance from the last measured obstacle geometry
  bool geometry_evaluated = false;  // closest points computed this tick (d_measured_m, n, c_m)
  double obstacle_filter_margin_m = 0.0;    // 3 sqrt(P) + L subtracted from d (filter on)
  double obstacle_filtered_sigma_m = 0.0;   // sqrt(P), per axis (obstacle_filter.hpp)
  double obstacle_lag_bound_m = 0.0;        // L (obstacle_filter.hpp)
  double n_error_bound = 0.0;               // bound on |n_true - n| the row is robust to
  Vec3<double> n = Vec3<double>::UnitX();   // unit, C -> obstacle
  Vec3<double> c_m = Vec3<double>::Zero();  // closest robot point C
  Vec3<double> p_obstacle_m = Vec3<double>::Zero();
  double v_m_s = 0.0;                 // eq. 3, positive = approaching
  double m_eq_kg = 0.0;               // eq. 2
  double S_J = 0.0;                   // eq. 8 at the current state
  double E_lim_J = 0.0;               // eq. 4-6, 9 (0 when not applicable)
  int energy_zone = 0;                // 0: d > d_max, 1: transition, 2: d < d_safe, -1: none
  bool constraint_applies = false;    // an energy row/cone is in this tick's QP
  bool constraint_binding = false;    // ... and it is active at the applied torque
  double predicted_v_m_s = 0.0;       // v+ at the applied torque (eq. 14)
  double predicted_S_J = 0.0;         // S+ = 1/2 sign(v+) m_eq v+^2 at the applied torque
  double predicted_energy_J = 0.0;    // energy of the active variant at the applied torque
  double arm_kinetic_energy_J = 0.0;  // 1/2 qd^T M qd at the current state

  // Whole-arm rows (ControllerConfig::whole_arm; docs/controller.md "Whole-arm rows"): the
  // link capsules (link_1..link_6) against the sensed obstacle. NaN / -1 when not computed.
  int arm_rows = 0;               // link energy rows in this tick's QP
  int arm_rows_binding = 0;       // ... active at the applied torque
  double arm_min_d_m = 0.0;       // smallest distance used over the link pairs
  double arm_max_excess_J = 0.0;  // largest S - E_lim over the link pairs inside d_max
  int arm_critical_body = -1;     // arm_bodies.hpp index of that pair's link

  // Retreat (Mode::kRetreat, docs/controller.md "Retreat"). a_C = J_v qdd + Jdot_v qd is
  // the predicted acceleration of C (eq. 13, 14); -n^T a_C > 0 moves C away from O.
  double retreat_accel_m_s2 = 0.0;      // -n^T a_C at the applied torque (geometry known)
  bool retreat_solved = false;          // the retreat QP was solved and its point accepted
  double retreat_accel_max_m_s2 = 0.0;  // -n^T a_C at the retreat point (max available)
  int retreat_iterations = 0;           // active-set steps of the retreat solve
  int solver_work = 0;  // priced work of the tick's solves, both together (qp/work_meter.hpp)
  // Torque bounds + joint-limit rows (0..6) active at the applied torque: > 0 means the
  // command is on the boundary of the torque/limit set ("full available torque").
  int limits_active = 0;
  // Payload estimation (payload_estimator.hpp; 0 / false when off).
  double payload_estimate_kg = 0.0;      // m_hat added to the model this tick
  bool payload_estimate_frozen = false;  // not learning this tick (freeze rule or no sample)

  // QP.
  qp::SolveStatus solver_status = qp::SolveStatus::kInvalidInput;
  bool qp_solved = false;  // the QP was assembled and the solver called this tick
  int iterations = 0;
  int active_bounds = 0;  // torque bounds active at the applied torque
  int active_rows = 0;    // joint-limit + energy rows active
  int active_cones = 0;
  double objective = 0.0;

  // Task.
  int trajectory_segment = -1;
  double phase_s = 0.0;     // trajectory phase sampled this tick (= t_s when not scaled)
  double phase_rate = 1.0;  // ds/dt in [0, 1] (time_scaling.hpp)
  Pose<double> ee_pose{};
  Pose<double> ee_desired{};
  Vec6<double> tracking_error = Vec6<double>::Zero();  // e_p [m], e_o [rad]
  Vec6<double> xdd_c = Vec6<double>::Zero();           // eq. 11

  // Output.
  Vec7<double> tau_Nm = Vec7<double>::Zero();     // the command written
  Vec7<double> tau_qp_Nm = Vec7<double>::Zero();  // the solver's point (when solved)
};

class Controller {
 public:
  Controller();
  explicit Controller(const Model<double>& model);

  // Validates cfg and the trajectory; on failure the controller stays unconfigured
  // (step() brakes and sets kConfigInvalid). Resets all per-run state.
  [[nodiscard]] Status configure(const ControllerConfig& cfg, const TrajectoryParams& traj);

  // Forget history (timestamps, last valid state, obstacle, warm start); keep config.
  void reset();

  // One control tick. now_s: the controller's monotonic clock [s] (trajectory time and
  // staleness are measured on it; the trajectory starts at the first usable tick).
  void step(const hal::JointStateMsg& joint_state, const hal::ObstacleMsg& obstacle, double now_s,
            hal::TorqueCommandMsg& command, StepReport& report);

  bool configured() const { return configured_; }
  const ControllerConfig& config() const { return cfg_; }
  const Trajectory& trajectory() const { return traj_; }
  const PhaseClock& phaseClock() const { return task_.phase; }
  // The limits the QP rows enforce (cfg.limits tightened by cfg.limit_margin).
  const JointLimitParams& qpLimits() const { return qp_limits_; }
  const Model<double>& model() const { return model_; }
  const Data<double>& data() const { return data_; }
  // The QP of the last tick in which it was assembled (for dumps / offline replay).
  const QpProblem& lastProblem() const { return qp_.problem; }
  const QpSolution& lastSolution() const { return qp_.solution; }
  // The tracking solver's workspace as the last solve left it: the next tick's warm start
  // (for offline timing of the solve alone, tests/targets/replay_tick_timing.cpp).
  const QpWorkspace& lastWorkspace() const { return qp_.workspace; }
  const Mat7<double>& lastMinv() const { return mass_inverse_.Minv; }
  // Error bound of this tick's joint-velocity estimate (zero with the estimator off).
  const Vec7<double>& velocityErrorBound() const { return velocity_.error_bound_rad_s; }
  const Vec7<double>& velocityEstimate() const { return velocity_.qd_rad_s; }
  qp::Settings& solverSettings() { return qp_.settings; }
  // The settings of the tracking solve: solverSettings() with the tick's work budget less
  // what it leaves to the retreat (qp::controllerRetreatReserveWork).
  qp::Settings trackingSolveSettings() const {
    qp::Settings st = qp_.settings;
    if (st.max_work >= 0) st.max_work = std::max(0, st.max_work - qp_.retreat_reserve_work);
    return st;
  }
  // The QP of the last assembled tick in the solver tool's replay format
  // (docs/qp_file_format.md) into a caller buffer; returns characters written, 0 if
  // the buffer is too small. Size: kQpDumpCapacity.
  static constexpr std::size_t kQpDumpCapacity =
      qp::formatProblemCapacity<kQpVars, kQpRows, kQpCones, kQpConeDim>();
  [[nodiscard]] std::size_t dumpLastQp(char* buf, std::size_t cap, const char* name) const {
    return qp::formatProblem(qp_.problem, name, buf, cap);
  }

 private:
  // What earlier ticks left for this one.
  struct History {
    bool have_time = false;  // controller clock
    double last_now_s = 0.0;
    double start_s = 0.0;
    bool have_joint_stamp = false;
    double last_joint_stamp_s = 0.0;
    bool have_valid_state = false;  // the last usable sample and its model
    double last_valid_s = 0.0;
    double last_valid_stamp_s = 0.0;  // its joint stamp (payload residual over one tick)
    Vec7<double> last_q = Vec7<double>::Zero();
    Vec7<double> last_qd = Vec7<double>::Zero();
    Vec7<double> last_g = Vec7<double>::Zero();
    Mat7<double> last_M = Mat7<double>::Identity();
    Vec7<double> last_b = Vec7<double>::Zero();
    bool have_last_tau = false;  // the last command written
    Vec7<double> last_tau = Vec7<double>::Zero();
    // The torque acting over the tick after the last command (last_tau, or with a delay the
    // oldest pending one): the frozen-joint prediction's input (frozen_sensor.hpp).
    Vec7<double> acting_tau = Vec7<double>::Zero();
    Vec3<double> last_n = Vec3<double>::UnitX();  // closest-point fallback direction
    PendingCommands pending{};  // written, not yet acting (command_timing.delay_ticks > 0)
  };
  // The joint state at the start of the tick over which this tick's command first acts
  // (command_timing.hpp; the measured state when there is no delay).
  struct CommandStart {
    Vec7<double> q_rad = Vec7<double>::Zero();
    Vec7<double> qd_rad_s = Vec7<double>::Zero();
  };
  // Payload estimation: estimator state, the freeze decision for the next tick and the
  // estimate added to this tick's M (the m_eq bound).
  struct PayloadTracking {
    PayloadEstimatorState estimator{};
    bool freeze_next = true;
    double mass_in_M_kg = 0.0;
  };
  // QP storage (plain structs sized at compile time). The retreat QP has its own, so the
  // tracking QP (lastProblem(), its warm start) is the same whether or not a retreat is
  // computed.
  struct QpStorage {
    QpProblem problem{};
    QpSolution solution{};
    QpWorkspace workspace{};
    qp::Settings settings = qp::controllerSettings();
    // Of settings.max_work, what the tracking solve leaves to the retreat in any case
    // (configure: qp::controllerRetreatReserveWork).
    int retreat_reserve_work = 0;
    QpProblem retreat_problem{};
    QpSolution retreat_solution{};
    QpWorkspace retreat_workspace{};
  };
  // Time scaling of the trajectory (time_scaling.hpp).
  struct TaskTiming {
    PhaseClock phase{};
    double phase_updated_at_s = 0.0;
    double rate_target = 1.0;  // from the last tick's tracking error
  };
  // Joint velocity from positions (velocity_estimator.hpp): the window, and the error bound
  // of this tick's estimate (zero when the estimator is off).
  struct VelocityTracking {
    VelocityEstimatorState window{};
    Vec7<double> qd_rad_s = Vec7<double>::Zero();
    Vec7<double> error_bound_rad_s = Vec7<double>::Zero();
  };
  struct MassInverse {  // this tick's L^-1 and M^-1
    Mat7<double> Linv = Mat7<double>::Identity();
    Mat7<double> Minv = Mat7<double>::Identity();
  };

  // ---- The tick, in pipeline order (controller.cpp, controller_inputs.cpp,
  // controller_qp.cpp, controller_select.cpp, controller_report.cpp).
  Command runTick(const hal::JointStateMsg& js, const hal::ObstacleMsg& obs, double now_s,
                  std::uint32_t faults, TickTrace& trace);
  Command controlLaw(const TickDynamics& dyn, double now_s, bool obstacle_fresh,
                     const Command& brake, TickTrace& trace);
  // Inputs.
  double readClock(double now_s, std::uint32_t& faults);
  JointReading readJointState(const hal::JointStateMsg& js);
  bool velocityPlausible(const Vec7<double>& qd_rad_s) const;
  void estimateJointVelocity(const hal::JointStateMsg& js, hal::JointStateMsg& state,
                             JointReading& reading);
  bool jointReadingFrozen(const hal::JointStateMsg& js, const JointReading& r);
  Command holdLastValid(std::uint32_t faults, double now_s);
  bool brakeFromPrediction(double now_s, Vec7<double>& tau_Nm);
  Command holdAfterModelFailure(std::uint32_t faults) const;
  // Model.
  bool updateDynamics(const hal::JointStateMsg& js, bool out_of_range, PayloadTrace& trace);
  bool updatePayload(const hal::JointStateMsg& js, bool out_of_range, PayloadTrace& trace);
  void keepValidState(const hal::JointStateMsg& js, double now_s, TickTrace& trace);
  TickDynamics dynamics(const hal::JointStateMsg& js) const;
  TickDynamics dynamicsAtCommandStart(const TickDynamics& dyn);
  // Task and QP. dyn: the tick's measured state; at_command: the same tick's dynamics from
  // the state at which the command starts to act (= dyn without a delay).
  bool taskStage(const TickDynamics& dyn, double now_s, TaskTrace& trace);
  JointStateUncertainty jointStateUncertainty() const;
  bool assembleTrackingQp(const TickDynamics& dyn, const TickDynamics& at_command,
                          const Vec6<double>& xdd_c);
  bool energyStage(const TickDynamics& dyn, const TickDynamics& at_command, double now_s,
                   bool fresh, std::uint32_t& faults, ObstacleTrace& trace);
  bool armRowsStage(const TickDynamics& dyn, double now_s, const ObstacleTrace& obstacle,
                    std::uint32_t& faults, ArmRowsTrace& trace);
  ArmPairParams armPairParams(const ObstacleTrace& obstacle) const;
  bool robustLinkContact(const TickDynamics& dyn, const ArmPairTerm& t, EnergyContact& c) const;
  void evaluateContact(const TickDynamics& dyn, const TickDynamics& at_command, double now_s,
                       std::uint32_t& faults, ObstacleTrace& trace);
  double usedDistance(const ClosestPoints& cp, double now_s, ObstacleTrace& trace) const;
  double limitDistance(const ObstacleTrace& trace, const TickDynamics& at_command) const;
  void boundNormalUncertainty(const TickDynamics& dyn, const ClosestPoints& cp, double& m_eq_kg,
                              ObstacleTrace& trace) const;
  bool addEnergyConstraint(const TickDynamics& dyn, const EnergyContact& contact, double E_lim_J);
  // Selection.
  SolveTrace solveTrackingQp(std::uint32_t& faults);
  Command selectCommand(const TickDynamics& dyn, const Command& brake, const TickTrace& trace,
                        RetreatTrace& retreat);
  bool solveRetreat(const Row7<double>& a, const Vec7<double>& tau_ref, int tracking_work,
                    RetreatTrace& retreat);
  AppliedTrace appliedTrace(const TickDynamics& dyn, const ObstacleTrace& obstacle,
                            const Vec7<double>& tau) const;
  // Post-processing and output.
  Command postProcess(const Command& selected);
  void integrateModelAcceleration(const Vec7<double>& acting_tau_Nm);
  void decidePayloadFreeze(const Command& out, const ObstacleTrace& obstacle);
  void writeReport(double now_s, const TickTrace& trace, const Command& out,
                   StepReport& report) const;

  Model<double> model_;
  Data<double> data_;
  // The classical J̇q̇ recursion along the chain at this tick's (q, qd) (pointBiasChain),
  // formed once with the model (updateDynamics) for every point that needs J̇q̇: the payload
  // point, the tool's contact point and the whole-arm pairs.
  PointBiasChain<double> bias_chain_{};
  ControllerConfig cfg_{};
  JointLimitParams qp_limits_{};  // cfg_.limits tightened by cfg_.limit_margin (configure)
  Trajectory traj_{};
  bool configured_ = false;
  TaskTiming task_{};
  History history_{};
  JointFreezeState joint_freeze_{};
  DeadReckoningState dead_reckoning_{};  // over a joint-state outage (dead_reckoning.hpp)
  ObstacleTracker obstacle_{};
  PayloadTracking payload_{};
  MassInverse mass_inverse_{};
  VelocityTracking velocity_{};
  CommandStart command_start_{};
  QpStorage qp_{};
  ArmBodies arm_bodies_{};    // the link capsules and the tool's (configure)
  ArmPairTerms arm_pairs_{};  // this tick's link pairs (keeps each pair's n for the next)
};

}  // namespace lwr::control
