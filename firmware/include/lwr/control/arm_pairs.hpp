// The energy terms of every (arm body, obstacle primitive) pair and the choice of the pairs
// that get an energy row (docs/method.md §11). A building block: not yet in the QP.
//
// Per pair (body k of arm_bodies.hpp, primitive j of obstacle_set.hpp):
//   C, P, n, d        closestPoints of the body's capsule and the primitive (eq. 2, 3);
//                     n_fallback for coincident cores: the same pair's n of the last call
//   d_used            d - distance_margin_m - max_obstacle_speed_m_s * age (age: now - stamp)
//   E_lim             energyLimit(d_used) with the energy parameters of the primitive's
//                     body region (eq. 4-6, 9); pairs beyond d_max stop here
//   J_C = n^T J_v(C)  J_v the position Jacobian of C as a point fixed on the body's link:
//                     only the joints before that link contribute (eq. 2)
//   m_eq              1 / (J_C M^-1 J_C^T) (eq. 2) plus the bound of the unknown payload
//                     (payloadMassBound); kUnboundedMass_kg when J_C ~ 0, as the tool row
//   v                 J_C qd - n^T pdot_O, a receding primitive not credited (eq. 3)
//   S                 1/2 sign(v) m_eq v^2 (eq. 8)
// A body no joint moves (link_0) carries none of the arm's energy: m_eq = 0, S = 0.
//
// Selection rule (kMaxEnergyRows rows). For each pair inside d_max the largest approach
// velocity any torque of the box [tau_min, tau_max] can give one tick ahead (eq. 14, n and
// m_eq held at q_k, the obstacle's approach speed grown by max_obstacle_accel_m_s2 dt):
//   a = J_C M^-1,  v+_max = J_C qd + dt (sum_i max(a_i tau_min_i, a_i tau_max_i) - a b
//                           + n^T Jdot_v qd) - n^T pdot_O + max_obstacle_accel_m_s2 dt
// and the worst-case margin  margin = E_lim(d_used) - S(v+_max).
// A pair needs a row iff its body moves, E_lim applies and margin < 0. The rows go to the
// pairs that need one, smallest margin first; more than kMaxEnergyRows of them: overflow.
// Why an unselected pair cannot exceed its limit in the next tick: v+ is affine in tau,
// v+ = v+_max - dt sum_i (a_i t_i - a_i tau_i) with t_i the maximising bound, so every tau
// of the box gives v+ <= v+_max; S(v) = 1/2 sign(v) m_eq v^2 is non-decreasing in v, so
// S(v+) <= S(v+_max) <= E_lim: without a row, whatever torque the QP picks in the box,
// the pair keeps the limit the row would have imposed (same eq. 14 prediction, same E_lim
// at d_k as the row). Unselected pairs with margin < 0 exist only with overflow set: the
// caller must then treat the tick as unsafe. The argument holds for any torque in the box
// given, so give the box the applied command is finally clamped to (then it also covers
// the braking and retreat fallbacks). What is not covered, as for the tool row today: pairs
// beyond d_max (no limit), delayed or held commands (one tick ahead only).
#pragma once

#include <array>
#include <cstdint>

#include "lwr/common/status.hpp"
#include "lwr/common/types.hpp"
#include "lwr/control/arm_bodies.hpp"
#include "lwr/control/energy_constraint.hpp"
#include "lwr/control/obstacle_geometry.hpp"
#include "lwr/control/obstacle_set.hpp"
#include "lwr/control/payload_mass.hpp"
#include "lwr/control/tick_dynamics.hpp"
#include "lwr/hal/body_region.hpp"
#include "lwr/model/model.hpp"

namespace lwr::control {

inline constexpr int kNumArmPairs = kNumArmBodies * kMaxObstaclePrimitives;
inline constexpr int kMaxEnergyRows = 8;
inline constexpr double kUnboundedMass_kg = 1e9;  // J_C ~ 0 (the tool row's fallback)

struct ArmPairParams {
  // E_lim(d) per body region (index: hal::BodyRegion value; eq. 4-6, 9).
  std::array<EnergyParams, hal::kNumBodyRegions> energy{};
  double distance_margin_m = 0.0;         // taken off every distance
  double max_obstacle_speed_m_s = 0.0;    // times the primitive's age, taken off the distance
  double max_obstacle_accel_m_s2 = 0.0;   // growth of the approach speed in a tick (selection)
  double payload_max_kg = 0.0;            // rated payload at the tool point (minus what M holds)
  bool credit_receding_obstacle = false;  // false: n^T pdot_O clamped to <= 0 (eq. 3)
  // The tool has a row or cone of its own (the controller's): its pairs are skipped.
  bool skip_tool = false;
  // Every pair whose limit applies gets a row, whatever its margin: for a row stricter than
  // the one-tick prediction the margin is taken on (an uncertain qd, an accelerating
  // obstacle over the measurement's age), where an unselected pair is not covered.
  bool row_for_every_pair_in_zone = false;
  // The robot is held responsible for its own velocity only: v = J_C qd (the primitive's
  // velocity neither credited nor charged, no growth of it in the selection); the person's
  // motion is then taken by the distance (max_obstacle_speed_m_s, distance_margin_m).
  // Why: with the person's approach speed in v, a person walking at 1 m/s into an arm at
  // rest gives S = 1/2 m_eq (1 m/s)^2 >> E_lim and no torque can meet the row.
  bool robot_velocity_only = false;
  // > 0: a pair whose m_eq exceeds this gets no row (degenerate: the torques barely move C
  // along n, J_C ~ 0, and the one-tick prediction with m_eq held at q_k blows up S through
  // n^T Jdot_v qd, which does not vanish with J_C). Its terms are still reported.
  double max_equivalent_mass_kg = 0.0;
  // > 0: no jump at the zone's edge. Beyond d_max the limit continues as the energy an arm
  // braking at lead_decel_m_s2 along n sheds before it reaches d_max:
  //   E_lim(d) = E_lim(d_max) + m_eq lead_decel_m_s2 (d - d_max)
  // (in speed: v_lim^2 = v_max(d_max)^2 + 2 a (d - d_max)), so a pair that arrives fast is
  // constrained before it enters. Pairs up to d_max + lead_speed_m_s^2 / (2 a) are evaluated:
  // beyond, v_lim exceeds lead_speed_m_s, the stated bound on any arm point's speed along n.
  double lead_decel_m_s2 = 0.0;
  double lead_speed_m_s = 0.0;
  // E_lim taken where C will be after the tick: d - dt max(0, v+). The paper compares v at
  // k+1 with E_lim at d_k, which lags by s dt v per tick (s the slope of E_lim(d): k in the
  // transition zone, m_eq lead_decel_m_s2 on the lead ramp, 40x steeper for a 9 kg link at
  // 2 m/s^2). With E_lim(d - dt v+) ~ E_lim(d) - s dt v+, the row's condition
  // 1/2 m_eq v+^2 + s dt v+ <= E_lim(d) stays linear in tau: v+ <= v_max with
  // v_max = (-s dt + sqrt((s dt)^2 + 2 m_eq E_lim)) / m_eq (row_E_lim_J = 1/2 m_eq v_max^2).
  // The slope is the larger of the two ramps' on the lead ramp (conservative across d_max).
  // With robot_velocity_only the person may close d by max_obstacle_speed_m_s dt as well:
  // E_lim(d) - s dt max_obstacle_speed_m_s takes the place of E_lim(d).
  bool limit_one_tick_ahead = false;
};

// The tick's quantities. data: updateModel at (q, qd) (body poses, joint axes, L);
// dyn: the same tick's dynamics (qd, M^-1, b, J_ee, dt, payload_in_M_kg); the torque box
// the QP keeps tau in.
struct ArmPairTick {
  const Model<double>& model;
  const Data<double>& data;
  const TickDynamics& dyn;
  const ArmBodies& bodies;
  const ObstacleSet& obstacles;
  const Vec7<double>& tau_min_Nm;
  const Vec7<double>& tau_max_Nm;
  double now_s;
  // pointBiasChain at (data's q, dyn.qd), when the caller has it; nullptr: formed here.
  const PointBiasChain<double>* bias_chain = nullptr;
};

struct ArmPairTerm {
  ClosestPoints cp;                              // C, P, n, d
  Vec3<double> c_body_m = Vec3<double>::Zero();  // C in the link frame (fixed in the tick)
  Row7<double> J_C = Row7<double>::Zero();       // n^T J_v(C) (eq. 2)
  Row7<double> JC_Minv = Row7<double>::Zero();   // J_C M^-1: the row's left-hand side
  double jdot_qd_n_m_s2 = 0.0;                   // n^T Jdot_v qd (eq. 14)
  double m_eq_kg = 0.0;                          // eq. 2 with the payload bound
  bool m_eq_ok = false;                          // false: J_C ~ 0 or a fixed body
  double obstacle_velocity_n_m_s = 0.0;          // n^T pdot_O as credited (eq. 3)
  double v_m_s = 0.0;                            // eq. 3
  double S_J = 0.0;                              // eq. 8
  double d_used_m = 0.0;
  EnergyLimit limit;            // eq. 4-6, 9 at d_used
  double v_plus_max_m_s = 0.0;  // worst case of eq. 14 over the torque box
  double margin_J = 0.0;        // E_lim - S(v_plus_max) (- s dt v_plus_max, one tick ahead)
  double row_E_lim_J = 0.0;     // the energy the row bounds S(v+) by (= E_lim, or see above)
  std::uint8_t body = 0;        // index in ArmBodies
  std::uint8_t primitive = 0;   // index in ObstacleSet
  hal::BodyRegion region = hal::BodyRegion::kUnknown;
  bool evaluated = false;   // closest points known (a valid, used primitive)
  bool dynamic = false;     // the terms from J_C on are filled (limit applies)
  bool needs_row = false;   // moving body, limit applies, margin < 0
  bool degenerate = false;  // m_eq above max_equivalent_mass_kg: no row
  bool lead = false;        // beyond d_max, on the lead ramp (lead_decel_m_s2)
};

struct EnergyRowSelection {
  std::array<std::uint8_t, kMaxEnergyRows> pair{};  // pair indices, smallest margin first
  int count = 0;
  int needing = 0;        // pairs with needs_row
  bool overflow = false;  // needing > kMaxEnergyRows: some pair is unconstrained
};

// Every pair holds its body and primitive index; one that is not evaluated has evaluated =
// dynamic = needs_row = false, its other fields are those of its last evaluation, if any.
struct ArmPairTerms {
  ArmPairTerms();                              // resetArmPairTerms
  std::array<ArmPairTerm, kNumArmPairs> pair;  // index body * kMaxObstaclePrimitives + j
  EnergyRowSelection selection;
  // The primitive slots the last call looked at (usedPrimitives of its set): the slots
  // from there on are already marked unused, so a call visits only its own slots and
  // those the last call used (with one primitive, 8 of the 64 pairs).
  int visited_primitives = 0;
};

// Every pair to ArmPairTerm{} with its indices, no selection, nothing visited (in place:
// an ArmPairTerms{} temporary, 22 KB, would sit on the stack).
void resetArmPairTerms(ArmPairTerms& terms);

[[nodiscard]] constexpr int armPairIndex(int body, int primitive) {
  return body * kMaxObstaclePrimitives + primitive;
}

// Worst-case v+ over the torque box (the selection rule above).
[[nodiscard]] double worstApproachVelocity(const ArmPairTerm& t, const TickDynamics& dyn,
                                           const Vec7<double>& tau_min_Nm,
                                           const Vec7<double>& tau_max_Nm,
                                           double max_obstacle_accel_m_s2);

// Every pair, then the selection. Errors: kInvalidArgument / kOutOfRange for bad bodies,
// parameters or torque box (out untouched); kNonFiniteInput (or closestPoints' error) when a
// valid primitive's pair could not be evaluated: the other pairs are still filled, that
// pair has evaluated = false, and the tick must not trust the set.
[[nodiscard]] Status computeArmPairTerms(const ArmPairTick& tick, const ArmPairParams& params,
                                         ArmPairTerms& out);

// The selection rule on filled terms (computeArmPairTerms calls it).
void selectEnergyRows(ArmPairTerms& terms);

}  // namespace lwr::control
