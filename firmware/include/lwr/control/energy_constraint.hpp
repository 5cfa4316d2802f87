// Energy safety indicator and its constraint on tau (paper eq. 2-9, 14, 15;
// docs/method.md). Pure functions of the tick's dynamics (TickDynamics: M^-1, L, b, qd,
// dt) and the contact terms at the closest point C (EnergyContact).
//
//   J_C = n^T J_v(C) (1x7),  1/m_eq = J_C M^-1 J_C^T                         (eq. 2)
//   v = J_C qd - n^T pdot_O  (positive = approaching)                         (eq. 3)
//   S = 1/2 sign(v) m_eq v^2  (moving away is never limited)                  (eq. 8)
//   E_lim(d): d > d_max: none; d_safe <= d <= d_max: E_safe + k (d - d_safe);
//             d < d_safe: E_safe                                              (eq. 4-6, 9)
//   v+ = J_C qd + dt (J_C M^-1 (tau - b) + n^T Jdot_v qd) - n^T pdot_O          (eq. 14)
//   (m_eq, n at q_k). The dt Jdot qd term is the velocity-product (centripetal and
//   Coriolis) acceleration of C at qdd = 0; leaving it out let the plant overshoot the
//   binding limit by ~0.6-0.9% of E_lim in scenario C. Callers pass jdot_qd = n^T Jdot_v qd
//   (m/s^2; model pointJdotQdot at C); 0 is the paper's first-order form.
//
// Variants (EnergyVariant):
//  kSignedDirectional (paper, eq. 15): 1/2 sign(v+) m_eq v+^2 <= E_lim is exactly the
//    half-space v+ <= v_max with v_max = sqrt(2 E_lim / m_eq) (E_lim >= 0) or
//    -sqrt(-2 E_lim / m_eq) (E_lim < 0): one linear row on tau.
//  kPointKineticCone: translational kinetic energy of C relative to the obstacle,
//    1/2 w^T Lambda_C w <= E_lim, w = J_v qd + dt (J_v qdd + Jdot_v qd) - pdot_O,
//    Lambda_C = (J_v M^-1 J_v^T)^-1.
//    With G = J_v M^-1 J_v^T = L_G L_G^T: ||L_G^-1 w|| <= sqrt(2 E_lim), a 3-D cone.
//  kArmKineticCone: whole-arm kinetic energy 1/2 qd+^T M qd+ <= E_lim; with M = L L^T,
//    L^T qd+ = L^T qd + dt L^-1 (tau - b): ||F tau + g|| <= sqrt(2 E_lim), a 7-D cone
//    (obstacle motion does not enter: it bounds the arm's own energy; it is written in
//    joint space, so there is no Jdot qd term: qd+ = qd + dt qdd is the whole prediction).
// The two cone variants are unsigned: they also limit moving away, and with
// E_lim = 0 they demand a full stop (which may be infeasible in one tick: the
// controller then falls back to damped braking, which only removes energy).
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdint>

#include "lwr/common/status.hpp"
#include "lwr/common/types.hpp"
#include "lwr/control/command_timing.hpp"
#include "lwr/control/tick_dynamics.hpp"
#include "lwr/linalg/cholesky.hpp"
#include "lwr/math/finite.hpp"

namespace lwr::control {

enum class EnergyVariant : std::uint8_t {
  kNone = 0,               // no energy constraint (scenarios A, B)
  kSignedDirectional = 1,  // paper eq. 14-15 (default)
  kPointKineticCone = 2,   // 3-D cone on the point's kinetic energy
  kArmKineticCone = 3,     // 7-D cone on the arm's kinetic energy
};

constexpr const char* toString(EnergyVariant v) {
  switch (v) {
    case EnergyVariant::kNone:
      return "none";
    case EnergyVariant::kSignedDirectional:
      return "signed_directional";
    case EnergyVariant::kPointKineticCone:
      return "point_kinetic_cone";
    case EnergyVariant::kArmKineticCone:
      return "arm_kinetic_cone";
  }
  return "unknown";
}

// The unsigned cone variants (one cone per QP: they cannot express held commands).
constexpr bool isConeVariant(EnergyVariant v) {
  return v == EnergyVariant::kPointKineticCone || v == EnergyVariant::kArmKineticCone;
}

struct EnergyParams {
  EnergyVariant variant = EnergyVariant::kSignedDirectional;
  double E_safe_J = 0.01;  // energy allowed at and below d_safe
  double k_N = 0.44;       // slope of E_lim in the transition zone (equivalent braking force)
  double d_safe_m = 0.8;
  double d_max_m = 1.5;  // beyond: no constraint
};

[[nodiscard]] inline bool valid(const EnergyParams& p) {
  return std::isfinite(p.E_safe_J) && std::isfinite(p.k_N) && std::isfinite(p.d_safe_m) &&
         std::isfinite(p.d_max_m) && p.E_safe_J >= 0.0 && p.k_N >= 0.0 && p.d_safe_m >= 0.0 &&
         p.d_max_m >= p.d_safe_m;
}

struct EnergyLimit {
  bool applies = false;  // false in zone 0 (d > d_max) or variant kNone
  double E_lim_J = 0.0;
  int zone = 0;  // 0: d > d_max, 1: transition, 2: d < d_safe
};

// eq. 4-6, 9.
inline EnergyLimit energyLimit(double d_m, const EnergyParams& p) {
  EnergyLimit r;
  if (p.variant == EnergyVariant::kNone) return r;
  if (!std::isfinite(d_m)) d_m = -1.0;  // unknown distance: worst case (closest zone)
  if (d_m > p.d_max_m) return r;
  r.applies = true;
  if (d_m >= p.d_safe_m) {
    r.zone = 1;
    r.E_lim_J = p.E_safe_J + p.k_N * (d_m - p.d_safe_m);
  } else {
    r.zone = 2;
    r.E_lim_J = p.E_safe_J;
  }
  return r;
}

// eq. 8.
inline double signedEnergy(double m_eq_kg, double v_m_s) {
  const double e = 0.5 * m_eq_kg * v_m_s * v_m_s;
  return v_m_s < 0.0 ? -e : e;
}

// eq. 15: the largest approaching velocity with S <= E_lim.
inline double maxApproachVelocity(double E_lim_J, double m_eq_kg) {
  return E_lim_J >= 0.0 ? std::sqrt(2.0 * E_lim_J / m_eq_kg) : -std::sqrt(-2.0 * E_lim_J / m_eq_kg);
}

// Normal velocity (eq. 3) from J_C, qd and the obstacle velocity along n.
inline double approachVelocity(const Row7<double>& J_C, const Vec7<double>& qd,
                               double n_dot_obstacle_velocity_m_s) {
  return J_C.dot(qd) - n_dot_obstacle_velocity_m_s;
}

// The terms of the energy constraint at the closest point C along n (contact_point.hpp
// computes J_v, J_C, Jdot_v qd and m_eq; eq. 2, 3, 14).
struct EnergyContact {
  Row7<double> J_C = Row7<double>::Zero();           // n^T J_v(C)
  Mat3x7<double> J_v = Mat3x7<double>::Zero();       // point Jacobian at C (point cone)
  Vec3<double> jdot_qd_m_s2 = Vec3<double>::Zero();  // Jdot_v qd at C (point cone)
  double jdot_qd_n_m_s2 = 0.0;                       // n^T Jdot_v qd (0: first-order eq. 14)
  double m_eq_kg = 0.0;                              // eq. 2, with the caller's bounds added
  Vec3<double> obstacle_velocity_m_s = Vec3<double>::Zero();  // pdot_O (point cone)
  double obstacle_velocity_n_m_s = 0.0;                       // n^T pdot_O as credited in v (eq. 3)
  // Approach speed added in the signed row for the uncertainty of n (0: the paper's row).
  double normal_uncertainty_speed_m_s = 0.0;
  // Bound on the error of qd (velocity_estimator.hpp; 0: measured) and what it adds to the
  // approach speed in the signed row: |J_C| . bound (componentwise absolute values).
  Vec7<double> qd_error_bound_rad_s = Vec7<double>::Zero();
  double joint_velocity_uncertainty_speed_m_s = 0.0;
  // Bound on the obstacle's acceleration towards C: over the j ticks the row looks ahead
  // its approach speed may grow by a j dt (0: its velocity is held, the paper's row).
  double obstacle_accel_m_s2 = 0.0;
  // Age of the obstacle velocity (sensor latency, stale ticks): the obstacle has had that
  // long to speed up already, so the growth is a (age + j dt). Never above the stated top
  // speed along n (obstacle_max_speed_m_s > 0; 0: no cap).
  double obstacle_velocity_age_s = 0.0;
  double obstacle_max_speed_m_s = 0.0;
};

// How much faster than its credited velocity the obstacle may approach C after t_s of
// speeding up at obstacle_accel_m_s2: a t, capped where the approach speed would pass the
// stated top speed (a person's speed is bounded: docs/controller.md "Moving obstacles").
inline double obstacleSpeedGain(const EnergyContact& c, double t_s) {
  const double gain = c.obstacle_accel_m_s2 * t_s;
  if (!(c.obstacle_max_speed_m_s > 0.0)) return gain;
  // approach speed credited: -n^T pdot_O; room left below the top speed
  const double room_m_s = std::fmax(0.0, c.obstacle_max_speed_m_s + c.obstacle_velocity_n_m_s);
  return std::fmin(gain, room_m_s);
}

// Predicted v+ (eq. 14) for a given tau (n^T pdot_O as credited, no uncertainty speed).
inline double predictedApproachVelocity(const TickDynamics& dyn, const EnergyContact& c,
                                        const Vec7<double>& tau) {
  return c.J_C.dot(dyn.qd_rad_s + dyn.dt_s * (dyn.Minv * (tau - dyn.b))) +
         dyn.dt_s * c.jdot_qd_n_m_s2 - c.obstacle_velocity_n_m_s;
}

// Variant kSignedDirectional as one row  a tau <= ub, scaled by 1/dt (units m/s^2):
//   a = J_C M^-1,  ub = (v_max - J_C qd + n^T pdot_O) / dt + J_C M^-1 b - n^T Jdot_v qd,
// n^T pdot_O lowered by the uncertainty speed of n.
//
// With a command timing (command_timing.hpp) dyn's joint state is the one at the command's
// start (k + D) and the command may act over j = 1..H+1 ticks; the approach velocity after
// j ticks, v_j = J_C qd_{k+D} + j dt J_C M^-1 (tau - b) + (D + j) dt n^T Jdot_v qd - n^T pdot_O,
// bounds the same scalar J_C M^-1 tau, so every v_j <= v_max is ONE row with
//   ub = min_j (v_max - J_C qd_{k+D} + n^T pdot_O) / (j dt) + J_C M^-1 b - (D + j)/j n^T Jdot_v qd.
// With an obstacle acceleration bound a, n^T pdot_O is lowered by a (age + (D + j) dt) for
// each j, age the measurement's (obstacleSpeedGain, capped at the stated top speed).
// D = H = 0 and a = 0 is the row above, bit for bit.
[[nodiscard]] inline Status signedEnergyRow(const TickDynamics& dyn, const EnergyContact& c,
                                            double E_lim_J, const CommandTimingParams& timing,
                                            Row7<double>& a, double& ub) {
  const double dt_s = dyn.dt_s;
  if (!(c.m_eq_kg > 0.0) || !(dt_s > 0.0) || !std::isfinite(E_lim_J) || !valid(timing))
    return Status::kOutOfRange;
  a.noalias() = c.J_C * dyn.Minv;
  const double v_max = maxApproachVelocity(E_lim_J, c.m_eq_kg);
  const double v_obstacle = c.obstacle_velocity_n_m_s - c.normal_uncertainty_speed_m_s -
                            c.joint_velocity_uncertainty_speed_m_s;
  const double v_arm_m_s = c.J_C.dot(dyn.qd_rad_s);
  const double a_dot_b = a.dot(dyn.b);
  for (int j = 1; j <= timing.hold_ticks + 1; ++j) {
    const double ahead_s = (timing.delay_ticks + j) * dt_s;
    const double velocity_margin_m_s =
        v_max - v_arm_m_s +
        (v_obstacle - obstacleSpeedGain(c, c.obstacle_velocity_age_s + ahead_s));
    const double drift_ticks = static_cast<double>(timing.delay_ticks + j) / j;
    const double ub_j = velocity_margin_m_s / (j * dt_s) + a_dot_b - drift_ticks * c.jdot_qd_n_m_s2;
    ub = j == 1 ? ub_j : std::fmin(ub, ub_j);
  }
  return (lwr::allFinite(a) && std::isfinite(ub)) ? Status::kOk : Status::kNonFiniteInput;
}

// The paper's timing: the command acts at once, over one tick.
[[nodiscard]] inline Status signedEnergyRow(const TickDynamics& dyn, const EnergyContact& c,
                                            double E_lim_J, Row7<double>& a, double& ub) {
  return signedEnergyRow(dyn, c, E_lim_J, CommandTimingParams{}, a, ub);
}

// A cone ||F tau + g|| <= d, CD rows (unused rows zero).
template <int CD>
struct EnergyCone {
  Eigen::Matrix<double, CD, kDof> F = Eigen::Matrix<double, CD, kDof>::Zero();
  Eigen::Matrix<double, CD, 1> g = Eigen::Matrix<double, CD, 1>::Zero();
  double d = 0.0;  // sqrt(2 max(E_lim, 0)), J^0.5
};

// An error e of qd with |e_i| <= bound_i moves the cone's vector F tau + g by B e, B the
// matrix that maps qd into it (whitened J_v for the point cone, L^T for the arm cone):
// ||B e|| <= sum_i bound_i ||B col i||, taken off the cone's radius (never below 0: a
// full stop) so that the cone holds for every qd within the bound.
template <int Rows>
inline double coneVelocityMargin(const Eigen::Matrix<double, Rows, kDof>& B,
                                 const Vec7<double>& qd_error_bound_rad_s) {
  double margin = 0.0;
  for (int i = 0; i < kDof; ++i) margin += qd_error_bound_rad_s(i) * B.col(i).norm();
  return margin;
}

// Variant kPointKineticCone into the first 3 rows of a CD >= 3 cone.
template <int CD>
[[nodiscard]] inline Status pointKineticCone(const TickDynamics& dyn, const EnergyContact& c,
                                             double E_lim_J, EnergyCone<CD>& cone) {
  static_assert(CD >= 3, "point cone needs 3 rows");
  const Mat3x7<double>& J_v = c.J_v;
  const double dt_s = dyn.dt_s;
  const Mat3x7<double> JMinv = J_v * dyn.Minv;
  const Mat3<double> G = JMinv * J_v.transpose();
  Mat3<double> L3;
  if (!choleskyLower<double, 3>(Mat3<double>(0.5 * (G + G.transpose())), 0.0, L3))
    return Status::kNotPositiveDefinite;
  Mat3x7<double> F3 = dt_s * JMinv;
  // w+ = J_v qd + dt (J_v M^-1 (tau - b) + Jdot_v qd) - pdot_O (eq. 14 for the 3-D point).
  Vec3<double> g3 =
      J_v * dyn.qd_rad_s - dt_s * (JMinv * dyn.b) + dt_s * c.jdot_qd_m_s2 - c.obstacle_velocity_m_s;
  solveLowerInPlace(L3, F3);  // F3 := L3^{-1} F3, g3 := L3^{-1} g3 (whitened, eq. 14)
  solveLowerInPlace(L3, g3);
  cone.F.setZero();
  cone.g.setZero();
  cone.F.template topRows<3>() = F3;
  cone.g.template head<3>() = g3;
  cone.d = std::sqrt(2.0 * std::fmax(E_lim_J, 0.0));
  if ((c.qd_error_bound_rad_s.array() > 0.0).any()) {
    Mat3x7<double> whitened_J_v = J_v;
    solveLowerInPlace(L3, whitened_J_v);
    cone.d = std::fmax(0.0, cone.d - coneVelocityMargin<3>(whitened_J_v, c.qd_error_bound_rad_s));
  }
  return (lwr::allFinite(cone.F) && lwr::allFinite(cone.g)) ? Status::kOk : Status::kNonFiniteInput;
}

// Variant kArmKineticCone (CD >= 7), from the Cholesky factor L of M.
// qd_error_bound_rad_s: the bound on the error of qd (zero: measured).
template <int CD>
[[nodiscard]] inline Status armKineticCone(const TickDynamics& dyn, double E_lim_J,
                                           const Vec7<double>& qd_error_bound_rad_s,
                                           EnergyCone<CD>& cone) {
  static_assert(CD >= kDof, "arm cone needs 7 rows");
  Mat7<double> Linv = Mat7<double>::Identity();
  for (int j = 0; j < kDof; ++j) {  // vector right-hand sides: no heap fallback on newlib
    Vec7<double> col = Linv.col(j);
    dyn.L.template triangularView<Eigen::Lower>().solveInPlace(col);
    Linv.col(j) = col;
  }
  cone.F.setZero();
  cone.g.setZero();
  cone.F.template topRows<kDof>() = dyn.dt_s * Linv;
  cone.g.template head<kDof>() = dyn.L.transpose() * dyn.qd_rad_s - dyn.dt_s * (Linv * dyn.b);
  cone.d = std::sqrt(2.0 * std::fmax(E_lim_J, 0.0));
  if ((qd_error_bound_rad_s.array() > 0.0).any()) {
    const Mat7<double> Lt = dyn.L.transpose();
    cone.d = std::fmax(0.0, cone.d - coneVelocityMargin<kDof>(Lt, qd_error_bound_rad_s));
  }
  return (lwr::allFinite(cone.F) && lwr::allFinite(cone.g)) ? Status::kOk : Status::kNonFiniteInput;
}

template <int CD>
[[nodiscard]] inline Status armKineticCone(const TickDynamics& dyn, double E_lim_J,
                                           EnergyCone<CD>& cone) {
  return armKineticCone(dyn, E_lim_J, Vec7<double>::Zero(), cone);
}

}  // namespace lwr::control
