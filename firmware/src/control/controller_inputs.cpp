// The controller's input and model stages (controller.hpp): clock, joint state, the
// hold-last-valid fallbacks, the model update with the payload terms and the per-tick
// dynamics snapshot.
#include <cmath>

#include "lwr/control/braking.hpp"
#include "lwr/control/controller.hpp"
#include "lwr/math/finite.hpp"

namespace lwr::control {

namespace {

// M^-1 from the Cholesky factor, L^{-1} column by column: Eigen's matrix right-hand-side
// triangular solve has a heap fallback on newlib, the vector one has none (docs/targets.md).
void inverseFromCholesky(const Mat7<double>& L, Mat7<double>& Linv, Mat7<double>& Minv) {
  Linv.setIdentity();
  for (int j = 0; j < kDof; ++j) {
    Vec7<double> col = Linv.col(j);
    L.triangularView<Eigen::Lower>().solveInPlace(col);
    Linv.col(j) = col;
  }
  // M^-1 = L^-T L^-1, the upper triangle and its mirror: each entry is the dot product of
  // two columns, the same sum as Eigen's (coefficient-based) product forms for (i, j) and
  // for (j, i), so the bits are those of Linv.transpose() * Linv.
  for (int i = 0; i < kDof; ++i)
    for (int j = i; j < kDof; ++j) Minv(i, j) = Minv(j, i) = Linv.col(i).dot(Linv.col(j));
}

}  // namespace

// A clock that does not advance (or is not finite) is replaced by a synthetic one, so that
// staleness keeps counting.
double Controller::readClock(double now_s, std::uint32_t& faults) {
  History& h = history_;
  if (!std::isfinite(now_s) || (h.have_time && !(now_s > h.last_now_s))) {
    faults |= kTimestampNotAdvancing;
    now_s = h.have_time ? h.last_now_s + cfg_.dt_s : 0.0;
  }
  if (!h.have_time) h.start_s = now_s;
  h.have_time = true;
  h.last_now_s = now_s;
  return now_s;
}

JointReading Controller::readJointState(const hal::JointStateMsg& js) {
  JointReading r;
  const JointLimitParams& lim = cfg_.limits;
  const bool qd_measured = !cfg_.velocity_estimator.enabled;  // else ignored (may be NaN)
  if (!js.valid) {
    r.faults = kJointStateInvalid;
    r.usable = false;
  } else if (!std::isfinite(js.stamp_s) || !lwr::allFinite(js.q_rad) ||
             (qd_measured && !lwr::allFinite(js.qd_rad_s))) {
    r.faults = kJointStateNonFinite;
    r.usable = false;
  } else if (history_.have_joint_stamp && !(js.stamp_s > history_.last_joint_stamp_s)) {
    r.faults = kTimestampNotAdvancing;
    r.usable = false;
  } else {
    const Vec7<double> q_tol = Vec7<double>::Constant(cfg_.q_tolerance_rad);
    r.out_of_range = (js.q_rad.array() < (lim.q_min_rad - q_tol).array()).any() ||
                     (js.q_rad.array() > (lim.q_max_rad + q_tol).array()).any() ||
                     (qd_measured && !velocityPlausible(js.qd_rad_s));
    if (r.out_of_range) r.faults = kJointStateOutOfRange;
  }
  if (r.usable && jointReadingFrozen(js, r)) {
    r.faults |= kJointStateFrozen;
    r.usable = false;  // stale data: hold the last valid state (holdLastValid)
  }
  if (r.usable) {
    history_.last_joint_stamp_s = js.stamp_s;
    history_.have_joint_stamp = true;
  }
  return r;
}

bool Controller::velocityPlausible(const Vec7<double>& qd_rad_s) const {
  return !(qd_rad_s.cwiseAbs().array() >
           (cfg_.qd_plausible_factor * cfg_.limits.qd_max_rad_s).array())
              .any();
}

// A position-only sensor (velocity_estimator.hpp): the sample's qd is replaced by the
// estimate from the window of positions, which is checked as a measured qd would be. Until
// there is an estimate (the first sample, or after a gap) the tick brakes with qd = 0.
void Controller::estimateJointVelocity(const hal::JointStateMsg& js, hal::JointStateMsg& state,
                                       JointReading& reading) {
  const VelocityEstimatorParams& p = cfg_.velocity_estimator;
  addPositionSample(p, velocity_.window, js.stamp_s, js.q_rad);
  const VelocityEstimate e = estimateVelocity(p, velocity_.window);
  reading.velocity_known = e.ok;
  state.qd_rad_s = e.ok ? e.qd_rad_s : Vec7<double>::Zero();
  velocity_.qd_rad_s = state.qd_rad_s;
  velocity_.error_bound_rad_s = e.ok ? e.error_bound_rad_s : Vec7<double>::Zero();
  if (e.ok && !velocityPlausible(e.qd_rad_s)) {
    reading.out_of_range = true;
    reading.faults |= kJointStateOutOfRange;
  }
}

// The frozen-joint rule (frozen_sensor.hpp) on a usable sample; an out-of-range one restarts
// it (it brakes anyway, and is no reference to predict from).
bool Controller::jointReadingFrozen(const hal::JointStateMsg& js, const JointReading& r) {
  if (!cfg_.joint_freeze.enabled) return false;
  if (r.out_of_range) {
    resetJointFreeze(joint_freeze_);
    return false;
  }
  // A position-only sensor (velocity_estimator.hpp) reports no qd: the rule then compares q
  // only (qd held at the reference's) and predicts from the last estimate.
  const bool qd_measured = !cfg_.velocity_estimator.enabled;
  const Vec7<double>& qd = qd_measured              ? js.qd_rad_s
                           : joint_freeze_.have_ref ? joint_freeze_.qd_ref
                                                    : velocity_.qd_rad_s;
  return updateJointFreeze(cfg_.joint_freeze, joint_freeze_, js.q_rad, qd, js.stamp_s,
                           history_.acting_tau);
}

// No usable sample: brake with the last valid model (damping only while the last velocity
// is recent, then gravity compensation only: stale damping could push), or with dead
// reckoning on, from the model's prediction of the state (brakeFromPrediction).
Command Controller::holdLastValid(std::uint32_t faults, double now_s) {
  const History& h = history_;
  Command c;
  c.mode = Mode::kHoldLastValid;
  if (!h.have_valid_state) {
    c.faults = faults | kJointStateTimeout;
    return c;
  }
  const bool timed_out = now_s - h.last_valid_s > cfg_.joint_state_timeout_s;
  if (cfg_.joint_dead_reckoning.enabled && brakeFromPrediction(now_s, c.tau_Nm)) {
    c.faults = timed_out ? (faults | kJointStateTimeout) : faults;
    return c;
  }
  if (!timed_out) {
    c.tau_Nm = dampedBrakingTorque(h.last_g, h.last_M, h.last_qd, cfg_.limits.tau_max_Nm,
                                   cfg_.brake_damping_1_s);
    c.faults = faults;
  } else {
    c.tau_Nm = h.last_g;
    c.faults = faults | kJointStateTimeout;
  }
  return c;
}

// Dead reckoning (dead_reckoning.hpp): the state is predicted from the last one the
// controller trusts -- the frozen-sensor rule's prediction when the reading was found
// frozen (the readings of its detection time were the stuck ones), else the last valid
// sample -- with the torque that acted, and damped braking is computed at the prediction
// (its model updated there). Past max_duration_s: gravity at the predicted pose. False
// (the caller's hold) if the prediction or its model is not usable.
bool Controller::brakeFromPrediction(double now_s, Vec7<double>& tau_Nm) {
  DeadReckoningState& s = dead_reckoning_;
  const History& h = history_;
  if (!s.active) {
    const JointFreezeState& f = joint_freeze_;
    if (f.frozen && f.have_model)
      startDeadReckoning(s, f.q_pred, f.qd_pred, f.Minv_ref, f.b_ref, h.last_g, now_s);
    else
      startDeadReckoning(s, h.last_q, h.last_qd, mass_inverse_.Minv, h.last_b, h.last_g,
                         h.last_valid_s);
  }
  if (now_s - s.started_s > cfg_.joint_dead_reckoning.max_duration_s) {
    tau_Nm = s.g.cwiseMax(-cfg_.limits.tau_max_Nm).cwiseMin(cfg_.limits.tau_max_Nm);
    return lwr::allFinite(s.g);
  }
  if (!advanceDeadReckoning(s, h.acting_tau, now_s)) return false;
  if (!ok(updateModel(model_, data_, s.q_rad, s.qd_rad_s)) || !data_.cholesky_ok) return false;
  Mat7<double> Linv;
  inverseFromCholesky(data_.L, Linv, s.Minv);
  s.b = data_.b;
  s.g = data_.g;
  tau_Nm = dampedBrakingTorque(data_.g, data_.b, data_.M, s.qd_rad_s, cfg_.limits.tau_max_Nm,
                               cfg_.brake_damping_1_s);
  return lwr::allFinite(tau_Nm);
}

// The model of this tick is unusable (update, payload terms or Cholesky failed): brake
// with the last valid model, as for an unusable joint sample.
Command Controller::holdAfterModelFailure(std::uint32_t faults) const {
  const History& h = history_;
  Command c;
  c.mode = Mode::kHoldLastValid;
  c.faults = faults | kModelFailure;
  if (h.have_valid_state)
    c.tau_Nm = dampedBrakingTorque(h.last_g, h.last_M, h.last_qd, cfg_.limits.tau_max_Nm,
                                   cfg_.brake_damping_1_s);
  return c;
}

bool Controller::updateDynamics(const hal::JointStateMsg& js, bool out_of_range,
                                PayloadTrace& trace) {
  if (!ok(updateModel(model_, data_, js.q_rad, js.qd_rad_s)) || !data_.cholesky_ok) return false;
  if (!ok(pointBiasChain(model_, data_, js.qd_rad_s, bias_chain_))) return false;
  payload_.mass_in_M_kg = 0.0;
  if (!cfg_.payload_estimator.enabled) return true;
  return updatePayload(js, out_of_range, trace);
}

// Payload estimation (payload_estimator.hpp): learn from the residual of the NOMINAL model
// over the last tick, then add m_hat to g, b (and M) so that gravity compensation
// (tau_ref, braking), the task cost and every one-step prediction (eq. 13, 14) see it.
bool Controller::updatePayload(const hal::JointStateMsg& js, bool out_of_range,
                               PayloadTrace& trace) {
  const PayloadEstimatorParams& pe = cfg_.payload_estimator;
  const History& h = history_;
  PayloadPoint point;
  if (!ok(payloadPointTerms(model_, data_, bias_chain_, pe.com_m, point))) return false;
  // One tick exactly between the two samples (a missed or rejected tick: no sample).
  const double dt_meas = js.stamp_s - h.last_valid_stamp_s;
  const double dt = cfg_.dt_s;
  bool sampled_ok = false;
  if (h.have_valid_state && h.have_last_tau && dt_meas > 0.5 * dt && dt_meas < 1.5 * dt) {
    Vec7<double> r, y;
    const PayloadSample sample{data_.M, data_.b, js.qd_rad_s, h.last_qd, h.last_tau, dt_meas};
    const bool freeze = payload_.freeze_next || out_of_range;
    if (ok(payloadResidual(sample, point, model_.gravity_m_s2, r, y)) &&
        ok(updatePayloadEstimate(pe, cfg_.payload_max_kg, dt_meas, r, y, freeze,
                                 payload_.estimator)))
      sampled_ok = !payload_.estimator.frozen;
  }
  const double m_hat = payload_.estimator.m_hat_kg;
  trace.frozen = !sampled_ok;
  trace.estimate_kg = m_hat;
  addPayloadToModel(m_hat, point, model_.gravity_m_s2, pe.add_inertia, data_);
  if (!pe.add_inertia) return true;
  payload_.mass_in_M_kg = m_hat;
  return ok(choleskyFactor(data_));
}

// The sample and its model are valid: keep them for the fallbacks of later ticks, and
// form M^-1 from the factor.
void Controller::keepValidState(const hal::JointStateMsg& js, double now_s, TickTrace& trace) {
  History& h = history_;
  h.have_valid_state = true;
  h.last_valid_s = now_s;
  h.last_valid_stamp_s = js.stamp_s;
  h.last_q = js.q_rad;
  h.last_qd = js.qd_rad_s;
  h.last_g = data_.g;
  h.last_M = data_.M;
  h.last_b = data_.b;
  dead_reckoning_.active = false;  // a usable sample ends an outage
  inverseFromCholesky(data_.L, mass_inverse_.Linv, mass_inverse_.Minv);
  if (cfg_.joint_freeze.enabled) keepJointFreezeModel(joint_freeze_, mass_inverse_.Minv, data_.b);
  trace.arm_kinetic_energy_J = 0.5 * js.qd_rad_s.dot(data_.M * js.qd_rad_s);
  trace.ee_pose = data_.ee_pose;
}

TickDynamics Controller::dynamics(const hal::JointStateMsg& js) const {
  return TickDynamics{js.q_rad,           js.qd_rad_s,      data_.M,   data_.L,
                      mass_inverse_.Minv, data_.b,          data_.g,   data_.ee_pose,
                      data_.J_ee,         data_.Jdot_qd_ee, cfg_.dt_s, payload_.mass_in_M_kg};
}

// The state the new command starts from (command_timing.hpp): the measured one without a
// delay, else eq. 13 over the commands still to act.
TickDynamics Controller::dynamicsAtCommandStart(const TickDynamics& dyn) {
  const int delay = cfg_.command_timing.delay_ticks;
  if (delay == 0) return dyn;
  stateAtCommandStart(dyn, history_.pending, delay, command_start_.q_rad, command_start_.qd_rad_s);
  return withJointState(dyn, command_start_.q_rad, command_start_.qd_rad_s);
}

}  // namespace lwr::control
