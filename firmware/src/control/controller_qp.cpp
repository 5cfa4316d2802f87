// The controller's task and QP stages (controller.hpp): the task acceleration, the
// tracking QP (eq. 16 objective, torque box, joint-limit rows eq. 12, 13) and the energy
// constraint at the closest point (eq. 2-9, 14, 15), all from the tick's TickDynamics.
#include <cmath>

#include "lwr/control/controller.hpp"
#include "lwr/control/payload_mass.hpp"
#include "lwr/control/task.hpp"

namespace lwr::control {

namespace {

// The point cone under a delay D: Jdot_v qd acts for D + 1 ticks before the velocity the
// cone bounds (the cones allow no hold: configure refuses it). Without a delay the contact
// terms are used as they are, not copied.
Status delayedPointCone(const TickDynamics& dyn, const EnergyContact& contact, int delay_ticks,
                        double E_lim_J, EnergyCone<kQpConeDim>& cone) {
  if (delay_ticks == 0) return pointKineticCone(dyn, contact, E_lim_J, cone);
  EnergyContact delayed = contact;
  delayed.jdot_qd_m_s2 *= static_cast<double>(delay_ticks + 1);
  return pointKineticCone(dyn, delayed, E_lim_J, cone);
}

}  // namespace

// eq. 10, 11 with the optional time scaling (time_scaling.hpp): the reference is sampled
// at the phase s and scaled by r, rdot.
bool Controller::taskStage(const TickDynamics& dyn, double now_s, TaskTrace& trace) {
  if (!traj_.started()) {
    (void)traj_.setStart(dyn.ee_pose, now_s);
    task_.phase.reset(now_s);
    task_.phase_updated_at_s = now_s;
    task_.rate_target = 1.0;
  }
  TrajectorySample ref;
  const Vec6<double> xdot = dyn.J_ee * dyn.qd_rad_s;
  double t_ref = now_s;
  bool sampled = false;
  if (cfg_.time_scaling.enabled) {
    task_.phase.advance(cfg_.time_scaling, task_.rate_target, now_s - task_.phase_updated_at_s);
    task_.phase_updated_at_s = now_s;
    t_ref = task_.phase.phase();
    sampled = ok(traj_.sample(t_ref, ref));
    if (sampled) {
      const double r = task_.phase.rate(), rd = task_.phase.rateDot();
      ref.acceleration = (r * r) * ref.acceleration + rd * ref.velocity;
      ref.velocity *= r;
    }
    trace.phase_rate = task_.phase.rate();
  } else {
    sampled = ok(traj_.sample(now_s, ref));
  }
  trace.phase_s = t_ref;
  Vec6<double> xdd_c = Vec6<double>::Zero();
  if (!sampled || !ok(taskAcceleration(ref, dyn.ee_pose, xdot, cfg_.gains, xdd_c))) return false;
  trace.segment = ref.segment;
  trace.ee_desired = ref.pose;
  trace.tracking_error = poseError(ref.pose, dyn.ee_pose);
  if (cfg_.time_scaling.enabled)
    task_.rate_target = rateTarget(cfg_.time_scaling, trace.tracking_error.head<3>().norm());
  trace.xdd_c = xdd_c;
  trace.evaluated = true;
  return true;
}

// The joint state is measured (no uncertainty) or estimated from the positions: then q is
// off by at most the stated position error and qd by the estimate's bound.
JointStateUncertainty Controller::jointStateUncertainty() const {
  JointStateUncertainty u;
  if (!cfg_.velocity_estimator.enabled) return u;
  u.q_rad.setConstant(cfg_.velocity_estimator.position_error_rad);
  u.qd_rad_s = velocity_.error_bound_rad_s;
  return u;
}

// Objective (eq. 16), torque box and joint-limit rows (eq. 12, 13 + braking); the energy
// row, the link rows and the cone start unused. The task is the measured state's; the limit rows
// are written from the state at which the command starts to act (command_timing.hpp).
bool Controller::assembleTrackingQp(const TickDynamics& dyn, const TickDynamics& at_command,
                                    const Vec6<double>& xdd_c) {
  QpProblem& p = qp_.problem;
  Vec7<double> tau_ref = Vec7<double>::Zero();
  if (cfg_.regularize_to_damped_gravity)
    tau_ref = dyn.g - cfg_.null_damping_1_s * (dyn.M * dyn.qd_rad_s);
  TaskWeights w;
  w.Qt = cfg_.Qt;
  w.epsilon = cfg_.epsilon;
  w.Qr = cfg_.Qr;
  if (!ok(taskCost(dyn, w, xdd_c, tau_ref, p.H, p.f))) return false;
  JointLimitRows rows;
  if (!ok(jointLimitRows(qp_limits_, at_command, jointStateUncertainty(), rows))) return false;
  p.lb = rows.tau_lb;
  p.ub = rows.tau_ub;
  p.A.topRows<kDof>() = rows.A;
  p.lbA.head<kDof>() = rows.lbA;
  p.ubA.head<kDof>() = rows.ubA;
  p.A.row(kQpEnergyRow).setZero();
  p.lbA(kQpEnergyRow) = -qp::kInf;
  p.ubA(kQpEnergyRow) = qp::kInf;
  p.A.bottomRows<kQpArmRows>().setZero();
  p.lbA.tail<kQpArmRows>().setConstant(-qp::kInf);
  p.ubA.tail<kQpArmRows>().setConstant(qp::kInf);
  // Disabled, not cleared: no reader looks at a disabled cone's data (validProblem, the
  // solver, the acceptance tests), and clearing it cost ~320 instructions a tick on the M7.
  p.cones[0].enabled = false;
  return true;
}

// Obstacle freshness and the energy constraint (eq. 2-9). False: the tick brakes (no
// obstacle for too long, or the energy terms could not be formed while the constraint is
// on); faults says why.
bool Controller::energyStage(const TickDynamics& dyn, const TickDynamics& at_command, double now_s,
                             bool fresh, std::uint32_t& faults, ObstacleTrace& trace) {
  const bool energy_on = cfg_.energy.variant != EnergyVariant::kNone;
  trace.evaluated = true;
  const double age = trace.age_s;
  if (energy_on && !fresh) faults |= kObstacleStale;
  if (energy_on && (!obstacle_.known() || age > cfg_.obstacle_timeout_s)) {
    // Never measured, or lost for too long: the worst-case obstacle may be anywhere.
    faults |= kObstacleTimeout;
    return false;
  }
  if (obstacle_.known()) evaluateContact(dyn, at_command, now_s, faults, trace);
  if (energy_on && !trace.contact_ok) {
    faults |= kModelFailure;
    return false;
  }
  return true;
}

// Closest points of the tool capsule, the distance used, the contact terms at C (eq. 2, 3,
// 14), the energy limit (eq. 4-6, 9) and, where it applies, its row or cone in the QP.
void Controller::evaluateContact(const TickDynamics& dyn, const TickDynamics& at_command,
                                 double now_s, std::uint32_t& faults, ObstacleTrace& trace) {
  BodyCapsule tool;
  tool.a_m = cfg_.ee_capsule_a_m;
  tool.b_m = cfg_.ee_capsule_b_m;
  tool.radius_m = cfg_.ee_radius_m;
  ClosestPoints cp;
  if (!ok(closestPoints(bodyCapsuleInBase(data_, kDof, tool), obstacle_.geometry(), history_.last_n,
                        cp)))
    return;
  trace.closest_ok = true;
  trace.closest = cp;
  history_.last_n = cp.n;
  trace.d_used_m = usedDistance(cp, now_s, trace);
  if (cp.d_m < 0.0) faults |= kObstacleInsideRobot;
  EnergyContact& c = trace.contact;
  c.obstacle_velocity_m_s = obstacle_.velocityMS();
  double v_obs_n = cp.n.dot(c.obstacle_velocity_m_s);
  // Never credit an obstacle moving away (a noisy velocity must not relax the limit).
  if (!cfg_.credit_receding_obstacle && v_obs_n > 0.0) v_obs_n = 0.0;
  c.obstacle_velocity_n_m_s = v_obs_n;
  c.obstacle_accel_m_s2 = cfg_.max_obstacle_accel_m_s2;
  c.obstacle_velocity_age_s = trace.age_s;  // usedDistance: since the sample or its stamp
  c.obstacle_max_speed_m_s = cfg_.max_obstacle_speed_m_s;
  // C is a material point of link_7 (fixed c_body during the tick): its predicted velocity
  // needs dt Jdot qd besides dt J qdd (eq. 14, docs/controller.md).
  ContactPointTerms terms;
  if (!ok(contactPointTerms(model_, data_, bias_chain_, kDof, cp.c, cp.n, terms))) return;
  c.J_v = terms.J_v;
  c.J_C = terms.J_C;
  c.qd_error_bound_rad_s = velocity_.error_bound_rad_s;
  c.joint_velocity_uncertainty_speed_m_s = c.J_C.cwiseAbs().dot(velocity_.error_bound_rad_s);
  trace.JC_Minv.noalias() = c.J_C * dyn.Minv;
  c.jdot_qd_m_s2 = terms.jdot_qd_m_s2;
  c.jdot_qd_n_m_s2 = terms.jdot_qd_n_m_s2;
  // J_C ~ 0: C cannot move along n; any mass is "infinite". A huge mass keeps the row
  // bounding the (tiny) approach speed.
  double m_eq = terms.m_eq_ok ? terms.m_eq_kg : 1e9;
  if (obstacle_.filterOn()) boundNormalUncertainty(dyn, cp, m_eq, trace);
  // Unknown payload up to payload_max_kg at the tool point: m_eq bounded from above by
  // payloadMassBound (payload_mass.hpp), which holds wherever C is on the capsule (m_eq + m,
  // exact only for a point mass at C, can be below the true value when C is nearer the joint
  // axes than the payload). When the estimate m_hat is already in M, only the rest of the
  // rated range, payload_max_kg - m_hat, is unknown (m_hat >= m_true only makes M, hence
  // m_eq, larger: conservative).
  m_eq = payloadMassBound(m_eq, trace.JC_Minv, dyn.J_ee.topRows<3>(),
                          cfg_.payload_max_kg - dyn.payload_in_M_kg);
  c.m_eq_kg = m_eq;
  trace.v_m_s = approachVelocity(c.J_C, dyn.qd_rad_s, v_obs_n);
  trace.S_J = signedEnergy(m_eq, trace.v_m_s);
  // The point cone credits the obstacle's velocity as the signed row does: only its
  // component along n, never receding (eq. 3), lowered by the speed the error of n adds.
  // Its other components would only move the cone's centre: a noisy one (sigma_v) made
  // the cone infeasible at E_safe and a wrong one let C approach faster along n
  // (docs/controller.md "Point cone").
  c.obstacle_velocity_m_s = cp.n * (v_obs_n - c.normal_uncertainty_speed_m_s);
  trace.limit = energyLimit(limitDistance(trace, at_command), cfg_.energy);
  trace.terms_ok = true;
  trace.contact_ok =
      !trace.limit.applies || addEnergyConstraint(at_command, c, trace.limit.E_lim_J);
}

// The distance E_lim is taken at. The paper's row compares v at k+1 with E_lim at d_k; when
// the command acts later or longer (command_timing.hpp), C approaches for D + H more ticks
// before the last velocity the row bounds, and with an obstacle acceleration bound (a moving
// person) the tick of the row itself is counted too: d is shortened by that travel at the
// larger of the approach speeds now and at the command's start, plus the obstacle's
// worst-case extra travel: the speed it may have gained over the measurement's age times t,
// and 1/2 a t^2 (first order in the arm's motion, like eq. 14).
double Controller::limitDistance(const ObstacleTrace& trace, const TickDynamics& at_command) const {
  const double accel = cfg_.max_obstacle_accel_m_s2;
  const int ticks =
      cfg_.command_timing.delay_ticks + cfg_.command_timing.hold_ticks + (accel > 0.0 ? 1 : 0);
  if (ticks == 0) return trace.d_used_m;
  const EnergyContact& c = trace.contact;
  const double v_start = approachVelocity(c.J_C, at_command.qd_rad_s, c.obstacle_velocity_n_m_s);
  const double v_approach = std::fmax(0.0, std::fmax(trace.v_m_s, v_start));
  const double t_s = ticks * at_command.dt_s;
  const double gained_m_s = obstacleSpeedGain(c, c.obstacle_velocity_age_s);
  return trace.d_used_m - t_s * (v_approach + gained_m_s) - 0.5 * accel * t_s * t_s;
}

// The distance the energy limit uses: the obstacle may have closed it at the worst-case
// speed since the measurement was taken: age = time since the last sample arrived (stale
// ticks) or, if larger, since its stamp (sensor latency; same clock as now_s). The velocity
// stays the last measured one: adding the worst-case speed to v as well would demand a
// retreat at 1.6 m/s within one tick (always infeasible). With an acceleration bound the
// speed the obstacle can have gained over the age does enter v (obstacleSpeedGain).
double Controller::usedDistance(const ClosestPoints& cp, double now_s, ObstacleTrace& trace) const {
  double meas_age = trace.age_s;
  if (cfg_.use_measurement_age) meas_age = std::fmax(meas_age, now_s - obstacle_.stampS());
  if (!(meas_age > 0.0)) meas_age = 0.0;
  trace.age_s = meas_age;
  double d_used = cp.d_m - cfg_.max_obstacle_speed_m_s * meas_age - cfg_.obstacle_distance_margin_m;
  if (obstacle_.filterOn()) {
    // Filtered position: its error is the filtered noise (per-axis std sqrt(P), margin
    // 3 sqrt(P) on the projection n . e) plus the lag bound L (obstacle_filter.hpp).
    trace.filtered_sigma_m = filteredSigma(obstacle_.filter());
    trace.filter_margin_m = filterDistanceMargin(obstacle_.filter());
    trace.lag_bound_m = obstacle_.filter().lag_bound_m;
    d_used -= trace.filter_margin_m;
  }
  return d_used;
}

// The filtered position is still uncertain, so n is: |n_true - n| <= delta
// (obstacleNormalBound, core distance = d + radii). Make eq. 2, 3 hold for every such n
// (docs/reliability.md §3: with a noisy n the plant's m_eq and v exceeded the
// controller's by 5-10 % at a binding row):
//  * v' = v + (n' - n)^T (xdot_C - pdot_O) <= v + delta (|xdot_C| + |pdot_O|);
//  * 1/m_eq' = n'^T G n' >= n^T G n - 2 delta |G n|, G = J_v M^-1 J_v^T
//    (n' = n + D, |D| <= delta: 2 n^T G D >= -2 delta |G n|, D^T G D >= 0).
// Both use the state at q_k (n is held over the tick, as in eq. 14).
void Controller::boundNormalUncertainty(const TickDynamics& dyn, const ClosestPoints& cp,
                                        double& m_eq_kg, ObstacleTrace& trace) const {
  EnergyContact& c = trace.contact;
  const double core_m = cp.d_m + cfg_.ee_radius_m + obstacle_.geometry().radius_m;
  const double delta = obstacleNormalBound(core_m, perpendicularErrorBound(obstacle_.filter()));
  trace.n_error_bound = delta;
  const Vec3<double> Gn = c.J_v * (dyn.Minv * c.J_v.transpose()) * cp.n;
  const double inv_m = cp.n.dot(Gn) - 2.0 * delta * Gn.norm();
  // inv_m <= n^T G n = 1/m_eq: the robust mass is never below the nominal one; no positive
  // lower bound (delta too large): huge mass, the row asks for a stop.
  m_eq_kg = inv_m > 1e-9 ? std::fmax(m_eq_kg, 1.0 / inv_m) : 1e9;
  c.normal_uncertainty_speed_m_s =
      delta * ((c.J_v * dyn.qd_rad_s).norm() + c.obstacle_velocity_m_s.norm());
}

// The energy row (signed variant, eq. 14, 15) or cone (kinetic variants) into the QP.
bool Controller::addEnergyConstraint(const TickDynamics& dyn, const EnergyContact& contact,
                                     double E_lim_J) {
  QpProblem& p = qp_.problem;
  if (cfg_.energy.variant == EnergyVariant::kSignedDirectional) {
    Row7<double> a;
    double ub = 0.0;
    if (!ok(signedEnergyRow(dyn, contact, E_lim_J, cfg_.command_timing, a, ub))) return false;
    p.A.row(kQpEnergyRow) = a;
    p.ubA(kQpEnergyRow) = ub;
    return true;
  }
  EnergyCone<kQpConeDim> cone;
  const Status st =
      cfg_.energy.variant == EnergyVariant::kPointKineticCone
          ? delayedPointCone(dyn, contact, cfg_.command_timing.delay_ticks, E_lim_J, cone)
          : armKineticCone(dyn, E_lim_J, contact.qd_error_bound_rad_s, cone);
  if (!ok(st)) return false;
  p.cones[0].F = cone.F;
  p.cones[0].g = cone.g;
  p.cones[0].c.setZero();
  p.cones[0].d = cone.d;
  p.cones[0].enabled = true;
  return true;
}

}  // namespace lwr::control
