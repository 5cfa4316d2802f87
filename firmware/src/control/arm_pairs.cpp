// The whole arm's (body, primitive) energy terms and the row selection (arm_pairs.hpp,
// docs/method.md §11).
#include "lwr/control/arm_pairs.hpp"

#include <cmath>

#include "lwr/control/contact_point.hpp"
#include "lwr/math/finite.hpp"
#include "lwr/model/algorithms.hpp"

namespace lwr::control {
namespace {

bool validTorqueBox(const Vec7<double>& lo, const Vec7<double>& hi) {
  return lwr::allFinite(lo) && lwr::allFinite(hi) && (lo.array() <= hi.array()).all();
}

bool validParams(const ArmPairParams& p) {
  for (const EnergyParams& e : p.energy)
    if (!valid(e)) return false;
  return std::isfinite(p.distance_margin_m) && p.distance_margin_m >= 0.0 &&
         std::isfinite(p.max_obstacle_speed_m_s) && p.max_obstacle_speed_m_s >= 0.0 &&
         std::isfinite(p.max_obstacle_accel_m_s2) && p.max_obstacle_accel_m_s2 >= 0.0 &&
         std::isfinite(p.payload_max_kg) && p.payload_max_kg >= 0.0 &&
         std::isfinite(p.max_equivalent_mass_kg) && p.max_equivalent_mass_kg >= 0.0 &&
         std::isfinite(p.lead_decel_m_s2) && p.lead_decel_m_s2 >= 0.0 &&
         std::isfinite(p.lead_speed_m_s) && p.lead_speed_m_s >= 0.0;
}

bool validBodies(const ArmBodies& bodies) {
  for (const ArmBody& b : bodies.body)
    if (b.link < 0 || b.link > kDof || !(b.capsule.radius_m >= 0.0)) return false;
  return true;
}

hal::BodyRegion regionOf(const ObstaclePrimitive& p) {
  const auto v = static_cast<std::uint8_t>(p.region);
  return hal::isKnownRegionValue(v) ? p.region : hal::BodyRegion::kUnknown;
}

// Closest points, the distance used and E_lim (eq. 2, 3, 4-6, 9).
Status pairGeometry(const ArmPairTick& tick, const ArmPairParams& params, const ArmBody& body,
                    const ObstaclePrimitive& prim, ArmPairTerm& t) {
  const Vec3<double> n_fallback = t.cp.n;  // this pair's n of the last call
  const Status st = closestPoints(bodyCapsuleInBase(tick.data, body.link, body.capsule),
                                  geometryOf(prim), n_fallback, t.cp);
  if (!ok(st)) return st;
  const Pose<double>& X = tick.data.body_pose[body.link];
  t.c_body_m = X.R.transpose() * (t.cp.c - X.p);
  const double age_s =
      std::isfinite(prim.stamp_s) ? std::fmax(0.0, tick.now_s - prim.stamp_s) : 0.0;
  t.d_used_m = t.cp.d_m - params.distance_margin_m - params.max_obstacle_speed_m_s * age_s;
  t.region = regionOf(prim);
  const EnergyParams& e = params.energy[static_cast<std::size_t>(t.region)];
  t.limit = energyLimit(t.d_used_m, e);
  // The lead ramp (ArmPairParams::lead_decel_m_s2): E_lim is set once m_eq is known
  // (leadLimit); here only whether the pair is near enough to need it.
  const double a = params.lead_decel_m_s2;
  if (!t.limit.applies && a > 0.0 && e.variant != EnergyVariant::kNone &&
      t.d_used_m <= e.d_max_m + params.lead_speed_m_s * params.lead_speed_m_s / (2.0 * a)) {
    t.limit.applies = true;
    t.limit.zone = 0;
    t.limit.E_lim_J = energyLimit(e.d_max_m, e).E_lim_J;
    t.lead = true;
  }
  t.evaluated = true;
  return Status::kOk;
}

// E_lim on the lead ramp: E_lim(d_max) + m_eq a (d - d_max).
void leadLimit(const ArmPairParams& params, ArmPairTerm& t) {
  if (!t.lead) return;
  const EnergyParams& e = params.energy[static_cast<std::size_t>(t.region)];
  t.limit.E_lim_J += t.m_eq_kg * params.lead_decel_m_s2 * (t.d_used_m - e.d_max_m);
}

// J_C, J_C M^-1, n^T Jdot_v qd, m_eq (eq. 2, 14) at C on a moving body.
// `chain`: the tick's pointBiasChain, shared by every pair.
Status pairMass(const ArmPairTick& tick, const ArmPairParams& params, const ArmBody& body,
                const PointBiasChain<double>& chain, ArmPairTerm& t) {
  ContactPointTerms terms;
  const Status st =
      contactPointTerms(tick.model, tick.data, chain, body.link, t.cp.c, t.cp.n, terms);
  if (!ok(st)) return st;
  t.J_C = terms.J_C;
  t.JC_Minv.noalias() = terms.J_C * tick.dyn.Minv;
  t.jdot_qd_n_m_s2 = terms.jdot_qd_n_m_s2;
  t.m_eq_ok = terms.m_eq_ok;
  if (!terms.m_eq_ok) {
    t.m_eq_kg = kUnboundedMass_kg;
    return Status::kOk;
  }
  const double unknown_kg = std::fmax(0.0, params.payload_max_kg - tick.dyn.payload_in_M_kg);
  t.m_eq_kg = payloadMassBound(terms.m_eq_kg, t.JC_Minv, tick.dyn.J_ee.topRows<3>(), unknown_kg);
  return Status::kOk;
}

// dE_lim/dd at the pair's distance when the limit is taken one tick ahead, else 0: zone 2
// flat, zone 1 k, the lead ramp max(m_eq a, k) (ArmPairParams::limit_one_tick_ahead).
double limitSlope(const ArmPairParams& params, const ArmPairTerm& t) {
  if (!params.limit_one_tick_ahead || t.limit.zone == 2) return 0.0;
  const double k = params.energy[static_cast<std::size_t>(t.region)].k_N;
  return t.lead ? std::fmax(k, t.m_eq_kg * params.lead_decel_m_s2) : k;
}

// How fast the person may close the distance over the tick: its stated top speed when the
// arm is held to its own velocity (v then leaves the person's motion out), else 0 (v has it).
double personSpeed(const ArmPairParams& params) {
  return params.robot_velocity_only ? params.max_obstacle_speed_m_s : 0.0;
}

// The E_lim the row bounds S(v+) by: E' = E_lim - s dt v_person, then 1/2 m_eq v_max^2 with
// v_max the root of 1/2 m_eq v^2 + s dt v = E' (E' <= 0: v+ <= 0 travels no closer, E').
double rowEnergyLimit(const ArmPairParams& params, const ArmPairTerm& t, double dt_s) {
  const double s_dt = limitSlope(params, t) * dt_s;
  const double E = t.limit.E_lim_J - s_dt * personSpeed(params);
  if (!(s_dt > 0.0) || !(E > 0.0) || !(t.m_eq_kg > 0.0)) return E;
  const double v_max = (std::sqrt(s_dt * s_dt + 2.0 * t.m_eq_kg * E) - s_dt) / t.m_eq_kg;
  return 0.5 * t.m_eq_kg * v_max * v_max;
}

// v, S (eq. 3, 8), the worst-case prediction and the margin of the selection rule.
void pairEnergy(const ArmPairTick& tick, const ArmPairParams& params, const ArmBody& body,
                const ObstaclePrimitive& prim, ArmPairTerm& t) {
  double v_obs_n = params.robot_velocity_only ? 0.0 : t.cp.n.dot(creditedVelocity(prim));
  if (!params.credit_receding_obstacle && v_obs_n > 0.0) v_obs_n = 0.0;
  const double accel_m_s2 = params.robot_velocity_only ? 0.0 : params.max_obstacle_accel_m_s2;
  t.obstacle_velocity_n_m_s = v_obs_n;
  if (!armBodyMoves(body)) {  // the arm's energy at a fixed body is zero
    t.v_m_s = -v_obs_n;
    t.S_J = 0.0;
    t.v_plus_max_m_s = -v_obs_n + accel_m_s2 * tick.dyn.dt_s;
    t.margin_J = t.limit.E_lim_J;
    t.row_E_lim_J = t.limit.E_lim_J;
    return;
  }
  t.v_m_s = approachVelocity(t.J_C, tick.dyn.qd_rad_s, v_obs_n);
  t.S_J = signedEnergy(t.m_eq_kg, t.v_m_s);
  t.v_plus_max_m_s =
      worstApproachVelocity(t, tick.dyn, tick.tau_min_Nm, tick.tau_max_Nm, accel_m_s2);
  const double travel_J = limitSlope(params, t) * tick.dyn.dt_s *
                          (std::fmax(0.0, t.v_plus_max_m_s) + personSpeed(params));
  t.margin_J = t.limit.E_lim_J - travel_J - signedEnergy(t.m_eq_kg, t.v_plus_max_m_s);
  t.row_E_lim_J = rowEnergyLimit(params, t, tick.dyn.dt_s);
  t.degenerate =
      params.max_equivalent_mass_kg > 0.0 && !(t.m_eq_kg <= params.max_equivalent_mass_kg);
  // A NaN margin asks for a row.
  t.needs_row = t.limit.applies && !t.degenerate &&
                (params.row_for_every_pair_in_zone || !(t.margin_J >= 0.0));
}

// ArmPairTerm{} but for cp (its n is the next call's fallback), field by field: the
// temporary and its copy were a tenth of a pair's cost on the M7. body and primitive are
// set by the caller. Keep in step with ArmPairTerm.
void resetDynamicTerms(ArmPairTerm& t) {
  t.c_body_m.setZero();
  t.J_C.setZero();
  t.JC_Minv.setZero();
  t.jdot_qd_n_m_s2 = 0.0;
  t.m_eq_kg = 0.0;
  t.m_eq_ok = false;
  t.obstacle_velocity_n_m_s = 0.0;
  t.v_m_s = 0.0;
  t.S_J = 0.0;
  t.d_used_m = 0.0;
  t.limit = EnergyLimit{};
  t.v_plus_max_m_s = 0.0;
  t.margin_J = 0.0;
  t.row_E_lim_J = 0.0;
  t.region = hal::BodyRegion::kUnknown;
  t.evaluated = t.dynamic = t.needs_row = t.degenerate = t.lead = false;
}

// A pair that is not evaluated this tick: only what the selection and the readers look at
// (clearing the whole term of all 64 pairs was a fifth of a whole-arm tick on the M7).
void markUnused(ArmPairTerm& t) {
  t.evaluated = t.dynamic = t.needs_row = t.degenerate = t.lead = false;
}

}  // namespace

ArmPairTerms::ArmPairTerms() { resetArmPairTerms(*this); }

void resetArmPairTerms(ArmPairTerms& terms) {
  for (int i = 0; i < kNumArmPairs; ++i) {
    ArmPairTerm& t = terms.pair[static_cast<std::size_t>(i)];
    t = ArmPairTerm{};
    t.body = static_cast<std::uint8_t>(i / kMaxObstaclePrimitives);
    t.primitive = static_cast<std::uint8_t>(i % kMaxObstaclePrimitives);
  }
  terms.selection = EnergyRowSelection{};
  terms.visited_primitives = 0;
}

double worstApproachVelocity(const ArmPairTerm& t, const TickDynamics& dyn,
                             const Vec7<double>& tau_min_Nm, const Vec7<double>& tau_max_Nm,
                             double max_obstacle_accel_m_s2) {
  double a_tau_max = 0.0;  // max of J_C M^-1 tau over the box: each term at its own bound
  for (int i = 0; i < kDof; ++i)
    a_tau_max += std::fmax(t.JC_Minv(i) * tau_min_Nm(i), t.JC_Minv(i) * tau_max_Nm(i));
  const double dt_s = dyn.dt_s;
  return t.J_C.dot(dyn.qd_rad_s) + dt_s * (a_tau_max - t.JC_Minv.dot(dyn.b) + t.jdot_qd_n_m_s2) -
         t.obstacle_velocity_n_m_s + max_obstacle_accel_m_s2 * dt_s;
}

Status computeArmPairTerms(const ArmPairTick& tick, const ArmPairParams& params,
                           ArmPairTerms& out) {
  if (!validBodies(tick.bodies)) return Status::kInvalidArgument;
  if (!validParams(params) || !validTorqueBox(tick.tau_min_Nm, tick.tau_max_Nm) ||
      !(tick.dyn.dt_s > 0.0) || !std::isfinite(tick.now_s))
    return Status::kOutOfRange;
  const int used = usedPrimitives(tick.obstacles);
  Status first_error = Status::kOk;
  // Jdot_v qd of every pair's point from one pass along the chain (computed at the first
  // pair that needs it).
  PointBiasChain<double> chain;
  Status chain_status = Status::kOk;
  bool chain_done = false;
  const int visit = out.visited_primitives > used ? out.visited_primitives : used;
  out.visited_primitives = used;
  for (int k = 0; k < kNumArmBodies; ++k) {
    const ArmBody& body = tick.bodies.body[static_cast<std::size_t>(k)];
    for (int j = 0; j < visit; ++j) {
      ArmPairTerm& t = out.pair[static_cast<std::size_t>(armPairIndex(k, j))];
      const ObstaclePrimitive& prim = tick.obstacles.primitive[static_cast<std::size_t>(j)];
      if (j >= used || !prim.valid || (params.skip_tool && k == kToolArmBody)) {
        markUnused(t);
        t.body = static_cast<std::uint8_t>(k);
        t.primitive = static_cast<std::uint8_t>(j);
        continue;
      }
      resetDynamicTerms(t);
      t.body = static_cast<std::uint8_t>(k);
      t.primitive = static_cast<std::uint8_t>(j);
      Status st = pairGeometry(tick, params, body, prim, t);
      if (ok(st) && t.limit.applies && armBodyMoves(body)) {
        if (!chain_done && tick.bias_chain == nullptr)
          chain_status = pointBiasChain(tick.model, tick.data, tick.dyn.qd_rad_s, chain);
        chain_done = true;
        const PointBiasChain<double>& c = tick.bias_chain ? *tick.bias_chain : chain;
        st = ok(chain_status) ? pairMass(tick, params, body, c, t) : chain_status;
      }
      if (!ok(st)) {
        t.evaluated = false;
        if (ok(first_error)) first_error = st;
        continue;
      }
      if (!t.limit.applies) continue;
      t.dynamic = true;
      leadLimit(params, t);
      pairEnergy(tick, params, body, prim, t);
    }
  }
  selectEnergyRows(out);
  return first_error;
}

void selectEnergyRows(ArmPairTerms& terms) {
  EnergyRowSelection& s = terms.selection;
  s = EnergyRowSelection{};
  // The pairs that need a row, in index order (the scan below then breaks ties between
  // equal margins by the lower index, as over all pairs).
  std::array<std::uint8_t, kNumArmPairs> needing{};
  for (int i = 0; i < kNumArmPairs; ++i)
    if (terms.pair[static_cast<std::size_t>(i)].needs_row)
      needing[static_cast<std::size_t>(s.needing++)] = static_cast<std::uint8_t>(i);
  s.overflow = s.needing > kMaxEnergyRows;
  const int rows = s.needing < kMaxEnergyRows ? s.needing : kMaxEnergyRows;
  std::array<bool, kNumArmPairs> taken{};
  for (int r = 0; r < rows; ++r) {  // partial selection sort: the smallest margins first
    int best = -1;
    for (int k = 0; k < s.needing; ++k) {
      if (taken[static_cast<std::size_t>(k)]) continue;
      const double margin_J = terms.pair[needing[static_cast<std::size_t>(k)]].margin_J;
      if (best < 0 || margin_J < terms.pair[needing[static_cast<std::size_t>(best)]].margin_J)
        best = k;
    }
    taken[static_cast<std::size_t>(best)] = true;
    s.pair[static_cast<std::size_t>(r)] = needing[static_cast<std::size_t>(best)];
    s.count = r + 1;
  }
}

}  // namespace lwr::control
