// Dense dual active-set QP solver with second-order cones, header-only, allocation-free,
// every loop bounded at compile time. Modules (one job each):
//   factorization.hpp    Cholesky of the Hessian, J / R factor of the working set (Givens)
//   constraints.hpp      constraint ids, normals, violations, input validation
//   working_set.hpp      working-set bookkeeping, warm-start rebuild
//   dual_active_set.hpp  the Goldfarb-Idnani core
//   cone_rounds.hpp      SQP rounds for cones with c != 0
//   cone_multiplier.hpp  multiplier search for cones with c = 0
//   result.hpp           Solution, multipliers / certificate, warm-start state
//   tolerances.hpp       every internal tolerance, named; workspace.hpp the state
//
// METHOD
// 1. Linear constraints: the dual active-set method of Goldfarb & Idnani ("A numerically
//    stable dual method for solving strictly convex quadratic programs", Math. Prog. 27,
//    1983), the method of quadprog / eiquadprog. With H = L L^T (Cholesky, once per
//    Hessian) the working set W is kept as the factorisation J = L^{-T} Q, L^{-1} N_W =
//    Q [R; 0] (R upper triangular); constraints are added / dropped with Givens rotations
//    (O(N^2) each). Every two-sided row and bound is two one-sided constraints n^T x >= b.
//    Each iteration adds the most violated constraint (violation scaled to a distance,
//    row / ||row||); a full step adds it, a partial step drops the blocking working-set
//    constraint. The dual objective increases strictly at every full step, so no working
//    set repeats (no cycling); a normal that is (numerically) in the span of the working
//    set gives a pure dual step that drops a constraint, so duplicated / parallel rows are
//    handled without a rank-deficient factorisation. If the violated constraint cannot be
//    added (no primal direction, no blocking multiplier) the problem is infeasible and the
//    dual ray is a Farkas certificate.
// 2. Cones: sequential quadratic programming on the exact conic problem. At a
//    linearisation point x_k each cone h_i(x) = ||F_i x + g_i|| - c_i^T x - d_i <= 0 is
//    replaced by its supporting half-space u_k^T (F_i x + g_i) <= c_i^T x + d_i,
//    u_k = (F_i x_k + g_i) / ||F_i x_k + g_i|| (valid for the whole cone by Cauchy-Schwarz,
//    so an infeasible subproblem proves the cone problem infeasible), and the Hessian gets
//    the cone curvature mu_i grad^2 h_i(x_k) = mu_i F^T (I - u u^T) F / ||F x_k + g||
//    (mu_i = the half-space multiplier of the previous round): Newton's method on the KKT
//    system, quadratically convergent. Rounds stop when the true conic KKT conditions
//    hold (cone violation <= feasibility_tol, stationarity residual with the exact cone
//    gradient <= stationarity_tol, relative); the first round without curvature is
//    continued in place (a dual method just adds the new half-space). A cone with c = 0,
//    d <= feasibility_tol * max(1, max|F|) (zero energy, E_lim = 0) is the set
//    F x + g = 0 and is solved exactly as CD equality rows (the apex is not smooth).
//    A cone with c != 0 whose optimum is its apex (not smooth: the rounds converge slowly
//    there) is caught by the apex test after tol::kApexTestRound rounds: the QP with
//    F x + g = 0 and c^T x + d >= 0 in its place, accepted if the multipliers (y, z) of
//    those constraints satisfy ||z|| <= y and the rest of the conic KKT test holds. When
//    the rows and the half-space exceed N independent normals (F square with c in its row
//    span, say) the test can miss, and the rounds may end with kIterationLimit (flagged).
//    The c = 0 multiplier search also ends as converged when nu has stalled
//    (tol::kNuStallRel) with every cone feasible and complementarity met: with a Hessian
//    condition of ~1e12 rounding keeps ||F x + g|| - d above its tight target.
// 3. Warm start (Settings::warm_start): the working set, the point and the cone
//    multipliers of the previous kOptimal solve are kept in the Workspace. The new
//    working set is rebuilt from them (dependent normals skipped), the equality-
//    constrained optimum and its multipliers computed, negative multipliers dropped one by
//    one, and the dual method continues from that dual-feasible point.
//
// STATUS
//   kOptimal        x, multipliers (sign convention in problem.hpp), objective.
//   kInfeasible     y_bounds / y_rows / y_cones / z_cones hold a Farkas certificate
//                   (normalised to max |y| = 1): y_bounds + A^T y_rows + sum_i (y_cones[i] c_i
//                   - F_i^T z_cones[i]) = 0 and sum_j y_bounds[j] (lb_j if y>0 else ub_j)
//                   + sum_r y_rows[r] (lbA_r if y>0 else ubA_r) + sum_i (z_i^T g_i - y_i d_i)
//                   > 0, ||z_i|| <= y_i; infeasible_constraint = id of the constraint that
//                   could not be added; x = last iterate clipped to [lb, ub] (finite, not
//                   feasible: the caller brakes).
//   kIterationLimit x = the best point known: the last iterate, or the previous (warm)
//                   solution if that one satisfies the current constraints and the last
//                   iterate does not; primal_feasible / max_violation say which holds.
//   kInvalidInput   x = 0 clipped to the (valid parts of the) box, all multipliers 0.
//                   Also for finite data beyond tol::kMaxDataMagnitude (1e12).
//   x is finite for every status.
//
// Constraint ids (Solution::infeasible_constraint, Workspace::active): bound j lower 2j,
// upper 2j+1; row r lower 2(N+r), upper 2(N+r)+1; cone i half-space 2(N+M+i); cone i
// equality row k (zero-energy cone) 2(N+M+NC+i*CD+k) (+1 for the upper side).
#pragma once

#include <Eigen/Core>
#include <cmath>

#include "lwr/qp/array_extent.hpp"
#include "lwr/qp/cone_multiplier.hpp"
#include "lwr/qp/cone_rounds.hpp"
#include "lwr/qp/constraints.hpp"
#include "lwr/qp/problem.hpp"
#include "lwr/qp/result.hpp"
#include "lwr/qp/tolerances.hpp"
#include "lwr/qp/workspace.hpp"

namespace lwr::qp {
namespace detail {

// Per-solve constraint data: row norms, cone state cleared, empty working set.
template <int N, int M, int NC, int CD>
void resetSolveState(const Problem<N, M, NC, CD>& p, Workspace<N, M, NC, CD>& ws) {
  for (int r = 0; r < M; ++r) ws.cons.row_norm(r) = p.A.row(r).norm();
  for (int i = 0; i < NC; ++i) {
    ws.cons.cut_on[i] = false;
    ws.cons.apex[i] = false;
    ws.cone.mu[i] = 0.0;
    ws.cons.cut_n[i].setZero();
    ws.cons.cut_b[i] = 0.0;
    ws.cons.cut_norm[i] = 0.0;
    ws.cons.apex_norm[i].setZero();
  }
  ws.set.size = 0;
  ws.it.x.setZero();
  ws.it.r.setZero();
}

// Zero rows and zero-energy cones (c = 0, d ~ 0: F x + g = 0, solved as CD equality rows,
// the apex is not smooth). False if one of them cannot be met by any x.
template <int N, int M, int NC, int CD>
bool classifyDegenerate(const Problem<N, M, NC, CD>& p, Workspace<N, M, NC, CD>& ws,
                        const Settings& st) {
  for (int r = 0; r < M; ++r) {
    // A zero row constrains nothing if 0 is in [lbA, ubA], else the problem is infeasible.
    if (ws.cons.row_norm(r) > 0.0) continue;
    if (p.lbA(r) > 0.0 || p.ubA(r) < 0.0) return false;
  }
  for (int i = 0; i < NC; ++i) {
    const auto& cn = p.cones[i];
    if (!cn.enabled) continue;
    const double fmax = cn.F.cwiseAbs().maxCoeff();
    if (!(cn.c.cwiseAbs().maxCoeff() == 0.0 &&
          cn.d <= st.feasibility_tol * (fmax > 1.0 ? fmax : 1.0)))
      continue;
    if (cn.d < 0.0) return false;
    ws.cons.apex[i] = true;
    for (int k = 0; k < CD; ++k) {
      ws.cons.apex_norm[i](k) = cn.F.row(k).norm();
      if (ws.cons.apex_norm[i](k) == 0.0 && cn.g(k) != 0.0) return false;
    }
  }
  return true;
}

// Whether every enabled cone that is not a zero-energy cone has c = 0 (multiplier search).
template <int N, int M, int NC, int CD>
bool allConesHaveZeroC(const Problem<N, M, NC, CD>& p, const Workspace<N, M, NC, CD>& ws) {
  bool all_c_zero = true;
  for (int i = 0; i < NC; ++i) {
    const auto& cn = p.cones[i];
    if (cn.enabled && !ws.cons.apex[i] && cn.c.cwiseAbs().maxCoeff() != 0.0) all_c_zero = false;
  }
  return all_c_zero;
}

template <int N, int M, int NC, int CD>
SolveStatus solveProblem(const Problem<N, M, NC, CD>& p, Workspace<N, M, NC, CD>& ws,
                         Solution<N, M, NC, CD>& sol, const Settings& st) {
  ws.meter.start(st.max_work);
  if (!validProblem(p)) return invalid(p, ws, sol);
  int max_iter = Workspace<N, M, NC, CD>::kMaxIterations;
  if (st.max_iterations > 0 && st.max_iterations < max_iter) max_iter = st.max_iterations;
  sol.infeasible_constraint = -1;
  resetSolveState(p, ws);
  if (!classifyDegenerate(p, ws, st)) {
    sol = Solution<N, M, NC, CD>();
    return infeasible(p, ws, sol, -1, 0, 0);
  }
  int ids[kExtent<N>];
  int count = 0;
  const bool warm = st.warm_start && ws.warm.valid;
  if (warm) {
    count = ws.warm.count;
    for (int k = 0; k < count; ++k) ids[k] = ws.warm.active[k];
  }
  if (allConesHaveZeroC(p, ws)) return solveNu(p, ws, sol, st, max_iter, ids, count, warm);
  return solveConeRounds(p, ws, sol, st, max_iter, ids, count, warm);
}

}  // namespace detail

// Solves the problem (see the method notes at the top of this file). Allocation-free,
// bounded by Workspace::kMaxIterations active-set steps and kMaxOuterIterations cone
// rounds, and by Settings::max_work priced units of work (work_meter.hpp). The workspace
// carries the warm-start state from one call to the next.
template <int N, int M, int NC, int CD>
[[nodiscard]] SolveStatus solve(const Problem<N, M, NC, CD>& problem,
                                Workspace<N, M, NC, CD>& workspace,
                                Solution<N, M, NC, CD>& solution, const Settings& settings) {
  probeWork(kWorkSolveBegin);
  const SolveStatus status = detail::solveProblem(problem, workspace, solution, settings);
  solution.work = workspace.meter.used;
  solution.work_exhausted = workspace.meter.refused;
  probeWork(kWorkSolveReturn);
  return status;
}

}  // namespace lwr::qp
