// Cone multiplier search of the QP solver for cones with c = 0 (the energy cones
// ||F x + g|| <= d; solver.hpp, method part 2). ||F x + g||^2 <= d^2 is a convex quadratic
// constraint, and x(nu) = argmin q(x) + sum nu_i (||F_i x + g_i||^2 - d_i^2) over the
// polyhedron is a QP with Hessian H + 2 nu F^T F. The optimum is x(nu*) with nu* >= 0
// complementary to phi_i(nu) = ||F_i x(nu) + g_i|| <= d_i; phi is non-increasing in nu
// (convex duality). One cone in play: Newton on psi_i = 1/phi_i - 1/d_i (nearly linear, as
// in the More-Sorensen trust-region iteration): for a fixed working set dx/dnu_j =
// -J2 J2^T 2 F_j^T w_j, so dpsi_i/dnu_j = 2 (J2^T F_i^T w_i).(J2^T F_j^T w_j) / phi_i^3;
// safeguarded by the bracket [largest nu with phi > d, smallest nu with phi < d]
// (bisection / growth). Several cones: projected Newton ascent on the concave dual.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdint>

#include "lwr/qp/array_extent.hpp"
#include "lwr/qp/cone_rounds.hpp"
#include "lwr/qp/constraints.hpp"
#include "lwr/qp/dual_active_set.hpp"
#include "lwr/qp/factorization.hpp"
#include "lwr/qp/result.hpp"
#include "lwr/qp/tolerances.hpp"
#include "lwr/qp/working_set.hpp"

namespace lwr::qp::detail {

// State of the multiplier search across its rounds.
template <int N, int NC>
struct NuSearch {
  int ids[kExtent<N>] = {};  // start working set of the next evaluation
  int count = 0;
  int iter = 0;  // active-set steps, all rounds
  int max_iter = 0;
  double hscale = 0.0;  // max |H_jj|: the scale of the nu seed
  double lo[kExtent<NC>] = {}, hi[kExtent<NC>] = {}, phi[kExtent<NC>] = {}, ftf[kExtent<NC>] = {},
         psi[kExtent<NC>] = {};
  bool in_play[kExtent<NC>] = {};
  double nu_prev[kExtent<NC>] = {};            // nu of the previous evaluation (-1: none yet)
  Eigen::Matrix<double, N, 1> a[kExtent<NC>];  // F_i^T w_i
  Eigen::Matrix<double, N, 1> v[kExtent<NC>];  // J2^T F_i^T w_i
  bool have_best = false;
  double best_obj = kInf;
  // Projected Newton ascent (several cones): accepted point, step and its length.
  bool multi = false, have_acc = false;
  double D_acc = 0.0, alpha = 1.0;
  double g_acc[kExtent<NC>] = {}, nu_acc[kExtent<NC>] = {}, dir[kExtent<NC>] = {};
  int acc_ids[kExtent<N>] = {};
  int acc_count = 0;
  NuSearch() {
    for (int i = 0; i < NC; ++i) {
      a[i].setZero();
      v[i].setZero();
      nu_prev[i] = -1.0;
    }
  }
  // nu of the order of the Hessian over the cone's curvature: the growth seed.
  double seed(int i) const { return hscale / (2.0 * (ftf[i] > 0.0 ? ftf[i] : 1.0)); }
};

// Small dense solve (NC x NC, partial pivoting) on the rows/columns with use[i]; the
// others are replaced by identity rows. False if singular.
template <int NC>
bool smallSolve(double (&a)[kExtent<NC>][kExtent<NC>], double (&b)[kExtent<NC>],
                const bool (&use)[kExtent<NC>]) {
  for (int i = 0; i < NC; ++i) {
    if (use[i]) continue;
    for (int j = 0; j < NC; ++j) {
      a[i][j] = 0.0;
      a[j][i] = 0.0;
    }
    a[i][i] = 1.0;
    b[i] = 0.0;
  }
  for (int c = 0; c < NC; ++c) {
    int piv = c;
    for (int r = c + 1; r < NC; ++r) {
      if (std::fabs(a[r][c]) > std::fabs(a[piv][c])) piv = r;
    }
    if (!(std::fabs(a[piv][c]) > tol::kSmallSolvePivot)) return false;
    for (int j = 0; j < NC; ++j) {
      const double t = a[c][j];
      a[c][j] = a[piv][j];
      a[piv][j] = t;
    }
    const double t = b[c];
    b[c] = b[piv];
    b[piv] = t;
    for (int r = c + 1; r < NC; ++r) {
      const double m = a[r][c] / a[c][c];
      for (int j = c; j < NC; ++j) a[r][j] -= m * a[c][j];
      b[r] -= m * b[c];
    }
  }
  for (int c = NC - 1; c >= 0; --c) {
    double s = b[c];
    for (int j = c + 1; j < NC; ++j) s -= a[c][j] * b[j];
    b[c] = s / a[c][c];
  }
  return true;
}

// H_nu = H + sum 2 nu_i F_i^T F_i, f_nu = f + sum 2 nu_i F_i^T g_i (F^T F and F^T g from
// startNuSearch: O(N^2) a round instead of the O(CD N^2) products).
template <int N, int M, int NC, int CD>
void buildNuHessian(const Problem<N, M, NC, CD>& p, Workspace<N, M, NC, CD>& ws) {
  ws.cone.Hk = 0.5 * (p.H + p.H.transpose());
  ws.cone.fk = p.f;
  for (int i = 0; i < NC; ++i) {
    if (!p.cones[i].enabled || ws.cons.apex[i] || !(ws.cone.nu[i] > 0.0)) continue;
    ws.cone.Hk.noalias() += (2.0 * ws.cone.nu[i]) * ws.cone.FtF[i];
    ws.cone.fk.noalias() += (2.0 * ws.cone.nu[i]) * ws.cone.Ftg[i];
  }
}

// Solves the QP at the current nu (working set rebuilt from ids); leaves x(nu) in ws.x.
// chol_ok = false: H_nu is not numerically positive definite. kIterationLimit with ws.x
// unchanged when the work budget cannot pay for the evaluation (WorkUnit::kEvaluation).
template <int N, int M, int NC, int CD>
GiResult evaluateNu(const Problem<N, M, NC, CD>& p, Workspace<N, M, NC, CD>& ws, const Settings& st,
                    NuSearch<N, NC>& s, int& bad_id, bool& chol_ok) {
  chol_ok = true;
  if (!ws.meter.charge(WorkUnit::kEvaluation)) return GiResult::kIterationLimit;
  buildNuHessian(p, ws);
  chol_ok = factorHessian<N>(ws.cone.Hk, ws.factor);
  if (!chol_ok) return GiResult::kIterationLimit;
  startUnconstrained(ws, ws.cone.fk);
  buildWorkingSet(p, ws, s.ids, s.count, st.dependency_tol);
  return runDualActiveSet(p, ws, st, s.iter, s.max_iter, bad_id);
}

template <int N, int M, int NC, int CD>
void setNuMultipliers(const Problem<N, M, NC, CD>& p, const Workspace<N, M, NC, CD>& ws,
                      Solution<N, M, NC, CD>& sol) {
  for (int i = 0; i < NC; ++i) {
    if (!p.cones[i].enabled || ws.cons.apex[i]) continue;
    const Eigen::Matrix<double, CD, 1> w = p.cones[i].F * sol.x + p.cones[i].g;
    sol.z_cones[i] = (2.0 * ws.cone.nu[i]) * w;
    sol.y_cones[i] = sol.z_cones[i].norm();
  }
}

// nu = 0 and the supporting half-spaces at ws.x of the cones with phi > d (valid for the
// cones: an infeasible polyhedron with them proves the cone problem infeasible).
template <int N, int M, int NC, int CD>
void halfSpacesAtPoint(const Problem<N, M, NC, CD>& p, Workspace<N, M, NC, CD>& ws,
                       const double* phi) {
  ws.cone.xk = ws.it.x;
  for (int i = 0; i < NC; ++i) {
    ws.cone.nu[i] = 0.0;
    if (p.cones[i].enabled && !ws.cons.apex[i] && phi[i] > p.cones[i].d) {
      ws.cons.cut_on[i] = true;
      setCut(p, ws, i);
    }
  }
}

// phi stays above d for huge nu: the cones and the polyhedron (almost surely) do not
// intersect. If the polyhedron with the half-spaces at the last x(nu) is infeasible the
// dual method returns a Farkas certificate; otherwise kIterationLimit with the best
// feasible point seen (if any).
template <int N, int M, int NC, int CD>
SolveStatus capTest(const Problem<N, M, NC, CD>& p, Workspace<N, M, NC, CD>& ws,
                    Solution<N, M, NC, CD>& sol, const Settings& st, NuSearch<N, NC>& s,
                    int outer) {
  const Eigen::Matrix<double, N, 1> x_last = ws.it.x;
  halfSpacesAtPoint(p, ws, s.phi);
  int bad_id = -1;
  bool chol_ok = true;
  const GiResult g2 = evaluateNu(p, ws, st, s, bad_id, chol_ok);
  if (!chol_ok) return invalid(p, ws, sol);
  if (g2 == GiResult::kInfeasible) return infeasible(p, ws, sol, bad_id, s.iter, outer);
  ws.it.x = s.have_best ? ws.cone.best_x : x_last;
  return finish(p, ws, sol, SolveStatus::kIterationLimit, s.iter, outer, st);
}

// The half-space certificate test without giving up: true (working set left holding the
// certificate, the id that could not be added in bad_id) if the polyhedron with the
// half-spaces at ws.x is infeasible. Otherwise restores nu / x and returns false.
template <int N, int M, int NC, int CD>
bool certificateProbe(const Problem<N, M, NC, CD>& p, Workspace<N, M, NC, CD>& ws,
                      const Settings& st, NuSearch<N, NC>& s, int& bad_id) {
  double nu_save[kExtent<NC>];
  const Eigen::Matrix<double, N, 1> x_save = ws.it.x;
  for (int i = 0; i < NC; ++i) nu_save[i] = ws.cone.nu[i];
  halfSpacesAtPoint(p, ws, s.phi);
  bool chol_ok = true;
  const GiResult g = evaluateNu(p, ws, st, s, bad_id, chol_ok);
  if (chol_ok && g == GiResult::kInfeasible) return true;
  for (int i = 0; i < NC; ++i) {
    ws.cone.nu[i] = nu_save[i];
    ws.cons.cut_on[i] = false;
  }
  ws.it.x = x_save;
  return false;
}

// Start of the search: nu = 0 or the previous solve's nu, open brackets, F^T F scales.
template <int N, int M, int NC, int CD>
void startNuSearch(const Problem<N, M, NC, CD>& p, Workspace<N, M, NC, CD>& ws, bool warm,
                   NuSearch<N, NC>& s) {
  for (int j = 0; j < N; ++j) s.hscale = std::fmax(s.hscale, std::fabs(p.H(j, j)));
  for (int i = 0; i < NC; ++i) {
    ws.cone.nu[i] = 0.0;
    s.lo[i] = -1.0;
    s.hi[i] = kInf;
    ws.cone.FtF[i].setZero();
    ws.cone.Ftg[i].setZero();
    if (!p.cones[i].enabled || ws.cons.apex[i]) continue;
    ws.cone.FtF[i].noalias() = p.cones[i].F.transpose() * p.cones[i].F;
    ws.cone.Ftg[i].noalias() = p.cones[i].F.transpose() * p.cones[i].g;
    s.ftf[i] = ws.cone.FtF[i].cwiseAbs().maxCoeff();
    if (warm && ws.warm.nu[i] > 0.0 && std::isfinite(ws.warm.nu[i])) ws.cone.nu[i] = ws.warm.nu[i];
  }
}

// Whether nu_i moved by at most tol::kNuStallRel of itself since the previous evaluation:
// the search has resolved nu_i as far as the arithmetic lets x(nu) respond to it.
template <int N, int NC>
bool nuStalled(const NuSearch<N, NC>& s, int i, double nu) {
  return s.nu_prev[i] >= 0.0 && std::fabs(nu - s.nu_prev[i]) <= tol::kNuStallRel * nu;
}

// phi, F^T w, bracket, psi and in_play of every cone at x(nu); converged: the cone KKT
// conditions hold (phi <= d, complementarity); feasible: every cone within tolerance.
// Converged also when, with an ill-conditioned H_nu, the gap phi - d stays above the tight
// kConeGapRel target only by rounding: every cone within feasibility_tol, complementarity
// within its tolerance, and every positive nu stalled (the KKT conditions hold to the
// Settings tolerances; nu cannot be refined further).
template <int N, int M, int NC, int CD>
void assessCones(const Problem<N, M, NC, CD>& p, const Workspace<N, M, NC, CD>& ws,
                 const Settings& st, NuSearch<N, NC>& s, bool& converged, bool& feasible) {
  converged = true;
  feasible = true;
  bool comp_ok = true;
  bool stalled = true;
  const double comp_tol =
      tol::kComplementarityRel * std::fmax(1.0, std::fabs(objectiveValue(p, ws.it.x)));
  for (int i = 0; i < NC; ++i) {
    s.psi[i] = 0.0;
    s.in_play[i] = false;
    if (!p.cones[i].enabled || ws.cons.apex[i]) continue;
    const auto& cn = p.cones[i];
    const double nu = ws.cone.nu[i];
    const Eigen::Matrix<double, CD, 1> w = cn.F * ws.it.x + cn.g;
    const double phi = w.norm();
    s.phi[i] = phi;
    s.a[i].noalias() = cn.F.transpose() * w;
    const double gnorm = phi > 0.0 ? s.a[i].norm() / phi : 0.0;  // ||F^T u||
    const double scale = gnorm > tol::kConeGradientFloor ? gnorm : 1.0;
    const double eps =
        std::fmax(tol::kConeGapRel * cn.d, tol::kConeGapFeasRel * st.feasibility_tol * scale);
    if ((phi - cn.d) / scale > st.feasibility_tol) feasible = false;
    if (phi > cn.d) s.lo[i] = std::fmax(s.lo[i], nu);
    if (phi < cn.d) s.hi[i] = std::fmin(s.hi[i], nu);
    if (phi - cn.d > eps || (nu > 0.0 && cn.d - phi > eps)) converged = false;
    // complementarity of the cone pair: y (d - ||w||) with y = 2 nu ||w||
    if (nu > 0.0 && 2.0 * nu * phi * std::fabs(cn.d - phi) > comp_tol) comp_ok = false;
    if (nu > 0.0 && !nuStalled(s, i, nu)) stalled = false;
    s.in_play[i] = nu > 0.0 || phi - cn.d > eps;
    s.psi[i] = (phi > 0.0 ? 1.0 / phi : kInf) - 1.0 / cn.d;
  }
  converged = comp_ok && (converged || (feasible && stalled));
}

// v_i = J2^T F_i^T w_i (the part of the cone gradient the working set leaves free).
template <int N, int M, int NC, int CD>
void freeGradient(const Workspace<N, M, NC, CD>& ws, NuSearch<N, NC>& s, int i) {
  for (int k = ws.set.size; k < N; ++k) s.v[i](k) = ws.factor.J.col(k).dot(s.a[i]);
}

// Newton system on psi over the cones in play: jac = dpsi/dnu, rhs = -psi.
template <int N, int M, int NC, int CD>
void psiNewtonSystem(const Workspace<N, M, NC, CD>& ws, NuSearch<N, NC>& s,
                     double (&jac)[kExtent<NC>][kExtent<NC>], double (&rhs)[kExtent<NC>]) {
  for (int i = 0; i < NC; ++i) {
    s.v[i].setZero();
    rhs[i] = 0.0;
    for (int j = 0; j < NC; ++j) jac[i][j] = 0.0;
    if (s.in_play[i]) freeGradient(ws, s, i);
  }
  for (int i = 0; i < NC; ++i) {
    if (!s.in_play[i]) continue;
    rhs[i] = -s.psi[i];
    const double p3 = s.phi[i] * s.phi[i] * s.phi[i];
    for (int j = 0; j < NC; ++j) {
      if (s.in_play[j]) jac[i][j] = 2.0 * s.v[i].dot(s.v[j]) / p3;
    }
  }
}

// Dual function D(nu) = q(x(nu)) + sum nu_i (phi_i^2 - d_i^2) at the current nu.
template <int N, int M, int NC, int CD>
double dualValue(const Problem<N, M, NC, CD>& p, const Workspace<N, M, NC, CD>& ws,
                 const NuSearch<N, NC>& s) {
  double Dv = objectiveValue(p, ws.it.x);
  for (int i = 0; i < NC; ++i) {
    if (p.cones[i].enabled && !ws.cons.apex[i])
      Dv += ws.cone.nu[i] * (s.phi[i] * s.phi[i] - p.cones[i].d * p.cones[i].d);
  }
  return Dv;
}

// Armijo test of the last ascent step; true: rejected, nu halved back towards nu_acc and
// the accepted working set restored (the caller evaluates again).
template <int N, int NC>
bool backtrack(double Dv, NuSearch<N, NC>& s, double (&nu)[kExtent<NC>]) {
  if (!s.have_acc) return false;
  double gd = 0.0;
  for (int i = 0; i < NC; ++i) gd += s.g_acc[i] * (nu[i] - s.nu_acc[i]);
  if (!(Dv < s.D_acc + tol::kArmijo * gd - tol::kArmijoRoundingRel * std::fabs(s.D_acc) &&
        s.alpha > tol::kMinBacktrackStep))
    return false;
  s.alpha *= 0.5;
  for (int i = 0; i < NC; ++i) nu[i] = std::fmax(0.0, s.nu_acc[i] + s.alpha * s.dir[i]);
  s.count = s.acc_count;
  for (int k = 0; k < s.count; ++k) s.ids[k] = s.acc_ids[k];
  return true;
}

// Accepts the current point of the ascent and computes the projected Newton direction on
// D (gradient phi^2 - d^2, Hessian -4 V^T V for the fixed working set); a singular system
// (a cone pinned by the working set) falls back to a scaled gradient step.
template <int N, int M, int NC, int CD>
void ascentDirection(const Problem<N, M, NC, CD>& p, const Workspace<N, M, NC, CD>& ws, double Dv,
                     NuSearch<N, NC>& s) {
  s.have_acc = true;
  s.D_acc = Dv;
  s.acc_count = s.count;
  for (int k = 0; k < s.count; ++k) s.acc_ids[k] = s.ids[k];
  bool free_set[kExtent<NC>];
  for (int i = 0; i < NC; ++i) {
    s.nu_acc[i] = ws.cone.nu[i];
    s.g_acc[i] = 0.0;
    free_set[i] = false;
    s.dir[i] = 0.0;
    if (!p.cones[i].enabled || ws.cons.apex[i]) continue;
    s.g_acc[i] = s.phi[i] * s.phi[i] - p.cones[i].d * p.cones[i].d;
    free_set[i] = ws.cone.nu[i] > 0.0 || s.g_acc[i] > 0.0;
    if (free_set[i] && !s.in_play[i]) freeGradient(ws, s, i);
  }
  double hm[kExtent<NC>][kExtent<NC>];
  for (int i = 0; i < NC; ++i) {
    s.dir[i] = free_set[i] ? s.g_acc[i] : 0.0;
    for (int j = 0; j < NC; ++j)
      hm[i][j] = (free_set[i] && free_set[j]) ? 4.0 * s.v[i].dot(s.v[j]) : 0.0;
  }
  if (smallSolve<NC>(hm, s.dir, free_set)) return;
  for (int i = 0; i < NC; ++i) {
    const double sc = s.hscale / (2.0 * (s.ftf[i] > 0.0 ? s.ftf[i] : 1.0));
    s.dir[i] = free_set[i] ? s.g_acc[i] * sc /
                                 std::fmax(p.cones[i].d * p.cones[i].d, tol::kConeRadiusSqFloor)
                           : 0.0;
  }
}

// Full ascent step, limited to growth tol::kNuGrowthPerRound a round; true if some nu
// is past the cap (the caller runs the certificate test).
template <int N, int M, int NC, int CD>
bool ascentStep(Workspace<N, M, NC, CD>& ws, NuSearch<N, NC>& s) {
  s.alpha = 1.0;
  bool cap = false;
  double shrink = 1.0;
  for (int i = 0; i < NC; ++i) {
    const double nu_lim = tol::kNuGrowthPerRound * std::fmax(s.nu_acc[i], s.seed(i));
    if (!std::isfinite(s.dir[i])) s.dir[i] = nu_lim - s.nu_acc[i];
    if (s.nu_acc[i] + s.dir[i] > nu_lim)
      shrink = std::fmin(shrink, (nu_lim - s.nu_acc[i]) / s.dir[i]);
    cap = cap || s.nu_acc[i] > tol::kNuCapRel * s.seed(i);
  }
  for (int i = 0; i < NC; ++i) {
    s.dir[i] *= shrink;
    ws.cone.nu[i] = std::fmax(0.0, s.nu_acc[i] + s.dir[i]);
  }
  return cap;
}

// Next nu of a cone in play of the one-cone search: the Newton proposal if it lies in
// the bracket, else bisection (bracket closed) or growth (no upper end yet).
template <int N, int NC>
double safeguardedNu(NuSearch<N, NC>& s, int i, double nu, double prop, bool bracketed) {
  if (!bracketed) {
    s.lo[i] = -1.0;
    s.hi[i] = kInf;
    if (std::isfinite(prop) && prop < 0.0) prop = 0.0;
  }
  if (prop < 0.0 && s.lo[i] < 0.0) prop = 0.0;
  const bool inside =
      std::isfinite(prop) && prop > (s.lo[i] >= 0.0 ? s.lo[i] : -1.0) && prop < s.hi[i];
  if (inside) return prop;
  if (s.hi[i] < kInf) return s.lo[i] >= 0.0 ? 0.5 * (s.lo[i] + s.hi[i]) : 0.0;
  return std::fmax(tol::kNuExpansion * nu, s.seed(i));
}

// Safeguarded Newton update of nu on psi; true if some nu is past the cap.
template <int N, int M, int NC, int CD>
bool newtonUpdate(const Problem<N, M, NC, CD>& p, Workspace<N, M, NC, CD>& ws, NuSearch<N, NC>& s,
                  double (&jac)[kExtent<NC>][kExtent<NC>], double (&rhs)[kExtent<NC>], int n_play) {
  const bool newton_ok = smallSolve<NC>(jac, rhs, s.in_play);
  const bool bracketed = n_play == 1;
  bool capped = false;
  for (int i = 0; i < NC; ++i) {
    if (!p.cones[i].enabled || ws.cons.apex[i]) continue;
    if (!s.in_play[i]) {
      ws.cone.nu[i] = 0.0;
      continue;
    }
    const double nu = ws.cone.nu[i];
    const double prop = safeguardedNu(s, i, nu, newton_ok ? nu + rhs[i] : -kInf, bracketed);
    if (prop > tol::kNuCapRel * s.seed(i)) capped = true;
    ws.cone.nu[i] = prop;
  }
  return capped;
}

// What a round of the search decided.
enum class NuAction : std::uint8_t { kNext, kCapTest, kProbeInfeasible };

// One multi-cone round (projected Newton ascent with Armijo backtracking).
template <int N, int M, int NC, int CD>
NuAction ascentRound(const Problem<N, M, NC, CD>& p, Workspace<N, M, NC, CD>& ws,
                     const Settings& st, NuSearch<N, NC>& s, int outer, int& bad_id) {
  const double Dv = dualValue(p, ws, s);
  if (backtrack<N, NC>(Dv, s, ws.cone.nu)) return NuAction::kNext;
  ascentDirection(p, ws, Dv, s);
  if (ascentStep(ws, s)) return NuAction::kCapTest;
  // Large multipliers: try the half-space certificate every kProbePeriod rounds (jointly
  // infeasible cones), continue the search if it does not prove infeasibility.
  bool large = false;
  for (int i = 0; i < NC; ++i) large = large || s.nu_acc[i] > tol::kNuLargeRel * s.seed(i);
  if (large && outer % tol::kProbePeriod == 0 && certificateProbe(p, ws, st, s, bad_id))
    return NuAction::kProbeInfeasible;
  return NuAction::kNext;
}

// After x(nu) of a round: assess, keep the best feasible point, and choose the next nu.
// Returns true with status set when the search ends in this round.
template <int N, int M, int NC, int CD>
bool searchRound(const Problem<N, M, NC, CD>& p, Workspace<N, M, NC, CD>& ws,
                 Solution<N, M, NC, CD>& sol, const Settings& st, NuSearch<N, NC>& s, int outer,
                 SolveStatus& status) {
  bool converged = true;
  bool feasible = true;
  assessCones(p, ws, st, s, converged, feasible);
  if (feasible) {
    const double obj = objectiveValue(p, ws.it.x);
    if (obj < s.best_obj) {
      s.best_obj = obj;
      ws.cone.best_x = ws.it.x;
      s.have_best = true;
    }
  }
  if (converged) {
    status = finish(p, ws, sol, SolveStatus::kOptimal, s.iter, outer, st);
    setNuMultipliers(p, ws, sol);
    for (int i = 0; i < NC; ++i) ws.warm.nu[i] = ws.cone.nu[i];
    return true;
  }
  for (int i = 0; i < NC; ++i) s.nu_prev[i] = ws.cone.nu[i];
  double jac[kExtent<NC>][kExtent<NC>];
  double rhs[kExtent<NC>];
  psiNewtonSystem(ws, s, jac, rhs);
  // The bracket is a valid safeguard only for one cone in play (phi_i depends on all nu).
  int n_play = 0;
  for (int i = 0; i < NC; ++i) n_play += s.in_play[i] ? 1 : 0;
  if (n_play >= 2) s.multi = true;
  NuAction action = NuAction::kNext;
  int bad_id = -1;
  if (s.multi) {
    action = ascentRound(p, ws, st, s, outer, bad_id);
  } else if (newtonUpdate(p, ws, s, jac, rhs, n_play)) {
    action = NuAction::kCapTest;
  }
  if (action == NuAction::kNext) return false;
  status = action == NuAction::kCapTest ? capTest(p, ws, sol, st, s, outer)
                                        : infeasible(p, ws, sol, bad_id, s.iter, outer);
  return true;
}

// The multiplier search: at most Workspace::kMaxMultiplierRounds evaluations of x(nu),
// plus one for the certificate test when they are exhausted (a multi-cone search adds a
// probe every tol::kProbePeriod rounds once nu is large).
template <int N, int M, int NC, int CD>
SolveStatus solveNu(const Problem<N, M, NC, CD>& p, Workspace<N, M, NC, CD>& ws,
                    Solution<N, M, NC, CD>& sol, const Settings& st, int max_iter, const int* ids,
                    int count, bool warm) {
  constexpr int kBound = Workspace<N, M, NC, CD>::kMaxMultiplierRounds;
  const int kMaxRounds = st.max_multiplier_rounds > 0 && st.max_multiplier_rounds < kBound
                             ? st.max_multiplier_rounds
                             : kBound;
  NuSearch<N, NC> s;
  s.max_iter = max_iter;
  s.count = count;
  for (int k = 0; k < count; ++k) s.ids[k] = ids[k];
  startNuSearch(p, ws, warm, s);
  for (int outer = 1; outer <= kMaxRounds; ++outer) {
    int bad_id = -1;
    bool chol_ok = true;
    const GiResult gr = evaluateNu(p, ws, st, s, bad_id, chol_ok);
    if (!chol_ok) {
      bool any_nu = false;
      for (int i = 0; i < NC; ++i) any_nu = any_nu || ws.cone.nu[i] > 0.0;
      if (!any_nu) return invalid(p, ws, sol);  // H itself is not positive definite
      // H + 2 nu F^T F lost numerical definiteness: nu is huge, the cones are (almost
      // surely) out of reach. Certificate test at the last point.
      return capTest(p, ws, sol, st, s, outer);
    }
    if (gr == GiResult::kInfeasible) return infeasible(p, ws, sol, bad_id, s.iter, outer);
    if (gr == GiResult::kIterationLimit || !ws.meter.charge(WorkUnit::kAssessment)) {
      if (s.have_best) ws.it.x = ws.cone.best_x;
      return finish(p, ws, sol, SolveStatus::kIterationLimit, s.iter, outer, st);
    }
    s.count = ws.set.size;
    for (int k = 0; k < s.count; ++k) s.ids[k] = ws.set.active[k];
    SolveStatus status = SolveStatus::kIterationLimit;
    if (searchRound(p, ws, sol, st, s, outer, status)) return status;
  }
  // Rounds exhausted: try the half-space certificate at the last point (infeasible
  // problems end here when nu grows slowly), else kIterationLimit with the best point.
  return capTest(p, ws, sol, st, s, kMaxRounds);
}

}  // namespace lwr::qp::detail
