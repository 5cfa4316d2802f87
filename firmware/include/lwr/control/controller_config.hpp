// Controller configuration (every field documented with units and default in
// docs/controller.md). Plain struct; Controller::configure() validates it.
#pragma once

#include "lwr/common/types.hpp"
#include "lwr/control/command_timing.hpp"
#include "lwr/control/dead_reckoning.hpp"
#include "lwr/control/energy_constraint.hpp"
#include "lwr/control/frozen_sensor.hpp"
#include "lwr/control/joint_limits.hpp"
#include "lwr/control/payload_estimator.hpp"
#include "lwr/control/task.hpp"
#include "lwr/control/time_scaling.hpp"
#include "lwr/control/velocity_estimator.hpp"

namespace lwr::control {

// Energy rows for the arm's links (docs/controller.md "Whole-arm rows", docs/method.md §11):
// besides the tool's row or cone, one signed row (eq. 14, 15) for every link capsule whose
// pair with the sensed obstacle needs one (the selection rule of arm_pairs.hpp). Off by
// default (the paper constrains the end effector only).
struct WholeArmParams {
  bool enabled = false;
  // Radius of the capsules of link_0..link_6 (segment from a link's origin to the next
  // joint's, arm_bodies.hpp): at least the real links' envelope.
  double link_radius_m = 0.06;
  // A link pair whose equivalent mass exceeds this gets no row: the torques barely move its
  // point along n (J_C ~ 0, e.g. link_1 pushed towards its own axis), where the one-tick
  // prediction is unreliable (arm_pairs.hpp, max_equivalent_mass_kg).
  double max_equivalent_mass_kg = 1e4;
  // No jump at the zone's edge (arm_pairs.hpp, lead_decel_m_s2): beyond d_max a link's limit
  // grows as the energy it sheds braking at lead_decel_m_s2 along n, up to where its speed
  // limit exceeds lead_speed_m_s (a bound on any link point's speed). 0: the paper's edge.
  double lead_decel_m_s2 = 2.0;
  double lead_speed_m_s = 3.0;
};

struct ControllerConfig {
  double dt_s = 1e-3;  // control period, also the prediction step of eq. 13

  // Task (eq. 11, 16).
  TaskGains gains{};
  Vec6<double> Qt = Vec6<double>::Ones();    // task weight diagonal
  double epsilon = 1e-4;                     // regularisation weight (eps << 1)
  Vec7<double> Qr = Vec7<double>::Ones();    // regularisation weight diagonal
  bool regularize_to_damped_gravity = true;  // tau_ref = g - null_damping M qd (else 0, paper)
  double null_damping_1_s = 5.0;             // inertia-scaled damping in tau_ref

  // Trajectory time scaling (reference governor, time_scaling.hpp): off by default; the
  // simulator turns it on by default where the energy constraint is on (docs/scenarios.md).
  TimeScalingParams time_scaling{};

  // Limits (eq. 12) and the braking formulation.
  JointLimitParams limits = defaultJointLimits();
  // The QP enforces the velocity limits scaled by (1 - limit_margin) and the position
  // range shrunk by limit_margin x half-range at each end (torque limits unchanged:
  // the command is exact). Why: eq. 13 is a one-step Euler prediction on the model; the
  // plant integrates the true dynamics over the tick (and at finer substeps), so a bound
  // held exactly on the prediction can be exceeded on the plant by the prediction error
  // (measured ~0.1% in the scenarios). The margin keeps the TRUE limits strict. In [0, 0.5).
  double limit_margin = 0.01;

  // Energy constraint (eq. 4-9, 14, 15).
  EnergyParams energy{};

  // When the written torque acts (command_timing.hpp, docs/controller.md "Command timing"):
  // a known actuator delay of 0..2 ticks, and up to 3 ticks over which the drive may repeat
  // a command (FRI: a lost answer). Both 0 (default): the paper's prediction. A hold needs
  // the signed energy row (the cone variants are refused with hold_ticks > 0).
  CommandTimingParams command_timing{};

  // End-effector geometry: capsule a-b in the link_7 frame, radius.
  Vec3<double> ee_capsule_a_m = Vec3<double>(0.0, 0.0, 0.0);
  Vec3<double> ee_capsule_b_m = Vec3<double>(0.0, 0.0, 0.10);
  double ee_radius_m = 0.06;
  // Energy rows for the links (needs no command delay or hold: configure refuses them
  // together).
  WholeArmParams whole_arm{};

  // Fallback: damped braking tau = g(q) - brake_damping M(q) qd (energy decays as
  // exp(-2 brake_damping t)); the damping part is scaled down to fit tau limits.
  double brake_damping_1_s = 20.0;

  // Input checks.
  double q_tolerance_rad = 0.05;        // q beyond limits by more: out of range (braking)
  double qd_plausible_factor = 1.5;     // |qd_i| > factor * qd_max_i: out of range
  double joint_state_timeout_s = 0.01;  // hold-last-valid braking this long, then gravity only
  // Joint velocity from the positions (velocity_estimator.hpp, docs/controller.md "Joint
  // velocity from positions"): off by default (qd as the message reports it). On, the
  // message's qd is ignored (it may be NaN) and the estimate's error bound tightens the
  // joint-limit rows and the energy row or cone.
  VelocityEstimatorParams velocity_estimator{};
  // Frozen joint sensor (frozen_sensor.hpp, docs/controller.md "Frozen sensors"): a reading
  // that repeats while the model, driven by the applied torque, says the arm moved by more
  // than threshold_rad, for detect_s: kJointStateFrozen, hold-last-valid. Off by default.
  JointFreezeParams joint_freeze{};
  // Over a joint-state outage (no usable sample: invalid, stale, frozen), brake from the
  // model's prediction of the state instead of the last valid one (dead_reckoning.hpp,
  // docs/controller.md "Joint state lost"). Off by default: hold-last-valid braking for
  // joint_state_timeout_s, then gravity at the last valid q.
  DeadReckoningParams joint_dead_reckoning{};

  // Obstacle sensor.
  double max_obstacle_speed_m_s = 1.6;  // worst-case human speed when the data is stale
  // Stated bound on the obstacle's acceleration (a person's: docs/controller.md "Moving
  // obstacles"). > 0: the signed row allows for the obstacle speeding up towards C over the
  // prediction and E_lim is taken where C and the obstacle will be one tick ahead. 0: the
  // obstacle's velocity is held and E_lim is taken at the current distance (the paper).
  double max_obstacle_accel_m_s2 = 0.0;
  double obstacle_timeout_s = 0.1;  // no fresh obstacle for longer: damped braking
  // Frozen obstacle sensor (frozen_sensor.hpp): a position that does not change for
  // detect_s while the reported velocity is at least min_speed_m_s: kObstacleFrozen, stale
  // from the last changing message. Off by default.
  ObstacleFreezeParams obstacle_freeze{};
  bool use_measurement_age = true;          // shrink d by max speed * (now - stamp) every tick
  double obstacle_distance_margin_m = 0.0;  // subtracted from d (sensor noise, e.g. 3 sigma)
  double max_plausible_obstacle_speed_m_s = 5.0;  // |pdot_O| above: kObstacleInvalid
  bool credit_receding_obstacle = false;          // false: n^T pdot_O clamped to <= 0 in v (eq. 3)
  double payload_max_kg = 0.0;  // at the tool point; m_eq bounded by payload_mass.hpp
  // Energy row infeasible (or the solver point rejected) while the obstacle approaches
  // along n or d < d_safe: retreat at full available torque (Mode::kRetreat, maximise
  // -n^T a_C within the torque box and joint-limit rows) instead of damped braking.
  // Damped braking only removes the arm's energy; it cannot reduce the relative speed of
  // a human that is faster than the arm can brake (docs/reliability.md, human runs).
  bool retreat_when_infeasible = true;
  // Online payload mass estimate m_hat in [0, payload_max_kg] at payload_estimator.com_m
  // (payload_estimator.hpp), added to g, b (and M) of the model every tick: gravity
  // compensation, braking torque, task cost and the one-step prediction (eq. 13, 14).
  // Off by default (nominal model, paper).
  PayloadEstimatorParams payload_estimator{};
  // Obstacle position filter (obstacle_filter.hpp; sigma = tau_f = 0: off, the measurement
  // is used as is). sigma: the sensor's stated per-axis position noise; sigma_v: stated
  // per-axis noise of its velocity (when the message has one); tau_f: time constant of the
  // first-order predictive filter. When on, d is reduced by 3 sqrt(P) + L (filtered noise
  // std, lag bound) and the energy row is made robust to the resulting error of n.
  double obstacle_position_sigma_m = 0.0;
  double obstacle_velocity_sigma_m_s = 0.0;
  double obstacle_filter_time_constant_s = 0.0;

  // Command checks.
  double max_torque_rate_Nm_s = 0.0;  // |dtau/dt| limit, 0 = off
  double accept_tolerance = 1e-6;     // relative violation accepted on a solver point
};

// Every value finite and in its documented range (configure() refuses the rest).
[[nodiscard]] bool valid(const ControllerConfig& c);

}  // namespace lwr::control
