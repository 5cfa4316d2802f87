// Working-set bookkeeping of the QP solver: the ids and multipliers of the active
// constraints kept in step with the factor columns, and the warm-start rebuild of a
// working set from a list of ids (solver.hpp, method part 3).
#pragma once

#include <Eigen/Core>

#include "lwr/qp/constraints.hpp"
#include "lwr/qp/factorization.hpp"
#include "lwr/qp/workspace.hpp"

namespace lwr::qp::detail {

// Appends id with multiplier u after its column was added to the factor.
template <int N>
void appendActive(ActiveSet<N>& set, int id, double u) {
  set.active[set.size] = id;
  set.u[set.size] = u;
  set.size += 1;
}

// Drops working-set entry l: its factor column and its id / multiplier.
template <int N>
void dropActive(FactorState<N>& f, ActiveSet<N>& set, int l) {
  for (int k = l; k < set.size - 1; ++k) {
    set.active[k] = set.active[k + 1];
    set.u[k] = set.u[k + 1];
  }
  dropColumn<N>(f, set.size, l);
  set.size -= 1;
}

// Whether a constraint of the same kind index (either side) is already active.
template <int N>
bool kindActive(const ActiveSet<N>& set, int id) {
  bool dup = false;
  for (int k = 0; k < set.size; ++k) dup = dup || ((set.active[k] >> 1) == (id >> 1));
  return dup;
}

// Empty working set for the QP (H_k = L L^T, f): J = L^{-T}, x = x0 = -J J^T f.
template <int N, int M, int NC, int CD>
void startUnconstrained(Workspace<N, M, NC, CD>& ws, const Eigen::Matrix<double, N, 1>& f) {
  resetWorkingSetFactor<N>(ws.factor);
  ws.it.x0.noalias() = -(ws.factor.J * (ws.factor.J.transpose() * f));
  ws.it.x = ws.it.x0;
  ws.set.size = 0;
}

// Adds the listed ids that are present, not duplicated and independent of the ones
// before them (multipliers 0 for now).
template <int N, int M, int NC, int CD>
void addListedIds(const Problem<N, M, NC, CD>& p, Workspace<N, M, NC, CD>& ws, const int* ids,
                  int count, double dep_tol) {
  Eigen::Matrix<double, N, 1> n;
  double b = 0.0;
  for (int t = 0; t < count && t < N; ++t) {
    const int id = ids[t];
    if (id < 0 || id >= Workspace<N, M, NC, CD>::kNumIds || !constraintPresent(p, ws.cons, id) ||
        ws.set.size >= N)
      continue;
    if (kindActive<N>(ws.set, id)) continue;
    if (!ws.meter.charge(WorkUnit::kRebuildAdd, ws.set.size)) return;
    constraintNormal(p, ws.cons, id, n, b);
    ws.it.d.noalias() = ws.factor.J.transpose() * n;
    double tail2 = 0.0;
    if (!independentOfWorkingSet<N>(ws.it.d, ws.set.size, dep_tol, tail2)) continue;
    addColumn<N>(ws.factor, ws.it.d, ws.set.size);
    appendActive<N>(ws.set, id, 0.0);
  }
}

// Equality-constrained optimum on the working set: alpha = R^{-T} (b_W - N_W^T x0)
// (forward substitution), x = x0 + J1 alpha, multipliers u = R^{-1} alpha.
template <int N, int M, int NC, int CD>
void equalityOptimum(const Problem<N, M, NC, CD>& p, Workspace<N, M, NC, CD>& ws) {
  Eigen::Matrix<double, N, 1> n;
  double b = 0.0;
  Eigen::Matrix<double, N, 1> alpha = Eigen::Matrix<double, N, 1>::Zero();
  for (int i = 0; i < ws.set.size; ++i) {
    constraintNormal(p, ws.cons, ws.set.active[i], n, b);
    double s = b - n.dot(ws.it.x0);
    for (int k = 0; k < i; ++k) s -= ws.factor.R(k, i) * alpha(k);
    alpha(i) = s / ws.factor.R(i, i);
  }
  ws.it.x = ws.it.x0;
  for (int k = 0; k < ws.set.size; ++k) ws.it.x += alpha(k) * ws.factor.J.col(k);
  ws.it.d = alpha;
  solveUpper<N>(ws.factor, ws.set.size, ws.it.d, ws.it.r);
  for (int k = 0; k < ws.set.size; ++k) ws.set.u[k] = ws.it.r(k);
}

// Index of the most negative multiplier, -1 if all are >= 0.
template <int N>
int mostNegativeMultiplier(const ActiveSet<N>& set) {
  int worst = -1;
  double worst_u = 0.0;
  for (int k = 0; k < set.size; ++k) {
    if (set.u[k] < worst_u) {
      worst_u = set.u[k];
      worst = k;
    }
  }
  return worst;
}

// Working set from a list of ids (warm start): factorise, equality-constrained optimum,
// drop negative multipliers one by one (at most N + 1 passes, each drops one). Leaves a
// dual-feasible start for the dual active-set core. Each listed id and each pass is
// charged (WorkUnit::kRebuildAdd, kRebuildDrop); when the budget runs out before the multipliers
// are all
// >= 0, the working set is emptied instead (x = x0): J = L^-T Q stays a valid factor of
// the empty set for any orthogonal Q, so the start is dual feasible and the meter, now
// closed, stops the solve at its next unit.
template <int N, int M, int NC, int CD>
void buildWorkingSet(const Problem<N, M, NC, CD>& p, Workspace<N, M, NC, CD>& ws, const int* ids,
                     int count, double dep_tol) {
  addListedIds(p, ws, ids, count, dep_tol);
  for (int pass = 0; pass <= N; ++pass) {
    if (ws.set.size > 0 && !ws.meter.charge(WorkUnit::kRebuildDrop, ws.set.size)) {
      ws.set.size = 0;
      ws.it.x = ws.it.x0;
      return;
    }
    equalityOptimum(p, ws);
    const int worst = mostNegativeMultiplier<N>(ws.set);
    if (worst < 0) return;
    dropActive<N>(ws.factor, ws.set, worst);
  }
}

}  // namespace lwr::qp::detail
