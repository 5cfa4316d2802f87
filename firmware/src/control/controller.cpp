// The controller step (see controller.hpp and docs/controller.md for the pipeline,
// safe behaviours and fault semantics).
#include "lwr/control/controller.hpp"

#include <cmath>

namespace lwr::control {

namespace {

bool finite(double x) { return std::isfinite(x); }

// Relative tolerance for accepting a point on a bound.
double tolFor(double bound, double rel) { return rel * (1.0 + std::fabs(bound)); }

bool validConfig(const ControllerConfig& c) {
  if (!(c.dt_s > 0.0 && c.dt_s < 1.0)) return false;
  if (!c.gains.kp.allFinite() || !c.gains.kd.allFinite() || (c.gains.kp.array() < 0.0).any() ||
      (c.gains.kd.array() < 0.0).any())
    return false;
  if (!c.Qt.allFinite() || (c.Qt.array() < 0.0).any()) return false;
  if (!c.Qr.allFinite() || !(c.Qr.array() > 0.0).all()) return false;
  if (!(finite(c.epsilon) && c.epsilon > 0.0)) return false;
  if (!(finite(c.null_damping_1_s) && c.null_damping_1_s >= 0.0)) return false;
  const JointLimitParams& l = c.limits;
  if (!l.q_min_rad.allFinite() || !l.q_max_rad.allFinite() || !l.qd_max_rad_s.allFinite() ||
      !l.tau_max_Nm.allFinite() || !l.brake_decel_rad_s2.allFinite())
    return false;
  if (!(l.q_max_rad.array() > l.q_min_rad.array()).all()) return false;
  if (!(l.qd_max_rad_s.array() > 0.0).all() || !(l.tau_max_Nm.array() > 0.0).all() ||
      !(l.brake_decel_rad_s2.array() > 0.0).all())
    return false;
  if (!(finite(l.return_gain_1_s) && l.return_gain_1_s >= 0.0)) return false;
  if (c.time_scaling.enabled && !valid(c.time_scaling)) return false;
  if (!(finite(c.limit_margin) && c.limit_margin >= 0.0 && c.limit_margin < 0.5)) return false;
  if (!valid(c.energy)) return false;
  if (!c.ee_capsule_a_m.allFinite() || !c.ee_capsule_b_m.allFinite()) return false;
  if (!(finite(c.ee_radius_m) && c.ee_radius_m >= 0.0)) return false;
  if (!(finite(c.brake_damping_1_s) && c.brake_damping_1_s >= 0.0 &&
        c.brake_damping_1_s * c.dt_s < 1.0))
    return false;
  if (!(finite(c.q_tolerance_rad) && c.q_tolerance_rad >= 0.0)) return false;
  if (!(finite(c.qd_plausible_factor) && c.qd_plausible_factor >= 1.0)) return false;
  if (!(finite(c.joint_state_timeout_s) && c.joint_state_timeout_s >= 0.0)) return false;
  if (!(finite(c.max_obstacle_speed_m_s) && c.max_obstacle_speed_m_s >= 0.0)) return false;
  if (!(finite(c.obstacle_timeout_s) && c.obstacle_timeout_s >= 0.0)) return false;
  if (!(finite(c.obstacle_distance_margin_m) && c.obstacle_distance_margin_m >= 0.0)) return false;
  if (!(finite(c.max_plausible_obstacle_speed_m_s) && c.max_plausible_obstacle_speed_m_s > 0.0))
    return false;
  if (!(finite(c.payload_max_kg) && c.payload_max_kg >= 0.0)) return false;
  if (c.payload_estimator.enabled && !valid(c.payload_estimator)) return false;
  if (!(finite(c.obstacle_position_sigma_m) && c.obstacle_position_sigma_m >= 0.0 &&
        c.obstacle_position_sigma_m < 1.0))
    return false;
  if (!(finite(c.obstacle_velocity_sigma_m_s) && c.obstacle_velocity_sigma_m_s >= 0.0 &&
        c.obstacle_velocity_sigma_m_s < 10.0))
    return false;
  if (!(finite(c.obstacle_filter_time_constant_s) && c.obstacle_filter_time_constant_s >= 0.0 &&
        c.obstacle_filter_time_constant_s < 10.0))
    return false;
  if (!(finite(c.max_torque_rate_Nm_s) && c.max_torque_rate_Nm_s >= 0.0)) return false;
  if (!(finite(c.accept_tolerance) && c.accept_tolerance > 0.0 && c.accept_tolerance < 1.0))
    return false;
  return true;
}

// Obstacle message content check (the `valid` flag is checked by the caller).
bool obstacleContentOk(const hal::ObstacleMsg& o, double max_speed_m_s) {
  if (!finite(o.stamp_s) || !o.position_m.allFinite()) return false;
  if (o.has_velocity && !o.velocity_m_s.allFinite()) return false;
  constexpr double kMaxCoord = 100.0;  // m: anything farther is not a measurement
  if (!(o.position_m.cwiseAbs().maxCoeff() < kMaxCoord)) return false;
  if (o.has_velocity && !(o.velocity_m_s.norm() <= max_speed_m_s)) return false;
  switch (o.shape) {
    case hal::ObstacleShape::kSphere:
      return finite(o.radius_m) && o.radius_m >= 0.0 && o.radius_m < kMaxCoord;
    case hal::ObstacleShape::kCapsule:
      return finite(o.radius_m) && o.radius_m >= 0.0 && o.radius_m < kMaxCoord &&
             o.segment_end_m.allFinite() && o.segment_end_m.cwiseAbs().maxCoeff() < kMaxCoord;
    case hal::ObstacleShape::kBox:
      return o.half_extents_m.allFinite() && (o.half_extents_m.array() >= 0.0).all() &&
             o.half_extents_m.maxCoeff() < kMaxCoord;
  }
  return false;
}

}  // namespace

Controller::Controller() : model_(makeLwr4Model<double>()) {}

Controller::Controller(const Model<double>& model) : model_(model) {}

Status Controller::configure(const ControllerConfig& cfg, const TrajectoryParams& traj) {
  configured_ = false;
  if (!validConfig(cfg)) return Status::kInvalidArgument;
  const Status st = traj_.configure(traj);
  if (!ok(st)) return st;
  cfg_ = cfg;
  qp_limits_ = cfg.limits;
  {
    const double m = cfg.limit_margin;
    const Vec7<double> half = 0.5 * (cfg.limits.q_max_rad - cfg.limits.q_min_rad);
    qp_limits_.q_min_rad = cfg.limits.q_min_rad + m * half;
    qp_limits_.q_max_rad = cfg.limits.q_max_rad - m * half;
    qp_limits_.qd_max_rad_s = (1.0 - m) * cfg.limits.qd_max_rad_s;
  }
  configured_ = true;
  reset();
  return Status::kOk;
}

void Controller::reset() {
  if (traj_.configured()) {
    const TrajectoryParams p = traj_.params();
    (void)traj_.configure(p);  // clears the start
  }
  problem_.reset();
  solution_ = QpSolution{};
  workspace_ = QpWorkspace{};
  have_time_ = false;
  have_joint_stamp_ = false;
  have_valid_state_ = false;
  have_last_tau_ = false;
  have_obstacle_ = false;
  resetObstacleFilter(obstacle_filter_);
  last_n_ = Vec3<double>::UnitX();
  resetPayloadEstimator(payload_);
  payload_freeze_next_ = true;
  phase_.reset(0.0);
  phase_updated_at_s_ = 0.0;
  rate_target_ = 1.0;
}

// Damped braking (fallback): tau = g - s * kappa * M qd with the largest s in [0, 1]
// such that tau is within limits (if g alone is outside, it is clipped). With exact
// gravity compensation, d/dt(1/2 qd^T M qd) = -s kappa qd^T M qd <= 0: it only removes
// kinetic energy, so it never increases S towards any obstacle.
void Controller::brakingTorque(const Vec7<double>& g, const Mat7<double>& M, const Vec7<double>& qd,
                               Vec7<double>& tau) const {
  const Vec7<double>& tmax = cfg_.limits.tau_max_Nm;
  Vec7<double> gc = g;
  if (!gc.allFinite()) gc.setZero();
  gc = gc.cwiseMax(-tmax).cwiseMin(tmax);
  Vec7<double> damp = Vec7<double>::Zero();
  if (qd.allFinite() && M.allFinite()) damp = -cfg_.brake_damping_1_s * (M * qd);
  if (!damp.allFinite()) damp.setZero();
  double s = 1.0;
  for (int i = 0; i < kDof; ++i) {
    const double room = damp(i) > 0.0 ? tmax(i) - gc(i) : tmax(i) + gc(i);
    const double mag = std::fabs(damp(i));
    if (mag > room && mag > 0.0) s = std::fmin(s, room / mag);
  }
  if (!(s >= 0.0)) s = 0.0;
  tau = gc + s * damp;
}

bool Controller::pointSatisfiesConstraints(const QpProblem& p, const Vec7<double>& x) const {
  if (!x.allFinite()) return false;
  const double rel = cfg_.accept_tolerance;
  for (int i = 0; i < kQpVars; ++i) {
    if (x(i) < p.lb(i) - tolFor(p.lb(i), rel)) return false;
    if (x(i) > p.ub(i) + tolFor(p.ub(i), rel)) return false;
  }
  const Eigen::Matrix<double, kQpRows, 1> Ax = p.A * x;
  for (int r = 0; r < kQpRows; ++r) {
    if (std::isfinite(p.lbA(r)) && Ax(r) < p.lbA(r) - tolFor(p.lbA(r), rel)) return false;
    if (std::isfinite(p.ubA(r)) && Ax(r) > p.ubA(r) + tolFor(p.ubA(r), rel)) return false;
  }
  for (int c = 0; c < kQpCones; ++c) {
    const qp::Cone<kQpVars, kQpConeDim>& k = p.cones[c];
    if (!k.enabled) continue;
    const double rhs = k.c.dot(x) + k.d;
    if ((k.F * x + k.g).norm() > rhs + tolFor(rhs, rel)) return false;
  }
  return true;
}

// Retreat (Mode::kRetreat, docs/controller.md "Retreat"). The retreat acceleration of C
// along -n is -n^T a_C = -(a (tau - b) + n^T Jdot_v qd) with a = J_C M^-1 (eq. 13, 14), so
// maximising it over the torque box and the joint-limit rows (eq. 12, 13 + braking) is
// the LP  min a tau  s.t. the same bounds and rows 0..6 as the tracking QP. It is solved
// as the strictly convex QP  min 1/2 |tau - tau_ref|^2 + w a tau  with the project's
// solver: the projection of tau_ref - w a^T onto the feasible polytope. Its LP value is
// within |tau_LP - tau_ref|^2 / (2 w) of the LP optimum (compare the QP objective at
// tau_QP and tau_LP); with w |a| = kRetreatWeight |tau_max| and both points in the box
// that is <= 2 |tau_max| |a| / kRetreatWeight: 1e-4 of the LP's range 2 |tau_max| |a|
// (tests/control/test_retreat.cpp checks it against scipy's linprog). A larger weight
// would push the unconstrained minimiser (|.| ~ kRetreatWeight |tau_max|) to where its
// rounding reaches the solver's feasibility tolerance (1e-9). tau_ref (damped braking) only
// breaks ties along directions the LP does not care about (joints with a_i ~ 0).
bool Controller::solveRetreat(const Row7<double>& a, const Vec7<double>& tau_ref,
                              StepReport& report) {
  constexpr double kRetreatWeight = 1e4;
  // An active-set step per working-set change; a vertex of 7 variables needs ~7 adds plus
  // a few exchanges. Bounded well below the compile-time bound: this second solve runs
  // only in ticks where the first one failed (its cost adds to that tick's budget).
  constexpr int kRetreatMaxIterations = 6 * kQpVars;
  const double a_norm = a.norm();
  const double tau_norm = cfg_.limits.tau_max_Nm.norm();
  // J_C ~ 0 (C cannot move along n, or m_eq = 1e9 fallback): nothing to retreat with.
  if (!(a_norm > 1e-9) || !finite(a_norm) || !tau_ref.allFinite()) return false;
  QpProblem& p = retreat_problem_;
  p.lb = problem_.lb;
  p.ub = problem_.ub;
  p.A = problem_.A;
  p.lbA = problem_.lbA;
  p.ubA = problem_.ubA;
  p.A.row(kQpEnergyRow).setZero();  // the energy row / cone is what cannot be met
  p.lbA(kQpEnergyRow) = -qp::kInf;
  p.ubA(kQpEnergyRow) = qp::kInf;
  p.cones[0] = qp::Cone<kQpVars, kQpConeDim>{};
  p.H.setIdentity();
  const double w = kRetreatWeight * tau_norm / a_norm;
  p.f = w * a.transpose() - tau_ref;
  qp::Settings st = settings_;
  st.warm_start = false;  // a different objective every tick: no useful working set
  st.max_iterations = kRetreatMaxIterations;
  const qp::SolveStatus rs = qp::solve(p, retreat_workspace_, retreat_solution_, st);
  report.retreat_iterations = retreat_solution_.iterations;
  if (!(rs == qp::SolveStatus::kOptimal || rs == qp::SolveStatus::kIterationLimit)) return false;
  if (!pointSatisfiesConstraints(p, retreat_solution_.x)) return false;
  return true;
}

// The model of this tick is unusable (update, payload terms or Cholesky failed): brake
// with the last valid model, as for an unusable joint sample.
void Controller::holdLastValidAfterModelFailure(std::uint32_t faults, double now_s,
                                                hal::TorqueCommandMsg& command,
                                                StepReport& report) {
  Vec7<double> tau = Vec7<double>::Zero();
  if (have_valid_state_) brakingTorque(last_g_, last_M_, last_qd_, tau);
  finish(tau, Mode::kHoldLastValid, faults | kModelFailure, now_s, command, report);
}

void Controller::finish(const Vec7<double>& tau_in, Mode mode, std::uint32_t faults, double now_s,
                        hal::TorqueCommandMsg& command, StepReport& report) {
  // Command checks: finite, within tau limits, optional rate limit.
  const Vec7<double>& tmax = cfg_.limits.tau_max_Nm;
  Vec7<double> tau = tau_in;
  if (!tau.allFinite()) {
    faults |= kCommandNonFinite;
    tau = have_valid_state_ ? last_g_ : Vec7<double>::Zero();
    if (!tau.allFinite()) tau.setZero();
  }
  bool clamped = false;
  for (int i = 0; i < kDof; ++i) {
    const double t = std::fmin(std::fmax(tau(i), -tmax(i)), tmax(i));
    if (std::fabs(t - tau(i)) > 1e-6) clamped = true;
    tau(i) = t;
  }
  if (cfg_.max_torque_rate_Nm_s > 0.0 && have_last_tau_) {
    const double step = cfg_.max_torque_rate_Nm_s * cfg_.dt_s;
    for (int i = 0; i < kDof; ++i) {
      const double t = std::fmin(std::fmax(tau(i), last_tau_(i) - step), last_tau_(i) + step);
      if (std::fabs(t - tau(i)) > 1e-9) clamped = true;
      tau(i) = t;
    }
  }
  if (clamped) faults |= kCommandClamped;
  last_tau_ = tau;
  have_last_tau_ = true;

  command.stamp_s = now_s;
  command.tau_Nm = tau;
  command.fault_flags = faults;
  command.status_word =
      packStatusWord(mode, static_cast<std::uint8_t>(report.solver_status), report.iterations);
  report.t_s = now_s;
  report.mode = mode;
  report.faults = faults;
  report.tau_Nm = tau;
  // Payload estimator freeze rule for the NEXT tick (its residual covers the torque written
  // now): no learning while the obstacle is (conservatively) near the tool -- a contact
  // force would be read as payload -- nor after a tick whose state or model was not
  // trusted. The distance is the one used by the energy constraint (margins, age).
  // Without a known obstacle the rule can only freeze if the constraint is on.
  constexpr std::uint32_t kUntrusted =
      kJointStateInvalid | kJointStateNonFinite | kJointStateOutOfRange | kJointStateTimeout |
      kTimestampNotAdvancing | kModelFailure | kObstacleInsideRobot | kCommandNonFinite;
  const bool energy_on = cfg_.energy.variant != EnergyVariant::kNone;
  const bool near =
      report.obstacle_known ? !(report.d_m >= cfg_.payload_estimator.freeze_distance_m) : energy_on;
  payload_freeze_next_ = (faults & kUntrusted) != 0U || near || mode == Mode::kNotConfigured;
}

void Controller::step(const hal::JointStateMsg& js, const hal::ObstacleMsg& obs, double now_s,
                      hal::TorqueCommandMsg& command, StepReport& report) {
  report = StepReport{};
  // The held payload estimate (it is in last_g_, used by the hold-last-valid paths); step 2
  // overwrites both when it learns.
  if (configured_ && cfg_.payload_estimator.enabled) {
    report.payload_estimate_kg = payload_.m_hat_kg;
    report.payload_estimate_frozen = true;
  }
  std::uint32_t faults = 0;
  const double dt = cfg_.dt_s;

  // ---- 0. Configuration and controller clock.
  if (!configured_) {
    Vec7<double> tau = Vec7<double>::Zero();
    if (have_valid_state_) tau = last_g_;
    finish(tau, Mode::kNotConfigured, kConfigInvalid, finite(now_s) ? now_s : 0.0, command, report);
    return;
  }
  if (!finite(now_s) || (have_time_ && !(now_s > last_now_s_))) {
    faults |= kTimestampNotAdvancing;
    now_s = have_time_ ? last_now_s_ + dt : 0.0;  // synthetic clock: keep staleness counting
  }
  if (!have_time_) start_s_ = now_s;
  have_time_ = true;
  last_now_s_ = now_s;

  // ---- 1. Validate the joint state.
  const JointLimitParams& lim = cfg_.limits;
  bool usable = true;
  bool out_of_range = false;
  if (!js.valid) {
    faults |= kJointStateInvalid;
    usable = false;
  } else if (!finite(js.stamp_s) || !js.q_rad.allFinite() || !js.qd_rad_s.allFinite()) {
    faults |= kJointStateNonFinite;
    usable = false;
  } else if (have_joint_stamp_ && !(js.stamp_s > last_joint_stamp_s_)) {
    faults |= kTimestampNotAdvancing;
    usable = false;
  } else {
    for (int i = 0; i < kDof; ++i) {
      if (js.q_rad(i) < lim.q_min_rad(i) - cfg_.q_tolerance_rad ||
          js.q_rad(i) > lim.q_max_rad(i) + cfg_.q_tolerance_rad ||
          std::fabs(js.qd_rad_s(i)) > cfg_.qd_plausible_factor * lim.qd_max_rad_s(i))
        out_of_range = true;
    }
    if (out_of_range) faults |= kJointStateOutOfRange;
  }
  if (usable && finite(js.stamp_s)) {
    last_joint_stamp_s_ = js.stamp_s;
    have_joint_stamp_ = true;
  }

  if (!usable) {
    // No usable sample: brake with the last valid model (damping only while the last
    // velocity is recent, then gravity compensation only: stale damping could push).
    Vec7<double> tau = Vec7<double>::Zero();
    if (have_valid_state_) {
      if (now_s - last_valid_s_ <= cfg_.joint_state_timeout_s) {
        brakingTorque(last_g_, last_M_, last_qd_, tau);
      } else {
        faults |= kJointStateTimeout;
        tau = last_g_;
      }
    } else {
      faults |= kJointStateTimeout;
    }
    finish(tau, Mode::kHoldLastValid, faults, now_s, command, report);
    return;
  }

  const Vec7<double>& q = js.q_rad;
  const Vec7<double>& qd = js.qd_rad_s;

  // ---- 2. Model update.
  if (!ok(updateModel(model_, data_, q, qd)) || !data_.cholesky_ok) {
    holdLastValidAfterModelFailure(faults, now_s, command, report);
    return;
  }
  // Payload estimation (payload_estimator.hpp): learn from the residual of the NOMINAL
  // model over the last tick, then add m_hat to g, b (and M) so that gravity compensation
  // (tau_ref, braking), the task cost and every one-step prediction (eq. 13, 14) see it.
  payload_mass_in_M_kg_ = 0.0;
  if (cfg_.payload_estimator.enabled) {
    const PayloadEstimatorParams& pe = cfg_.payload_estimator;
    Mat3x7<double> J_p;
    Vec3<double> jdqd_p;
    if (!ok(payloadPointTerms(model_, data_, pe.com_m, qd, J_p, jdqd_p))) {
      holdLastValidAfterModelFailure(faults, now_s, command, report);
      return;
    }
    // One tick exactly between the two samples (a missed or rejected tick: no sample).
    const double dt_meas = js.stamp_s - last_valid_stamp_s_;
    bool sampled_ok = false;
    if (have_valid_state_ && have_last_tau_ && dt_meas > 0.5 * dt && dt_meas < 1.5 * dt) {
      Vec7<double> r, y;
      if (ok(payloadResidual(data_.M, data_.b, J_p, jdqd_p, model_.gravity_m_s2, qd, last_qd_,
                             last_tau_, dt_meas, r, y)) &&
          ok(updatePayloadEstimate(pe, cfg_.payload_max_kg, dt_meas, r, y,
                                   payload_freeze_next_ || out_of_range, payload_))) {
        sampled_ok = !payload_.frozen;
      }
    }
    report.payload_estimate_frozen = !sampled_ok;
    report.payload_estimate_kg = payload_.m_hat_kg;
    addPayloadToModel(payload_.m_hat_kg, J_p, jdqd_p, model_.gravity_m_s2, pe.add_inertia, data_);
    if (pe.add_inertia) payload_mass_in_M_kg_ = payload_.m_hat_kg;
    if (pe.add_inertia && !ok(choleskyFactor(data_))) {
      holdLastValidAfterModelFailure(faults, now_s, command, report);
      return;
    }
  }
  have_valid_state_ = true;
  last_valid_s_ = now_s;
  last_valid_stamp_s_ = js.stamp_s;
  last_q_ = q;
  last_qd_ = qd;
  last_g_ = data_.g;
  last_M_ = data_.M;
  // L^{-1} column by column: Eigen's matrix right-hand-side triangular solve has a heap
  // fallback on newlib, the vector one has none (docs/targets.md, finding 1).
  Linv_.setIdentity();
  for (int j = 0; j < kDof; ++j) {
    Vec7<double> col = Linv_.col(j);
    data_.L.triangularView<Eigen::Lower>().solveInPlace(col);
    Linv_.col(j) = col;
  }
  Minv_.noalias() = Linv_.transpose() * Linv_;
  report.arm_kinetic_energy_J = 0.5 * qd.dot(data_.M * qd);
  report.ee_pose = data_.ee_pose;

  Vec7<double> tau_brake;
  brakingTorque(data_.g, data_.M, qd, tau_brake);
  if (out_of_range) {  // implausible state: do not track, only remove energy
    finish(tau_brake, Mode::kDampedBraking, faults, now_s, command, report);
    return;
  }

  // ---- 3. Task (eq. 10, 11, 16).
  if (!traj_.started()) {
    (void)traj_.setStart(data_.ee_pose, now_s);
    phase_.reset(now_s);
    phase_updated_at_s_ = now_s;
    rate_target_ = 1.0;
  }
  TrajectorySample ref;
  Vec6<double> xdd_c = Vec6<double>::Zero();
  const Vec6<double> xdot = data_.J_ee * qd;
  double t_ref = now_s;
  bool sampled = false;
  if (cfg_.time_scaling.enabled) {
    // Time scaling (time_scaling.hpp, TS-1): sample at the phase s, scale by r, rdot.
    phase_.advance(cfg_.time_scaling, rate_target_, now_s - phase_updated_at_s_);
    phase_updated_at_s_ = now_s;
    t_ref = phase_.phase();
    sampled = ok(traj_.sample(t_ref, ref));
    if (sampled) {
      const double r = phase_.rate(), rd = phase_.rateDot();
      ref.acceleration = (r * r) * ref.acceleration + rd * ref.velocity;
      ref.velocity *= r;
    }
    report.phase_rate = phase_.rate();
  } else {
    sampled = ok(traj_.sample(now_s, ref));
  }
  report.phase_s = t_ref;
  if (!sampled || !ok(taskAcceleration(ref, data_.ee_pose, xdot, cfg_.gains, xdd_c))) {
    faults |= kTrajectoryInvalid;
    finish(tau_brake, Mode::kDampedBraking, faults, now_s, command, report);
    return;
  }
  report.trajectory_segment = ref.segment;
  report.ee_desired = ref.pose;
  report.tracking_error = poseError(ref.pose, data_.ee_pose);
  if (cfg_.time_scaling.enabled)
    rate_target_ = rateTarget(cfg_.time_scaling, report.tracking_error.head<3>().norm());
  report.xdd_c = xdd_c;
  Vec7<double> tau_ref = Vec7<double>::Zero();
  if (cfg_.regularize_to_damped_gravity) tau_ref = data_.g - cfg_.null_damping_1_s * (data_.M * qd);
  Mat7<double> H;
  Vec7<double> f;
  if (!ok(taskCost(data_.J_ee, Minv_, data_.b, data_.Jdot_qd_ee, xdd_c, cfg_.Qt, cfg_.epsilon,
                   cfg_.Qr, tau_ref, H, f))) {
    faults |= kModelFailure;
    finish(tau_brake, Mode::kDampedBraking, faults, now_s, command, report);
    return;
  }

  // ---- 4. QP assembly: objective, torque box, joint-limit rows (eq. 12, 13 + braking).
  problem_.H = H;
  problem_.f = f;
  {
    Mat7<double> A7;
    Vec7<double> lbA7, ubA7, lb, ub;
    if (!ok(jointLimitRows(qp_limits_, q, qd, Minv_, data_.b, dt, A7, lbA7, ubA7, lb, ub))) {
      faults |= kModelFailure;
      finish(tau_brake, Mode::kDampedBraking, faults, now_s, command, report);
      return;
    }
    problem_.lb = lb;
    problem_.ub = ub;
    problem_.A.topRows<kDof>() = A7;
    problem_.lbA.head<kDof>() = lbA7;
    problem_.ubA.head<kDof>() = ubA7;
  }
  problem_.A.row(kQpEnergyRow).setZero();
  problem_.lbA(kQpEnergyRow) = -qp::kInf;
  problem_.ubA(kQpEnergyRow) = qp::kInf;
  problem_.cones[0] = qp::Cone<kQpVars, kQpConeDim>{};

  // ---- 5. Obstacle: freshness, closest points, energy indicator (eq. 2-9).
  const bool energy_on = cfg_.energy.variant != EnergyVariant::kNone;
  bool fresh = false;
  if (obs.valid) {
    if (!obstacleContentOk(obs, cfg_.max_plausible_obstacle_speed_m_s)) {
      faults |= kObstacleInvalid;
    } else if (!have_obstacle_ || obs.stamp_s > obstacle_stamp_s_) {
      fresh = true;
    }
  }
  if (fresh) {
    have_obstacle_ = true;
    obstacle_stamp_s_ = obs.stamp_s;
    obstacle_fresh_at_s_ = now_s;
    obstacle_.shape = obs.shape;
    obstacle_.p0 = obs.position_m;
    obstacle_.p1 = obs.shape == hal::ObstacleShape::kCapsule ? obs.segment_end_m : obs.position_m;
    obstacle_.radius_m = obs.shape == hal::ObstacleShape::kBox ? 0.0 : obs.radius_m;
    obstacle_.half_extents_m =
        obs.shape == hal::ObstacleShape::kBox ? obs.half_extents_m : Vec3<double>::Zero();
    obstacle_velocity_ = obs.has_velocity ? obs.velocity_m_s : Vec3<double>::Zero();
    if (obstacleFilterOn()) {
      // Filtered geometry (obstacle_filter.hpp): C and n then follow the smoothed position
      // instead of jumping with the sensor noise every tick; the margin below covers the
      // filtered noise and the lag. Reinitialised after a gap longer than the timeout (the
      // controller has braked by then, kObstacleTimeout).
      ObstacleFilterParams fp;
      fp.time_constant_s = cfg_.obstacle_filter_time_constant_s;
      fp.sigma_m = cfg_.obstacle_position_sigma_m;
      fp.velocity_sigma_m_s = cfg_.obstacle_velocity_sigma_m_s;
      fp.max_speed_m_s = cfg_.max_obstacle_speed_m_s;
      fp.reinit_after_s = cfg_.obstacle_timeout_s;
      if (!ok(updateObstacleFilter(fp, obstacle_filter_, obs))) {
        // Cannot happen for content that passed obstacleContentOk with an advancing stamp;
        // if it does, restart from this measurement (full sigma, no lag).
        resetObstacleFilter(obstacle_filter_);
        (void)updateObstacleFilter(fp, obstacle_filter_, obs);
      }
      obstacle_.p0 = obstacle_filter_.p0_m;
      obstacle_.p1 = obstacle_filter_.p1_m;
    }
  }
  report.obstacle_known = have_obstacle_;
  report.obstacle_fresh = fresh;
  const double age = have_obstacle_ ? now_s - obstacle_fresh_at_s_ : now_s - start_s_;
  report.obstacle_age_s = age;
  if (energy_on && !fresh) faults |= kObstacleStale;
  if (energy_on && (!have_obstacle_ || age > cfg_.obstacle_timeout_s)) {
    // Never measured, or lost for too long: the worst-case obstacle may be anywhere.
    faults |= kObstacleTimeout;
    finish(tau_brake, Mode::kDampedBraking, faults, now_s, command, report);
    return;
  }

  double v_obs_n = 0.0;  // n^T pdot_O
  Row7<double> J_C = Row7<double>::Zero();
  Row7<double> JC_Minv = Row7<double>::Zero();  // J_C M^-1: dv+/dtau / dt (eq. 14)
  Mat3x7<double> J_v = Mat3x7<double>::Zero();
  Vec3<double> jdot_qd_v = Vec3<double>::Zero();  // Jdot_v qd at C, m/s^2 (eq. 14)
  double jdot_qd_n = 0.0;                         // n^T Jdot_v qd
  double m_eq = 0.0;
  double v_row_extra = 0.0;  // approach speed added in the row for the uncertainty of n
  bool geometry_ok = false;
  if (have_obstacle_) {
    BodyCapsule tool;
    tool.a_m = cfg_.ee_capsule_a_m;
    tool.b_m = cfg_.ee_capsule_b_m;
    tool.radius_m = cfg_.ee_radius_m;
    ClosestPoints cp;
    if (ok(closestPoints(bodyCapsuleInBase(data_, kDof, tool), obstacle_, last_n_, cp))) {
      geometry_ok = true;
      last_n_ = cp.n;
      report.d_measured_m = cp.d_m;
      report.n = cp.n;
      report.c_m = cp.c;
      report.p_obstacle_m = cp.p;
      const Vec3<double> p_O_dot = obstacle_velocity_;
      // The obstacle may have closed the distance at the worst-case speed since the
      // measurement was taken: age = time since the last fresh measurement arrived (stale
      // ticks) or, if larger, since its stamp (sensor latency; same clock as now_s).
      // The velocity stays the last measured one: adding the worst-case speed to v as
      // well would demand a retreat at 1.6 m/s within one tick (always infeasible).
      double meas_age = age;
      if (cfg_.use_measurement_age) meas_age = std::fmax(meas_age, now_s - obstacle_stamp_s_);
      if (!(meas_age > 0.0)) meas_age = 0.0;
      report.obstacle_age_s = meas_age;
      double d_used =
          cp.d_m - cfg_.max_obstacle_speed_m_s * meas_age - cfg_.obstacle_distance_margin_m;
      if (obstacleFilterOn()) {
        // Filtered position: its error is the filtered noise (per-axis std sqrt(P), margin
        // 3 sqrt(P) on the projection n . e) plus the lag bound L (obstacle_filter.hpp).
        report.obstacle_filtered_sigma_m = filteredSigma(obstacle_filter_);
        report.obstacle_filter_margin_m = filterDistanceMargin(obstacle_filter_);
        report.obstacle_lag_bound_m = obstacle_filter_.lag_bound_m;
        d_used -= report.obstacle_filter_margin_m;
      }
      report.d_m = d_used;
      if (cp.d_m < 0.0) faults |= kObstacleInsideRobot;
      v_obs_n = cp.n.dot(p_O_dot);
      // Never credit an obstacle moving away (a noisy velocity must not relax the limit).
      if (!cfg_.credit_receding_obstacle && v_obs_n > 0.0) v_obs_n = 0.0;
      // C is a material point of link_7 (fixed c_body during the tick): its predicted
      // velocity needs dt Jdot qd besides dt J qdd (eq. 14, docs/controller.md).
      ContactPointTerms contact;
      if (!ok(contactPointTerms(model_, data_, kDof, cp.c, cp.n, qd, contact))) {
        geometry_ok = false;
      } else {
        J_v = contact.J_v;
        J_C = contact.J_C;
        JC_Minv.noalias() = J_C * Minv_;
        jdot_qd_v = contact.jdot_qd_m_s2;
        jdot_qd_n = contact.jdot_qd_n_m_s2;
        // J_C ~ 0: C cannot move along n; any mass is "infinite". Use a huge mass so
        // the row still bounds (the tiny) approach speed.
        m_eq = contact.m_eq_ok ? contact.m_eq_kg : 1e9;
        if (obstacleFilterOn()) {
          // The filtered position is still uncertain, so n is: |n_true - n| <= delta
          // (obstacleNormalBound, core distance = d + radii). Make eq. 2, 3 hold for every
          // such n (measured need: docs/reliability.md section 3; with a noisy n the plant's
          // m_eq and v exceeded the controller's by 5-10 % at a binding row):
          //  * v' = v + (n' - n)^T (xdot_C - pdot_O) <= v + delta (|xdot_C| + |pdot_O|);
          //  * 1/m_eq' = n'^T G n' >= n^T G n - 2 delta |G n|, G = J_v M^-1 J_v^T
          //    (n' = n + D, |D| <= delta: 2 n^T G D >= -2 delta |G n|, D^T G D >= 0).
          // Both use the state at q_k (n is held over the tick, as in eq. 14).
          const double core_m = cp.d_m + cfg_.ee_radius_m + obstacle_.radius_m;
          const double delta =
              obstacleNormalBound(core_m, perpendicularErrorBound(obstacle_filter_));
          report.n_error_bound = delta;
          const Vec3<double> Gn = J_v * (Minv_ * J_v.transpose()) * cp.n;
          const double inv_m = cp.n.dot(Gn) - 2.0 * delta * Gn.norm();
          // inv_m <= n^T G n = 1/m_eq: the robust mass is never below the nominal one; no
          // positive lower bound (delta too large): huge mass, the row asks for a stop.
          m_eq = inv_m > 1e-9 ? std::fmax(m_eq, 1.0 / inv_m) : 1e9;
          v_row_extra = delta * ((J_v * qd).norm() + p_O_dot.norm());
        }
        // Unknown payload up to payload_max_kg at the tool: for a point mass m at C,
        // M' = M + m J_C^T J_C gives 1/m_eq' = 1/(m_eq + m) exactly (Woodbury). When the
        // estimate m_hat is already in M (payload estimation, add_inertia), only the rest
        // of the rated range, payload_max_kg - m_hat, is unknown (m_hat >= m_true only
        // makes M, hence m_eq, larger: conservative).
        m_eq += cfg_.payload_max_kg - payload_mass_in_M_kg_;
        report.m_eq_kg = m_eq;
        report.v_m_s = approachVelocity(J_C, qd, v_obs_n);
        report.S_J = signedEnergy(m_eq, report.v_m_s);
        const EnergyLimit el = energyLimit(d_used, cfg_.energy);
        report.energy_zone = el.zone;
        report.E_lim_J = el.E_lim_J;
        report.constraint_applies = el.applies;
        if (el.applies) {
          Status st = Status::kOk;
          if (cfg_.energy.variant == EnergyVariant::kSignedDirectional) {
            Row7<double> a;
            double ub = 0.0;
            // v_row_extra enters as an obstacle approach speed: v + extra = J_C qd -
            // (n^T pdot_O - extra) (0 when the filter is off: the paper's row).
            st = signedEnergyRow(J_C, Minv_, qd, data_.b, v_obs_n - v_row_extra, m_eq, el.E_lim_J,
                                 dt, a, ub, jdot_qd_n);
            if (ok(st)) {
              problem_.A.row(kQpEnergyRow) = a;
              problem_.ubA(kQpEnergyRow) = ub;
            }
          } else {
            EnergyCone<kQpConeDim> cone;
            st = cfg_.energy.variant == EnergyVariant::kPointKineticCone
                     ? pointKineticCone(J_v, Minv_, qd, data_.b, p_O_dot, el.E_lim_J, dt, cone,
                                        jdot_qd_v)
                     : armKineticCone(data_.L, qd, data_.b, el.E_lim_J, dt, cone);
            if (ok(st)) {
              problem_.cones[0].F = cone.F;
              problem_.cones[0].g = cone.g;
              problem_.cones[0].c.setZero();
              problem_.cones[0].d = cone.d;
              problem_.cones[0].enabled = true;
            }
          }
          if (!ok(st)) geometry_ok = false;
        }
      }
    }
  }
  if (energy_on && !geometry_ok) {
    faults |= kModelFailure;
    finish(tau_brake, Mode::kDampedBraking, faults, now_s, command, report);
    return;
  }

  // ---- 6. Solve.
  const qp::SolveStatus qs = qp::solve(problem_, workspace_, solution_, settings_);
  report.qp_solved = true;
  report.solver_status = qs;
  report.iterations = solution_.iterations;
  report.objective = solution_.objective;
  report.tau_qp_Nm = solution_.x;
  if (qs == qp::SolveStatus::kInfeasible) faults |= kQpInfeasible;
  if (qs == qp::SolveStatus::kIterationLimit) faults |= kQpIterationLimit;
  if (qs == qp::SolveStatus::kInvalidInput) faults |= kQpInvalid;

  // ---- 7. Accept the solver point only if it satisfies every hard constraint.
  Vec7<double> tau = tau_brake;
  Mode mode = Mode::kDampedBraking;
  const bool point_ok =
      (qs == qp::SolveStatus::kOptimal || qs == qp::SolveStatus::kIterationLimit) &&
      pointSatisfiesConstraints(problem_, solution_.x);
  if (point_ok) {
    tau = solution_.x.cwiseMax(problem_.lb).cwiseMin(problem_.ub);
    mode = qs == qp::SolveStatus::kOptimal ? Mode::kTracking : Mode::kTrackingBestPoint;
  } else if (qs == qp::SolveStatus::kOptimal || qs == qp::SolveStatus::kIterationLimit) {
    faults |= kQpSolutionRejected;
  }

  // ---- 7b. Retreat (docs/controller.md "Retreat"): the energy limit cannot be met and the
  // obstacle itself approaches along n (v_obs_n < 0, eq. 3) or d < d_safe (zone 2, eq. 6):
  // damped braking brings the arm to rest, but a faster human still hits it; moving C away
  // along -n at full available torque lowers the relative speed at contact (eq. 3, 8).
  // The retreat QP is solved whenever this holds, so the report shows the maximum
  // available retreat acceleration even when the switch is off (command unchanged then).
  const bool qp_failed = !point_ok && qs != qp::SolveStatus::kInvalidInput;
  if (qp_failed && geometry_ok && report.constraint_applies &&
      (v_obs_n < 0.0 || report.energy_zone == 2)) {
    if (solveRetreat(JC_Minv, tau_brake, report)) {
      const Vec7<double>& x = retreat_solution_.x;
      report.retreat_solved = true;
      report.retreat_accel_max_m_s2 = -(JC_Minv.dot(x - data_.b) + jdot_qd_n);
      if (cfg_.retreat_when_infeasible) {
        tau = x.cwiseMax(problem_.lb).cwiseMin(problem_.ub);
        mode = Mode::kRetreat;
      }
    }
  }

  // ---- 8. Report at the applied torque (before the final clamp, which is a no-op
  // for an accepted point; fallback torques are within limits by construction).
  const double rel = cfg_.accept_tolerance;
  const Eigen::Matrix<double, kQpRows, 1> Ax = problem_.A * tau;
  for (int i = 0; i < kQpVars; ++i) {
    if (std::fabs(tau(i) - problem_.lb(i)) <= tolFor(problem_.lb(i), rel) ||
        std::fabs(tau(i) - problem_.ub(i)) <= tolFor(problem_.ub(i), rel))
      ++report.active_bounds;
  }
  report.limits_active = report.active_bounds;
  for (int r = 0; r < kQpRows; ++r) {
    const bool act =
        (std::isfinite(problem_.lbA(r)) &&
         Ax(r) <= problem_.lbA(r) + tolFor(problem_.lbA(r), rel)) ||
        (std::isfinite(problem_.ubA(r)) && Ax(r) >= problem_.ubA(r) - tolFor(problem_.ubA(r), rel));
    if (act) {
      ++report.active_rows;
      if (r == kQpEnergyRow) report.constraint_binding = true;
      if (r < kDof) ++report.limits_active;
    }
  }
  if (problem_.cones[0].enabled) {
    const qp::Cone<kQpVars, kQpConeDim>& k = problem_.cones[0];
    const double lhs = (k.F * tau + k.g).norm();
    report.predicted_energy_J = 0.5 * lhs * lhs;
    if (lhs >= k.d - tolFor(k.d, rel)) {
      ++report.active_cones;
      report.constraint_binding = true;
    }
  }
  if (geometry_ok) {
    report.retreat_accel_m_s2 = -(JC_Minv.dot(tau - data_.b) + jdot_qd_n);
    report.predicted_v_m_s =
        predictedApproachVelocity(J_C, Minv_, qd, data_.b, v_obs_n, tau, dt, jdot_qd_n);
    report.predicted_S_J = signedEnergy(m_eq, report.predicted_v_m_s);
    if (!problem_.cones[0].enabled) report.predicted_energy_J = report.predicted_S_J;
  }
  finish(tau, mode, faults, now_s, command, report);
}

}  // namespace lwr::control
