// Cone outer loop of the QP solver for cones with c != 0 (solver.hpp, method part 2):
// sequential QP rounds, each linearising every cone at x_k by its supporting half-space
// and adding the cone curvature mu_i grad^2 h_i(x_k) to the Hessian.
#pragma once

#include <Eigen/Core>
#include <cmath>

#include "lwr/math/finite.hpp"
#include "lwr/qp/constraints.hpp"
#include "lwr/qp/dual_active_set.hpp"
#include "lwr/qp/factorization.hpp"
#include "lwr/qp/result.hpp"
#include "lwr/qp/tolerances.hpp"
#include "lwr/qp/working_set.hpp"

namespace lwr::qp::detail {

// Supporting half-space of cone i at ws.xk: (c - F^T u)^T x >= u^T g - d, valid for the
// whole cone by Cauchy-Schwarz. A zero normal switches the half-space off.
template <int N, int M, int NC, int CD>
void setCut(const Problem<N, M, NC, CD>& p, Workspace<N, M, NC, CD>& ws, int i) {
  const auto& cn = p.cones[i];
  const Eigen::Matrix<double, CD, 1> w = cn.F * ws.cone.xk + cn.g;
  const double nw = w.norm();
  Eigen::Matrix<double, CD, 1> uu = Eigen::Matrix<double, CD, 1>::Zero();
  if (nw > 0.0) uu = w / nw;
  ws.cons.cut_n[i].noalias() = cn.c - cn.F.transpose() * uu;
  ws.cons.cut_b[i] = uu.dot(cn.g) - cn.d;
  ws.cons.cut_norm[i] = ws.cons.cut_n[i].norm();
  if (!(ws.cons.cut_norm[i] > 0.0)) ws.cons.cut_on[i] = false;
}

// Curvature of cone i at x_k scaled by its multiplier: mu F^T (I - u u^T) F / radius.
// False (no term) at the apex or if the term is not finite.
template <int N, int M, int NC, int CD>
bool coneCurvature(const Problem<N, M, NC, CD>& p, const Workspace<N, M, NC, CD>& ws, int i,
                   Eigen::Matrix<double, N, N>& Hc) {
  const auto& cn = p.cones[i];
  const Eigen::Matrix<double, CD, 1> w = cn.F * ws.cone.xk + cn.g;
  const double nw = w.norm();
  if (!(nw > tol::kApexNormAbs)) return false;
  const Eigen::Matrix<double, CD, 1> uu = w / nw;
  Eigen::Matrix<double, CD, N> PF = cn.F;
  const Eigen::Matrix<double, 1, N> uF = uu.transpose() * cn.F;
  PF.noalias() -= uu * uF;
  // Curvature radius: the cone surface at the optimum has ||w|| = c^T x + d, which is
  // smaller than ||w(x_k)|| while x_k is outside the cone; using it keeps the model from
  // underestimating the curvature far from the optimum (same limit at x*).
  const double rad = cn.c.dot(ws.cone.xk) + cn.d;
  const double s = ws.cone.mu[i] / ((rad > tol::kCurvatureRadiusRel * nw && rad < nw) ? rad : nw);
  Hc = s * (PF.transpose() * PF);
  return lwr::allFinite(Hc);
}

// H_k = H + sum mu_i grad^2 h_i(x_k), f_k = f - (sum mu_i grad^2 h_i(x_k)) x_k.
// Returns whether any curvature was added.
template <int N, int M, int NC, int CD>
bool buildCurvedHessian(const Problem<N, M, NC, CD>& p, Workspace<N, M, NC, CD>& ws) {
  ws.cone.Hk = 0.5 * (p.H + p.H.transpose());
  ws.cone.fk = p.f;
  bool curved = false;
  for (int i = 0; i < NC; ++i) {
    if (!p.cones[i].enabled || !ws.cons.cut_on[i] || !(ws.cone.mu[i] > 0.0)) continue;
    Eigen::Matrix<double, N, N> Hc;
    if (!coneCurvature(p, ws, i, Hc)) continue;
    ws.cone.Hk += Hc;
    ws.cone.fk.noalias() -= Hc * ws.cone.xk;
    curved = true;
  }
  return curved;
}

// Warm start of the rounds: linearise at the previous solution with its multipliers.
template <int N, int M, int NC, int CD>
void startConeRounds(const Problem<N, M, NC, CD>& p, Workspace<N, M, NC, CD>& ws, bool warm) {
  for (int i = 0; i < NC; ++i) ws.warm.nu[i] = 0.0;
  if (!warm) return;
  ws.cone.xk = ws.warm.x;
  for (int i = 0; i < NC; ++i) {
    if (p.cones[i].enabled && !ws.cons.apex[i] && ws.warm.cut[i]) {
      ws.cons.cut_on[i] = true;
      ws.cone.mu[i] = ws.warm.mu[i];
    }
  }
}

// The QP of one round: half-spaces at x_k, curved Hessian, and, unless the factor of the
// plain H with no half-space in the working set is still valid (the first round continued
// in place), refactorisation and the working set rebuilt from ids. False: kInvalidInput.
template <int N, int M, int NC, int CD>
bool setUpRound(const Problem<N, M, NC, CD>& p, Workspace<N, M, NC, CD>& ws, const Settings& st,
                const int* ids, int count, bool first_round, bool& factor_plain) {
  using L = IdLayout<N, M, NC, CD>;
  for (int i = 0; i < NC; ++i) {
    if (ws.cons.cut_on[i]) setCut(p, ws, i);
  }
  bool cut_in_ws = false;
  for (int k = 0; k < ws.set.size; ++k) cut_in_ws = cut_in_ws || L::isCut(ws.set.active[k]);
  const bool curved = buildCurvedHessian(p, ws);
  if (factor_plain && !curved && !cut_in_ws) return true;
  if (!factorHessian<N>(ws.cone.Hk, ws.factor)) {
    if (first_round || !curved) return false;
    // Curvature made the factorisation fail numerically: drop it.
    for (int i = 0; i < NC; ++i) ws.cone.mu[i] = 0.0;
    (void)buildCurvedHessian(p, ws);
    if (!factorHessian<N>(ws.cone.Hk, ws.factor)) return false;
  }
  startUnconstrained(ws, ws.cone.fk);
  buildWorkingSet(p, ws, ids, count, st.dependency_tol);
  factor_plain = !curved;
  return true;
}

// Conic KKT test at the new point: no cone violated or in use, or cone violation within
// feasibility_tol and stationarity (exact cone gradients) within stationarity_tol or the
// linearisation point no longer moving.
template <int N, int M, int NC, int CD>
bool conicKktHolds(const Problem<N, M, NC, CD>& p, const Workspace<N, M, NC, CD>& ws,
                   const Settings& st) {
  bool any_cone = false;
  double cone_viol = 0.0;
  for (int i = 0; i < NC; ++i) {
    if (!p.cones[i].enabled || ws.cons.apex[i]) continue;
    const double v = coneViolation(p, i, ws.it.x, nullptr, nullptr);
    cone_viol = std::fmax(cone_viol, v);
    if (v > st.feasibility_tol || ws.cons.cut_on[i]) any_cone = true;
  }
  if (!any_cone) return true;
  const double step = (ws.it.x - ws.cone.xk).cwiseAbs().maxCoeff();
  const double xs = 1.0 + ws.it.x.cwiseAbs().maxCoeff();
  return cone_viol <= st.feasibility_tol &&
         (stationarity(p, ws) <= st.stationarity_tol || step <= tol::kStepStagnationRel * xs);
}

// Next round: linearise at the new point with the new half-space multipliers, switch on
// the half-space of every violated cone, and keep the working set as the start ids.
template <int N, int M, int NC, int CD>
void nextLinearisation(const Problem<N, M, NC, CD>& p, Workspace<N, M, NC, CD>& ws,
                       const Settings& st, int* ids, int& count) {
  using L = IdLayout<N, M, NC, CD>;
  for (int i = 0; i < NC; ++i) ws.cone.mu[i] = 0.0;
  for (int k = 0; k < ws.set.size; ++k) {
    if (L::isCut(ws.set.active[k])) ws.cone.mu[L::cutCone(ws.set.active[k])] = ws.set.u[k];
  }
  for (int i = 0; i < NC; ++i) {
    if (!p.cones[i].enabled || ws.cons.apex[i]) continue;
    if (coneViolation(p, i, ws.it.x, nullptr, nullptr) > st.feasibility_tol)
      ws.cons.cut_on[i] = true;
  }
  ws.cone.xk = ws.it.x;
  count = ws.set.size;
  for (int k = 0; k < count; ++k) ids[k] = ws.set.active[k];
}

// Multipliers of apex cone i from the working set: y of its half-space c^T x + d >= 0 and
// z of its rows F x + g = 0, signed as in addMultiplier (result.hpp); whether (y, z) lies
// in the dual cone ||z|| <= y (the conic KKT condition at the apex).
template <int N, int M, int NC, int CD>
bool apexMultipliersInDualCone(const Workspace<N, M, NC, CD>& ws, int i) {
  using L = IdLayout<N, M, NC, CD>;
  double y = 0.0;
  Eigen::Matrix<double, CD, 1> z = Eigen::Matrix<double, CD, 1>::Zero();
  for (int k = 0; k < ws.set.size; ++k) {
    const int id = ws.set.active[k];
    const int q = (id >> 1) - L::kCutEnd;
    if (L::isCut(id) && L::cutCone(id) == i) y += ws.set.u[k];
    if (q >= 0 && q / CD == i) z(q % CD) -= ((id & 1) ? -1.0 : 1.0) * ws.set.u[k];
  }
  return z.norm() - y <= tol::kApexDualConeRel * std::fmax(1.0, y);
}

// Apex test of cone i (c != 0): its optimum may be the apex F x + g = 0, where the cone is
// not smooth and the rounds converge slowly (linearly at best). Solves the QP with the
// apex rows and the half-space c^T x + d >= 0 in place of the cone (plain H, the other
// cones at their half-spaces of x_k, start ids = the last working set). True: ws holds a
// point that meets the conic KKT conditions exactly (multipliers in the dual cone, the
// other cones by conicKktHolds). False: cone i is back to its half-space; the caller
// rebuilds the round (the iteration count keeps the steps spent here).
template <int N, int M, int NC, int CD>
bool apexSolves(const Problem<N, M, NC, CD>& p, Workspace<N, M, NC, CD>& ws, const Settings& st,
                int i, const int* ids, int count, int& iter, int max_iter) {
  const auto& cn = p.cones[i];
  if (!ws.meter.charge(WorkUnit::kEvaluation)) return false;
  ws.cons.apex[i] = true;
  for (int k = 0; k < CD; ++k) ws.cons.apex_norm[i](k) = cn.F.row(k).norm();
  ws.cons.cut_on[i] = true;
  ws.cons.cut_n[i] = cn.c;
  ws.cons.cut_b[i] = -cn.d;
  ws.cons.cut_norm[i] = cn.c.norm();
  ws.cone.Hk = 0.5 * (p.H + p.H.transpose());
  bool solved = false;
  if (factorHessian<N>(ws.cone.Hk, ws.factor)) {
    startUnconstrained(ws, p.f);
    buildWorkingSet(p, ws, ids, count, st.dependency_tol);
    int bad_id = -1;
    solved = runDualActiveSet(p, ws, st, iter, max_iter, bad_id) == GiResult::kOptimal &&
             apexMultipliersInDualCone(ws, i) && conicKktHolds(p, ws, st) &&
             stationarity(p, ws) <= st.stationarity_tol;
  }
  if (!solved) ws.cons.apex[i] = false;
  return solved;
}

// Whether some cone with c != 0 solves the problem at its apex (apexSolves, one try each).
template <int N, int M, int NC, int CD>
bool someApexSolves(const Problem<N, M, NC, CD>& p, Workspace<N, M, NC, CD>& ws, const Settings& st,
                    const int* ids, int count, int& iter, int max_iter) {
  for (int i = 0; i < NC; ++i) {
    const auto& cn = p.cones[i];
    if (!cn.enabled || ws.cons.apex[i] || !ws.cons.cut_on[i] || !(cn.c.cwiseAbs().maxCoeff() > 0.0))
      continue;
    if (apexSolves(p, ws, st, i, ids, count, iter, max_iter)) return true;
  }
  return false;
}

// SQP rounds (at most Workspace::kMaxOuterIterations) from the start ids.
template <int N, int M, int NC, int CD>
SolveStatus solveConeRounds(const Problem<N, M, NC, CD>& p, Workspace<N, M, NC, CD>& ws,
                            Solution<N, M, NC, CD>& sol, const Settings& st, int max_iter, int* ids,
                            int count, bool warm) {
  constexpr int kMaxRounds = Workspace<N, M, NC, CD>::kMaxOuterIterations;
  startConeRounds(p, ws, warm);
  int iter = 0;
  bool factor_plain = false;  // factorisation valid for H (no curvature) and in use
  for (int outer = 1; outer <= kMaxRounds; ++outer) {
    if (!ws.meter.charge(WorkUnit::kEvaluation))
      return finish(p, ws, sol, SolveStatus::kIterationLimit, iter, outer - 1, st);
    if (!setUpRound(p, ws, st, ids, count, outer == 1, factor_plain)) return invalid(p, ws, sol);
    int bad_id = -1;
    const GiResult gr = runDualActiveSet(p, ws, st, iter, max_iter, bad_id);
    if (gr == GiResult::kInfeasible) return infeasible(p, ws, sol, bad_id, iter, outer);
    if (gr == GiResult::kIterationLimit)
      return finish(p, ws, sol, SolveStatus::kIterationLimit, iter, outer, st);
    if (conicKktHolds(p, ws, st)) return finish(p, ws, sol, SolveStatus::kOptimal, iter, outer, st);
    nextLinearisation(p, ws, st, ids, count);
    if (outer == tol::kApexTestRound) {
      if (someApexSolves(p, ws, st, ids, count, iter, max_iter))
        return finish(p, ws, sol, SolveStatus::kOptimal, iter, outer, st);
      factor_plain = false;  // the test used the factor: the next round rebuilds it
    }
  }
  return finish(p, ws, sol, SolveStatus::kIterationLimit, iter, kMaxRounds, st);
}

}  // namespace lwr::qp::detail
