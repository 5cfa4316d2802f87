// The whole-arm rows of the controller (controller.hpp; docs/controller.md "Whole-arm rows",
// docs/method.md §11): the link capsules against the sensed obstacle, the selection rule of
// arm_pairs.hpp, and one signed energy row (eq. 14, 15) per selected pair in rows
// kQpArmRow0.. of the tracking QP. The tool keeps its own row or cone (controller_qp.cpp).
#include <cmath>
#include <limits>

#include "lwr/control/controller.hpp"

namespace lwr::control {

namespace {

// The tracker's obstacle as one primitive. Its stamp is set so that now - stamp is the age
// the tool's row used (usedDistance: since the sample or its stamp), so that the link pairs
// shrink d by the same worst-case approach.
ObstacleSet sensedObstacle(const ObstacleGeom& g, const Vec3<double>& velocity_m_s, double age_s,
                           double now_s) {
  ObstacleSet set;
  set.count = 1;
  ObstaclePrimitive& p = set.primitive[0];
  p.shape = g.shape;
  p.position_m = g.p0;
  p.segment_end_m = g.p1;
  p.radius_m = g.radius_m;
  p.half_extents_m = g.half_extents_m;
  p.has_velocity = true;
  p.velocity_m_s = velocity_m_s;
  p.stamp_s = now_s - age_s;
  p.valid = true;
  p.region = hal::BodyRegion::kUnknown;
  return set;
}

// What the report shows of the link pairs: the smallest distance used, the largest S - E_lim
// inside d_max (degenerate pairs left out: J_C ~ 0, S = (J_C qd)^2 / (2 J_C M^-1 J_C^T) is
// then a ratio of rounding errors) and its link.
void summarise(const ArmPairTerms& terms, ArmRowsTrace& trace) {
  trace.min_d_m = std::numeric_limits<double>::quiet_NaN();
  trace.max_excess_J = -std::numeric_limits<double>::infinity();
  for (const ArmPairTerm& t : terms.pair) {
    if (!t.evaluated || t.body == kToolArmBody) continue;
    if (!(t.d_used_m >= trace.min_d_m)) trace.min_d_m = t.d_used_m;  // NaN start: taken
    if (!t.dynamic || t.degenerate) continue;  // a degenerate pair's S is rounding noise
    trace.any_in_zone = true;
    const double excess_J = t.S_J - t.limit.E_lim_J;
    if (excess_J > trace.max_excess_J) {
      trace.max_excess_J = excess_J;
      trace.critical_body = t.body;
    }
  }
}

}  // namespace

// With the obstacle filter on, n is uncertain: |n_true - n| <= delta (obstacleNormalBound,
// as for the tool's row in boundNormalUncertainty). The link's own velocity along n_true is
// then at most v + delta |J_v qd|, and 1/m_eq' >= n^T G n - 2 delta |G n|, G = J_v M^-1 J_v^T.
// G n = J_v (J_C M^-1)^T with J_C = n^T J_v and M^-1 symmetric: the pair's J_C M^-1 is reused.
// False: J_v could not be formed (the row is then not trusted).
bool Controller::robustLinkContact(const TickDynamics& dyn, const ArmPairTerm& t,
                                   EnergyContact& c) const {
  const ArmBody& body = arm_bodies_.body[t.body];
  Mat3x7<double> J_v;
  if (!ok(pointLinearJacobian(model_, data_, body.link, t.c_body_m, J_v))) return false;
  const double core_m = t.cp.d_m + body.capsule.radius_m + obstacle_.geometry().radius_m;
  const double delta = obstacleNormalBound(core_m, perpendicularErrorBound(obstacle_.filter()));
  const Vec3<double> Gn = J_v * t.JC_Minv.transpose();
  const double inv_m = t.cp.n.dot(Gn) - 2.0 * delta * Gn.norm();
  const double unknown_kg = std::fmax(0.0, cfg_.payload_max_kg - dyn.payload_in_M_kg);
  const double m_robust_kg =
      inv_m > 1e-9 ? payloadMassBound(1.0 / inv_m, t.JC_Minv, dyn.J_ee.topRows<3>(), unknown_kg)
                   : kUnboundedMass_kg;
  c.m_eq_kg = std::fmax(c.m_eq_kg, m_robust_kg);
  c.normal_uncertainty_speed_m_s = delta * (J_v * dyn.qd_rad_s).norm();
  return std::isfinite(c.m_eq_kg) && std::isfinite(c.normal_uncertainty_speed_m_s);
}

// The link pairs' parameters from the configuration: the obstacle's energy profile for
// every region (the HAL's obstacle carries none) and the tool's distance shrink. The links
// are held responsible for their own velocity (docs/controller.md "Whole-arm rows"): the
// person's motion enters as distance, its top speed times the sample's age, and E_lim is
// taken one tick ahead, where the link and the person (at its top speed) may have got to.
ArmPairParams Controller::armPairParams(const ObstacleTrace& obstacle) const {
  ArmPairParams p;
  p.energy.fill(cfg_.energy);
  p.distance_margin_m = cfg_.obstacle_distance_margin_m + obstacle.filter_margin_m;
  p.max_obstacle_speed_m_s = cfg_.max_obstacle_speed_m_s;
  p.max_obstacle_accel_m_s2 = 0.0;
  p.payload_max_kg = cfg_.payload_max_kg;
  p.credit_receding_obstacle = false;
  p.skip_tool = true;
  p.robot_velocity_only = true;
  p.max_equivalent_mass_kg = cfg_.whole_arm.max_equivalent_mass_kg;
  p.lead_decel_m_s2 = cfg_.whole_arm.lead_decel_m_s2;
  p.lead_speed_m_s = cfg_.whole_arm.lead_speed_m_s;
  p.limit_one_tick_ahead = true;
  // The row below is stricter than the selection's one-tick prediction when qd is an
  // estimate (its error bound) or n is uncertain (the filter: robustLinkContact).
  p.row_for_every_pair_in_zone = cfg_.velocity_estimator.enabled || obstacle_.filterOn();
  return p;
}

// False: the tick brakes with kArmRowsOverflow (a link pair could not be evaluated, more
// pairs need a row than the QP holds, or a row could not be formed). The torque box of the
// selection is the final clamp's (postProcess), so that an unselected pair keeps its limit
// under the braking and retreat fallbacks too.
bool Controller::armRowsStage(const TickDynamics& dyn, double now_s, const ObstacleTrace& obstacle,
                              std::uint32_t& faults, ArmRowsTrace& trace) {
  if (!cfg_.whole_arm.enabled || cfg_.energy.variant == EnergyVariant::kNone ||
      !obstacle.closest_ok)
    return true;
  const ObstacleSet set =
      sensedObstacle(obstacle_.geometry(), obstacle_.velocityMS(), obstacle.age_s, now_s);
  const Vec7<double> tau_min_Nm = -cfg_.limits.tau_max_Nm;
  const ArmPairTick tick{
      model_, data_,       dyn, arm_bodies_, set, tau_min_Nm, cfg_.limits.tau_max_Nm,
      now_s,  &bias_chain_};
  const Status st = computeArmPairTerms(tick, armPairParams(obstacle), arm_pairs_);
  trace.evaluated = true;
  summarise(arm_pairs_, trace);
  const EnergyRowSelection& sel = arm_pairs_.selection;
  if (!ok(st) || sel.overflow) {
    faults |= kArmRowsOverflow;
    return false;
  }
  QpProblem& p = qp_.problem;
  // One contact for all rows (constructing one a row zeroed its J_v and vectors each time):
  // every field the row reads is set below; the obstacle's acceleration, age and top speed
  // stay 0 (the link's own velocity, armPairParams).
  EnergyContact c;
  for (int r = 0; r < sel.count; ++r) {
    const ArmPairTerm& t = arm_pairs_.pair[sel.pair[static_cast<std::size_t>(r)]];
    c.J_C = t.J_C;
    c.jdot_qd_n_m_s2 = t.jdot_qd_n_m_s2;
    c.m_eq_kg = t.m_eq_kg;
    c.obstacle_velocity_n_m_s = 0.0;       // the link's own velocity (armPairParams)
    c.normal_uncertainty_speed_m_s = 0.0;  // robustLinkContact sets it with the filter on
    c.qd_error_bound_rad_s = velocity_.error_bound_rad_s;
    c.joint_velocity_uncertainty_speed_m_s = t.J_C.cwiseAbs().dot(velocity_.error_bound_rad_s);
    Row7<double> a;
    double ub = 0.0;
    if ((obstacle_.filterOn() && !robustLinkContact(dyn, t, c)) ||
        !ok(signedEnergyRow(dyn, c, t.row_E_lim_J, a, ub))) {
      faults |= kArmRowsOverflow;
      return false;
    }
    p.A.row(kQpArmRow0 + r) = a;
    p.ubA(kQpArmRow0 + r) = ub;
    trace.rows = r + 1;
  }
  return true;
}

}  // namespace lwr::control
