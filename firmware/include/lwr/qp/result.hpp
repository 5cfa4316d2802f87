// Result extraction of the QP solver: the Solution (point, signed multipliers or Farkas
// certificate, objective, violation, status) from the final workspace, and the warm-start
// state kept for the next solve (solver.hpp, "STATUS").
#pragma once

#include <Eigen/Core>
#include <cmath>

#include "lwr/math/finite.hpp"
#include "lwr/qp/array_extent.hpp"
#include "lwr/qp/constraints.hpp"
#include "lwr/qp/problem.hpp"
#include "lwr/qp/workspace.hpp"

namespace lwr::qp::detail {

template <int N, int M, int NC, int CD>
void clipToBox(const Problem<N, M, NC, CD>& p, Eigen::Matrix<double, N, 1>& x) {
  for (int j = 0; j < N; ++j) {
    if (!std::isfinite(x(j))) x(j) = 0.0;
    if (x(j) < p.lb(j)) x(j) = p.lb(j);
    if (x(j) > p.ub(j)) x(j) = p.ub(j);
  }
}

template <int N, int M, int NC, int CD>
double objectiveValue(const Problem<N, M, NC, CD>& p, const Eigen::Matrix<double, N, 1>& x) {
  return 0.5 * x.dot(0.5 * (p.H + p.H.transpose()) * x) + p.f.dot(x);
}

// Direction u_i of every cone in use: for multipliers the exact direction at x (at an
// optimum x_k = x to rounding); for a certificate the half-space actually used (u at x_k).
template <int N, int M, int NC, int CD>
void coneDirections(const Problem<N, M, NC, CD>& p, const Workspace<N, M, NC, CD>& ws,
                    const Eigen::Matrix<double, N, 1>& x, bool certificate,
                    Eigen::Matrix<double, CD, 1> (&uu)[kExtent<NC>]) {
  for (int i = 0; i < NC; ++i) {
    uu[i].setZero();
    // At an apex the half-space is c^T x + d >= 0 (u = 0): F x + g is rounding there.
    if (!(p.cones[i].enabled && ws.cons.cut_on[i]) || ws.cons.apex[i]) continue;
    if (certificate) {
      const Eigen::Matrix<double, CD, 1> w = p.cones[i].F * ws.cone.xk + p.cones[i].g;
      const double nw = w.norm();
      if (nw > 0.0) uu[i] = w / nw;
    } else {
      Eigen::Matrix<double, N, 1> nn;
      (void)coneViolation(p, i, x, &nn, &uu[i]);
    }
  }
}

// Adds multiplier y of constraint id to the signed solution fields (problem.hpp).
template <int N, int M, int NC, int CD>
void addMultiplier(int id, double y, const Eigen::Matrix<double, CD, 1> (&uu)[kExtent<NC>],
                   Solution<N, M, NC, CD>& sol) {
  using L = IdLayout<N, M, NC, CD>;
  const int kind = id >> 1;
  const double sgn = (id & 1) ? -1.0 : 1.0;
  if (kind < L::kBoundEnd) {
    sol.y_bounds(kind) += sgn * y;
  } else if (kind < L::kRowEnd) {
    sol.y_rows(kind - N) += sgn * y;
  } else if (kind < L::kCutEnd) {
    const int i = kind - L::kRowEnd;
    sol.y_cones[i] += y;
    sol.z_cones[i] += y * uu[i];
  } else {
    const int q = kind - L::kCutEnd;
    sol.z_cones[q / CD](q % CD) -= sgn * y;
  }
}

// Multipliers from the working set (signed fields, see problem.hpp). With
// certificate = true, the Farkas ray y_extra = 1, y_active = -r (>= 0 up to rounding),
// normalised to max |y| = 1, instead.
template <int N, int M, int NC, int CD>
void fillMultipliers(const Problem<N, M, NC, CD>& p, const Workspace<N, M, NC, CD>& ws,
                     Solution<N, M, NC, CD>& sol, const Eigen::Matrix<double, N, 1>& x,
                     bool certificate, int extra_id) {
  sol.y_bounds.setZero();
  sol.y_rows.setZero();
  for (int i = 0; i < NC; ++i) {
    sol.y_cones[i] = 0.0;
    sol.z_cones[i].setZero();
  }
  Eigen::Matrix<double, CD, 1> uu[kExtent<NC>];
  coneDirections(p, ws, x, certificate, uu);
  double scale = 1.0;
  if (certificate) {
    double mx = 1.0;
    for (int k = 0; k < ws.set.size; ++k) mx = std::fmax(mx, std::fabs(ws.it.r(k)));
    scale = 1.0 / mx;
  }
  for (int k = 0; k < ws.set.size; ++k) {
    const double y = certificate ? std::fmax(0.0, -ws.it.r(k)) * scale : ws.set.u[k];
    addMultiplier(ws.set.active[k], y, uu, sol);
  }
  if (certificate) addMultiplier(extra_id, scale, uu, sol);
  for (int i = 0; i < NC; ++i) {
    // Zero-energy cone (c = 0, d = 0): any y >= ||z|| is a multiplier; an apex cone with
    // c != 0 keeps the multiplier of its half-space c^T x + d >= 0 (>= ||z||, checked).
    if (p.cones[i].enabled && ws.cons.apex[i] && !ws.cons.cut_on[i])
      sol.y_cones[i] = sol.z_cones[i].norm();
  }
}

// Stationarity residual of the conic KKT at ws.x with the working-set multipliers and the
// exact cone gradients; relative to the size of the terms.
template <int N, int M, int NC, int CD>
double stationarity(const Problem<N, M, NC, CD>& p, const Workspace<N, M, NC, CD>& ws) {
  using L = IdLayout<N, M, NC, CD>;
  Eigen::Matrix<double, N, 1> res = 0.5 * (p.H + p.H.transpose()) * ws.it.x + p.f;
  double scale = 1.0 + p.f.cwiseAbs().maxCoeff() + res.cwiseAbs().maxCoeff();
  Eigen::Matrix<double, N, 1> n;
  double b = 0.0;
  for (int k = 0; k < ws.set.size; ++k) {
    const int id = ws.set.active[k];
    if (L::isCut(id) && !ws.cons.apex[L::cutCone(id)]) {
      (void)coneViolation(p, L::cutCone(id), ws.it.x, &n, nullptr);
    } else {
      constraintNormal(p, ws.cons, id, n, b);
    }
    res -= ws.set.u[k] * n;
    scale = std::fmax(scale, std::fabs(ws.set.u[k]) * n.cwiseAbs().maxCoeff());
  }
  return res.cwiseAbs().maxCoeff() / scale;
}

// Keeps the working set, point and half-space multipliers of a kOptimal solve.
template <int N, int M, int NC, int CD>
void keepWarmStart(Workspace<N, M, NC, CD>& ws, const Eigen::Matrix<double, N, 1>& x) {
  using L = IdLayout<N, M, NC, CD>;
  ws.warm.valid = true;
  ws.warm.count = ws.set.size;
  for (int k = 0; k < ws.set.size; ++k) ws.warm.active[k] = ws.set.active[k];
  ws.warm.x = x;
  for (int i = 0; i < NC; ++i) {
    // An apex optimum is not kept as a half-space: its direction u is rounding.
    ws.warm.cut[i] = ws.cons.cut_on[i] && !ws.cons.apex[i];
    ws.warm.mu[i] = 0.0;
  }
  for (int k = 0; k < ws.set.size; ++k) {
    const int id = ws.set.active[k];
    if (L::isCut(id) && ws.warm.cut[L::cutCone(id)]) ws.warm.mu[L::cutCone(id)] = ws.set.u[k];
  }
}

// kIterationLimit: the last iterate, or the previous (warm) solution if that one
// satisfies the current constraints and the last iterate does not; always finite.
template <int N, int M, int NC, int CD>
void bestKnownPoint(const Problem<N, M, NC, CD>& p, const Workspace<N, M, NC, CD>& ws,
                    const Settings& st, Eigen::Matrix<double, N, 1>& x) {
  const double v_last = lwr::allFinite(x) ? maxViolation(p, ws.cons, x) : kInf;
  if (!(v_last <= st.feasibility_tol) && ws.warm.valid) {
    const double v_warm = maxViolation(p, ws.cons, ws.warm.x);
    if (v_warm <= st.feasibility_tol) x = ws.warm.x;
  }
  if (!lwr::allFinite(x)) clipToBox(p, x);
}

// Solution of a solve that ended with status (kOptimal / kIterationLimit) at ws.x.
template <int N, int M, int NC, int CD>
SolveStatus finish(const Problem<N, M, NC, CD>& p, Workspace<N, M, NC, CD>& ws,
                   Solution<N, M, NC, CD>& sol, SolveStatus status, int iter, int outer,
                   const Settings& st) {
  probeWork(kWorkSolveEnd);  // the end of a solve (work_meter.hpp)
  sol.iterations = iter;
  sol.outer_iterations = outer;
  sol.status = status;
  sol.num_active = ws.set.size;
  sol.x = ws.it.x;
  fillMultipliers(p, ws, sol, sol.x, false, -1);
  if (status == SolveStatus::kIterationLimit) bestKnownPoint(p, ws, st, sol.x);
  sol.max_violation = maxViolation(p, ws.cons, sol.x);
  sol.primal_feasible = sol.max_violation <= st.feasibility_tol;
  sol.objective = objectiveValue(p, sol.x);
  if (status == SolveStatus::kOptimal) {
    keepWarmStart(ws, sol.x);
  } else {
    ws.warm.valid = false;
  }
  return status;
}

// kInvalidInput: x = 0 clipped to the valid parts of the box, all multipliers 0.
template <int N, int M, int NC, int CD>
SolveStatus invalid(const Problem<N, M, NC, CD>& p, Workspace<N, M, NC, CD>& ws,
                    Solution<N, M, NC, CD>& sol) {
  probeWork(kWorkSolveEnd);  // the end of a solve (work_meter.hpp)
  sol = Solution<N, M, NC, CD>();
  sol.x.setZero();
  for (int j = 0; j < N; ++j) {
    if (boundInRange(p.lb(j)) && boundInRange(p.ub(j)) && p.lb(j) <= p.ub(j)) {
      if (sol.x(j) < p.lb(j) && std::isfinite(p.lb(j))) sol.x(j) = p.lb(j);
      if (sol.x(j) > p.ub(j) && std::isfinite(p.ub(j))) sol.x(j) = p.ub(j);
    }
  }
  sol.status = SolveStatus::kInvalidInput;
  ws.warm.valid = false;
  return sol.status;
}

// kInfeasible: Farkas certificate when constraint id could not be added (id < 0: a zero
// row or cone that no x satisfies; no certificate), x = last iterate clipped to the box.
template <int N, int M, int NC, int CD>
SolveStatus infeasible(const Problem<N, M, NC, CD>& p, Workspace<N, M, NC, CD>& ws,
                       Solution<N, M, NC, CD>& sol, int id, int iter, int outer) {
  probeWork(kWorkSolveEnd);  // the end of a solve (work_meter.hpp)
  sol.iterations = iter;
  sol.outer_iterations = outer;
  sol.num_active = ws.set.size;
  sol.status = SolveStatus::kInfeasible;
  sol.infeasible_constraint = id;
  sol.x = ws.it.x;
  clipToBox(p, sol.x);
  fillMultipliers(p, ws, sol, sol.x, id >= 0, id);
  sol.max_violation = maxViolation(p, ws.cons, sol.x);
  sol.primal_feasible = false;
  sol.objective = objectiveValue(p, sol.x);
  ws.warm.valid = false;
  return sol.status;
}

}  // namespace lwr::qp::detail
