// The dual active-set core of the QP solver (Goldfarb & Idnani 1983; solver.hpp, method
// part 1): from a dual-feasible (x, working set), add the most violated constraint by full
// steps, dropping blocking constraints by partial steps, until no constraint is violated.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdint>

#include "lwr/qp/constraints.hpp"
#include "lwr/qp/factorization.hpp"
#include "lwr/qp/problem.hpp"
#include "lwr/qp/tolerances.hpp"
#include "lwr/qp/working_set.hpp"

namespace lwr::qp::detail {

enum class GiResult : std::uint8_t { kOptimal, kInfeasible, kIterationLimit };

// Step directions for adding n: d = J^T n, primal z = J2 d2 (if n is independent of the
// working set), dual r = R^{-1} d1. Returns has_dir; tail2 = ||d2||^2.
template <int N, int M, int NC, int CD>
bool stepDirections(Workspace<N, M, NC, CD>& ws, const Eigen::Matrix<double, N, 1>& n,
                    double dependency_tol, double& tail2) {
  ws.it.d.noalias() = ws.factor.J.transpose() * n;
  const bool has_dir = independentOfWorkingSet<N>(ws.it.d, ws.set.size, dependency_tol, tail2);
  ws.it.z.setZero();
  if (has_dir) {
    for (int k = ws.set.size; k < N; ++k) ws.it.z += ws.it.d(k) * ws.factor.J.col(k);
  }
  solveUpper<N>(ws.factor, ws.set.size, ws.it.d, ws.it.r);
  return has_dir;
}

// Largest dual step t1 = min u_k / r_k over r_k > r_eps and its working-set index l
// (t1 = inf, l = -1: no blocking constraint).
template <int N>
double dualStepLimit(const ActiveSet<N>& set, const Eigen::Matrix<double, N, 1>& r, int& l) {
  double rmax = 0.0;
  for (int k = 0; k < set.size; ++k) rmax = std::fmax(rmax, std::fabs(r(k)));
  const double r_eps = tol::kBlockingRatioRel * std::fmax(1.0, rmax);
  double t1 = kInf;
  l = -1;
  for (int k = 0; k < set.size; ++k) {
    if (r(k) > r_eps) {
      const double ratio = set.u[k] / r(k);
      if (ratio < t1) {
        t1 = ratio;
        l = k;
      }
    }
  }
  return t1;
}

// x += t z (with a direction), u -= t r on the working set.
template <int N, int M, int NC, int CD>
void takeStep(Workspace<N, M, NC, CD>& ws, double t, bool has_dir) {
  if (has_dir) ws.it.x += t * ws.it.z;
  for (int k = 0; k < ws.set.size; ++k) ws.set.u[k] -= t * ws.it.r(k);
}

// Adds constraint id (normal n, bound b) to the working set by full and partial steps.
// Returns kOptimal when added, kInfeasible (Farkas ray y_id = 1, y_active = -r) when no
// step exists, kIterationLimit when iter reaches max_iter or the work budget is spent.
template <int N, int M, int NC, int CD>
GiResult addConstraint(Workspace<N, M, NC, CD>& ws, const Settings& st, int id,
                       const Eigen::Matrix<double, N, 1>& n, double b, int& iter, int max_iter) {
  double u_plus = 0.0;
  for (;;) {  // bounded: iter increases every pass
    if (iter >= max_iter || !ws.meter.charge(WorkUnit::kStep, ws.set.size))
      return GiResult::kIterationLimit;
    ++iter;
    double tail2 = 0.0;
    const bool has_dir = stepDirections(ws, n, st.dependency_tol, tail2);
    int l = -1;
    const double t1 = dualStepLimit<N>(ws.set, ws.it.r, l);
    const double slack = n.dot(ws.it.x) - b;
    const double t2 = has_dir ? -slack / tail2 : kInf;
    if (t1 == kInf && t2 == kInf) return GiResult::kInfeasible;
    if (!has_dir || t1 < t2) {
      // Partial step: drop the blocking constraint l.
      takeStep(ws, t1, has_dir);
      u_plus += t1;
      dropActive<N>(ws.factor, ws.set, l);
      continue;
    }
    // Full step: add id.
    const double t = t2 > 0.0 ? t2 : 0.0;
    ws.it.x += t * ws.it.z;
    for (int k = 0; k < ws.set.size; ++k) ws.set.u[k] -= t * ws.it.r(k);
    u_plus += t;
    addColumn<N>(ws.factor, ws.it.d, ws.set.size);
    appendActive<N>(ws.set, id, u_plus);
    return GiResult::kOptimal;
  }
}

// The Goldfarb-Idnani loop from the current (x, working set). iter counts steps (adds and
// drops) against max_iter; infeasible_id is the constraint that could not be added.
template <int N, int M, int NC, int CD>
GiResult runDualActiveSet(const Problem<N, M, NC, CD>& p, Workspace<N, M, NC, CD>& ws,
                          const Settings& st, int& iter, int max_iter, int& infeasible_id) {
  Eigen::Matrix<double, N, 1> n;
  double b = 0.0;
  while (iter < max_iter) {  // bounded: iter increases in every addConstraint
    const int id = mostViolated(p, ws.cons, ws.it.x, st.feasibility_tol);
    if (id < 0) return GiResult::kOptimal;
    constraintNormal(p, ws.cons, id, n, b);
    const GiResult added = addConstraint(ws, st, id, n, b, iter, max_iter);
    if (added == GiResult::kInfeasible) infeasible_id = id;
    if (added != GiResult::kOptimal) return added;
  }
  return GiResult::kIterationLimit;
}

}  // namespace lwr::qp::detail
