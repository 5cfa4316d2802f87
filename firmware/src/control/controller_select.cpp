// The controller's solve and command selection (controller.hpp): the tracking QP, the
// acceptance of its point, the retreat (docs/controller.md "Retreat") and the rows of the
// QP at the selected torque.
#include <algorithm>
#include <cmath>

#include "lwr/control/controller.hpp"
#include "lwr/control/obstacle_filter.hpp"
#include "lwr/math/finite.hpp"

namespace lwr::control {

namespace {

// Relative tolerance for accepting a point on a bound.
double tolFor(double bound, double rel) { return rel * (1.0 + std::fabs(bound)); }

bool boxAccepts(const QpProblem& p, const Vec7<double>& x, double rel) {
  for (int i = 0; i < kQpVars; ++i) {
    if (x(i) < p.lb(i) - tolFor(p.lb(i), rel)) return false;
    if (x(i) > p.ub(i) + tolFor(p.ub(i), rel)) return false;
  }
  return true;
}

bool rowsAccept(const QpProblem& p, const Vec7<double>& x, double rel) {
  const Eigen::Matrix<double, kQpRows, 1> Ax = p.A * x;
  for (int r = 0; r < kQpRows; ++r) {
    if (std::isfinite(p.lbA(r)) && Ax(r) < p.lbA(r) - tolFor(p.lbA(r), rel)) return false;
    if (std::isfinite(p.ubA(r)) && Ax(r) > p.ubA(r) + tolFor(p.ubA(r), rel)) return false;
  }
  return true;
}

bool conesAccept(const QpProblem& p, const Vec7<double>& x, double rel) {
  for (int c = 0; c < kQpCones; ++c) {
    const qp::Cone<kQpVars, kQpConeDim>& k = p.cones[c];
    if (!k.enabled) continue;
    const double rhs = k.c.dot(x) + k.d;
    if ((k.F * x + k.g).norm() > rhs + tolFor(rhs, rel)) return false;
  }
  return true;
}

// A solver point is applied only if it satisfies every hard constraint (to rel).
bool pointSatisfiesConstraints(const QpProblem& p, const Vec7<double>& x, double rel) {
  if (!lwr::allFinite(x)) return false;
  return boxAccepts(p, x, rel) && rowsAccept(p, x, rel) && conesAccept(p, x, rel);
}

bool solverPointUsable(qp::SolveStatus s) {
  return s == qp::SolveStatus::kOptimal || s == qp::SolveStatus::kIterationLimit;
}

bool onBound(double x, double bound, double rel) {
  return std::fabs(x - bound) <= tolFor(bound, rel);
}

bool rowActive(const QpProblem& p, double ax, int r, double rel) {
  return (std::isfinite(p.lbA(r)) && ax <= p.lbA(r) + tolFor(p.lbA(r), rel)) ||
         (std::isfinite(p.ubA(r)) && ax >= p.ubA(r) - tolFor(p.ubA(r), rel));
}

}  // namespace

SolveTrace Controller::solveTrackingQp(std::uint32_t& faults) {
  SolveTrace s;
  s.status = qp::solve(qp_.problem, qp_.workspace, qp_.solution, trackingSolveSettings());
  s.solved = true;
  s.iterations = qp_.solution.iterations;
  s.work = qp_.solution.work;
  s.objective = qp_.solution.objective;
  s.x = qp_.solution.x;
  if (s.status == qp::SolveStatus::kInfeasible) faults |= kQpInfeasible;
  if (s.status == qp::SolveStatus::kIterationLimit) faults |= kQpIterationLimit;
  if (s.status == qp::SolveStatus::kInvalidInput) faults |= kQpInvalid;
  if (qp_.solution.work_exhausted) faults |= kTickBudgetExhausted;
  return s;
}

// The solver point if it satisfies every hard constraint; else the retreat when the
// energy limit cannot be met while the obstacle itself approaches along n (v_obs_n < 0,
// eq. 3) or d < d_safe (zone 2, eq. 6): damped braking brings the arm to rest, but a
// faster human still hits it; moving C away along -n at full available torque lowers the
// relative speed at contact (eq. 3, 8). With a stated velocity noise sigma_v the obstacle
// approaches only beyond c_sigma sigma_v (obstacle_filter.hpp): noise of a still obstacle
// must not throw the arm into a full-torque retreat (with C barely able to move along n,
// that retreat spun the arm up). The retreat QP is solved whenever this holds, so
// the report shows the maximum available retreat acceleration even when the switch is off
// (command unchanged then). Otherwise damped braking.
Command Controller::selectCommand(const TickDynamics& dyn, const Command& brake,
                                  const TickTrace& trace, RetreatTrace& retreat) {
  const QpProblem& p = qp_.problem;
  const SolveTrace& s = trace.solve;
  Command cmd = brake;
  if (solverPointUsable(s.status) && pointSatisfiesConstraints(p, s.x, cfg_.accept_tolerance)) {
    cmd.tau_Nm = s.x.cwiseMax(p.lb).cwiseMin(p.ub);
    cmd.mode = s.status == qp::SolveStatus::kOptimal ? Mode::kTracking : Mode::kTrackingBestPoint;
    return cmd;
  }
  if (solverPointUsable(s.status)) cmd.faults |= kQpSolutionRejected;
  const ObstacleTrace& ob = trace.obstacle;
  const double approach_noise_m_s = kObstacleSigmaMultiplier * cfg_.obstacle_velocity_sigma_m_s;
  const bool approaching = ob.contact.obstacle_velocity_n_m_s < -approach_noise_m_s;
  const bool wanted = s.status != qp::SolveStatus::kInvalidInput && ob.contact_ok &&
                      ob.limit.applies && (approaching || ob.limit.zone == 2);
  if (!wanted) return cmd;
  const bool retreat_ok = solveRetreat(ob.JC_Minv, brake.tau_Nm, s.work, retreat);
  if (retreat.budget_exhausted) cmd.faults |= kTickBudgetExhausted;
  if (!retreat_ok) return cmd;
  const Vec7<double>& x = qp_.retreat_solution.x;
  retreat.solved = true;
  retreat.accel_max_m_s2 = -(ob.JC_Minv.dot(x - dyn.b) + ob.contact.jdot_qd_n_m_s2);
  if (cfg_.retreat_when_infeasible) {
    cmd.tau_Nm = x.cwiseMax(p.lb).cwiseMin(p.ub);
    cmd.mode = Mode::kRetreat;
  }
  return cmd;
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
bool Controller::solveRetreat(const Row7<double>& a, const Vec7<double>& tau_ref, int tracking_work,
                              RetreatTrace& retreat) {
  constexpr double kRetreatWeight = 1e4;
  // An active-set step per working-set change; a vertex of 7 variables needs ~7 adds plus
  // a few exchanges. Bounded well below the compile-time bound: this second solve runs
  // only in ticks where the first one failed (its cost adds to that tick's budget).
  constexpr int kRetreatMaxIterations = 6 * kQpVars;
  const double a_norm = a.norm();
  const double tau_norm = cfg_.limits.tau_max_Nm.norm();
  // J_C ~ 0 (C cannot move along n, or m_eq = 1e9 fallback): nothing to retreat with.
  if (!(a_norm > 1e-9) || !std::isfinite(a_norm) || !lwr::allFinite(tau_ref)) return false;
  QpProblem& p = qp_.retreat_problem;
  const QpProblem& tracking = qp_.problem;
  p.lb = tracking.lb;
  p.ub = tracking.ub;
  p.A = tracking.A;
  p.lbA = tracking.lbA;
  p.ubA = tracking.ubA;
  // The tool's energy row / cone is what cannot be met. The link rows stay: retreating the
  // tool must not drive a link into the person (no retreat point then: damped braking).
  p.A.row(kQpEnergyRow).setZero();
  p.lbA(kQpEnergyRow) = -qp::kInf;
  p.ubA(kQpEnergyRow) = qp::kInf;
  p.cones[0].enabled = false;  // as in assembleTrackingQp: its data is never read
  p.H.setIdentity();
  const double w = kRetreatWeight * tau_norm / a_norm;
  p.f = w * a.transpose() - tau_ref;
  qp::Settings st = qp_.settings;
  st.warm_start = false;  // a different objective every tick: no useful working set
  st.max_iterations = kRetreatMaxIterations;
  // The tick's work budget is shared: the retreat gets what the tracking solve left.
  st.max_work = qp_.settings.max_work < 0 ? -1 : std::max(0, qp_.settings.max_work - tracking_work);
  const qp::SolveStatus rs = qp::solve(p, qp_.retreat_workspace, qp_.retreat_solution, st);
  retreat.iterations = qp_.retreat_solution.iterations;
  retreat.budget_exhausted = qp_.retreat_solution.work_exhausted;
  retreat.work = qp_.retreat_solution.work;
  if (!solverPointUsable(rs)) return false;
  return pointSatisfiesConstraints(p, qp_.retreat_solution.x, cfg_.accept_tolerance);
}

// The QP's bounds, rows and cone at the selected torque (before the final clamp, which is
// a no-op for an accepted point; fallback torques are within limits by construction), and
// the one-step predictions of eq. 14 at it.
AppliedTrace Controller::appliedTrace(const TickDynamics& dyn, const ObstacleTrace& ob,
                                      const Vec7<double>& tau) const {
  const QpProblem& p = qp_.problem;
  const double rel = cfg_.accept_tolerance;
  AppliedTrace a;
  for (int i = 0; i < kQpVars; ++i)
    if (onBound(tau(i), p.lb(i), rel) || onBound(tau(i), p.ub(i), rel)) ++a.active_bounds;
  a.limits_active = a.active_bounds;
  const Eigen::Matrix<double, kQpRows, 1> Ax = p.A * tau;
  for (int r = 0; r < kQpRows; ++r) {
    if (!rowActive(p, Ax(r), r, rel)) continue;
    ++a.active_rows;
    if (r == kQpEnergyRow) a.constraint_binding = true;
    if (r >= kQpArmRow0) ++a.arm_rows_binding;
    if (r < kDof) ++a.limits_active;
  }
  const qp::Cone<kQpVars, kQpConeDim>& k = p.cones[0];
  if (k.enabled) {
    const double lhs = (k.F * tau + k.g).norm();
    a.predicted_energy_J = 0.5 * lhs * lhs;
    if (lhs >= k.d - tolFor(k.d, rel)) {
      ++a.active_cones;
      a.constraint_binding = true;
    }
  }
  if (!ob.contact_ok) return a;
  a.retreat_accel_m_s2 = -(ob.JC_Minv.dot(tau - dyn.b) + ob.contact.jdot_qd_n_m_s2);
  a.predicted_v_m_s = predictedApproachVelocity(dyn, ob.contact, tau);
  a.predicted_S_J = signedEnergy(ob.contact.m_eq_kg, a.predicted_v_m_s);
  if (!k.enabled) a.predicted_energy_J = a.predicted_S_J;
  return a;
}

}  // namespace lwr::control
