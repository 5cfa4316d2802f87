// Constraint access of the QP solver: every bound, row side, cone half-space and
// zero-energy cone row as one-sided constraint n_id^T x >= b_id, its presence, its
// scaled violation, and the original problem's violation measure (solver.hpp, "Constraint
// ids" for the numbering).
#pragma once

#include <Eigen/Core>
#include <cmath>

#include "lwr/qp/problem.hpp"
#include "lwr/qp/tolerances.hpp"
#include "lwr/qp/workspace.hpp"

namespace lwr::qp::detail {

// Layout of the constraint ids: bound j -> 2j (+1 upper), row r -> 2(N+r), cone i
// half-space -> 2(N+M+i), cone i equality row k -> 2(N+M+NC+i*CD+k).
template <int N, int M, int NC, int CD>
struct IdLayout {
  static constexpr int kBoundEnd = N;
  static constexpr int kRowEnd = N + M;
  static constexpr int kCutEnd = N + M + NC;
  static bool isCut(int id) { return (id >> 1) >= kRowEnd && (id >> 1) < kCutEnd; }
  static int cutCone(int id) { return (id >> 1) - kRowEnd; }
};

inline bool isNan(double v) { return v != v; }

// Keeps a parameter out of template argument deduction (so nullptr can be passed).
template <typename T>
struct NoDeduceT {
  using type = T;
};
template <typename T>
using NoDeduce = typename NoDeduceT<T>::type;

template <int N, int M, int NC, int CD>
bool constraintPresent(const Problem<N, M, NC, CD>& p, const ConstraintData<N, M, NC, CD>& cd,
                       int id) {
  using L = IdLayout<N, M, NC, CD>;
  const int k = id >> 1;
  const bool upper = (id & 1) != 0;
  if (k < L::kBoundEnd) return upper ? (p.ub(k) < kInf) : (p.lb(k) > -kInf);
  if (k < L::kRowEnd) {
    const int r = k - N;
    if (cd.row_norm(r) <= 0.0) return false;
    return upper ? (p.ubA(r) < kInf) : (p.lbA(r) > -kInf);
  }
  if (k < L::kCutEnd) return !upper && p.cones[k - L::kRowEnd].enabled && cd.cut_on[k - L::kRowEnd];
  const int q = k - L::kCutEnd;
  const int i = q / CD;
  return i < NC && p.cones[i].enabled && cd.apex[i] && cd.apex_norm[i](q % CD) > 0.0;
}

// n_id and b_id of constraint id (n^T x >= b).
template <int N, int M, int NC, int CD>
void constraintNormal(const Problem<N, M, NC, CD>& p, const ConstraintData<N, M, NC, CD>& cd,
                      int id, Eigen::Matrix<double, N, 1>& n, double& b) {
  using L = IdLayout<N, M, NC, CD>;
  const int k = id >> 1;
  const double sgn = (id & 1) ? -1.0 : 1.0;
  if (k < L::kBoundEnd) {
    n.setZero();
    n(k) = sgn;
    b = (id & 1) ? -p.ub(k) : p.lb(k);
  } else if (k < L::kRowEnd) {
    const int r = k - N;
    n = sgn * p.A.row(r).transpose();
    b = (id & 1) ? -p.ubA(r) : p.lbA(r);
  } else if (k < L::kCutEnd) {
    n = cd.cut_n[k - L::kRowEnd];
    b = cd.cut_b[k - L::kRowEnd];
  } else {
    const int q = k - L::kCutEnd;
    const int i = q / CD;
    const int row = q % CD;
    n = sgn * p.cones[i].F.row(row).transpose();
    b = -sgn * p.cones[i].g(row);
  }
}

// The most violated constraint so far: scaled slack and id (-1: none below -tol).
struct Violated {
  double slack;
  int id = -1;
  void consider(double s, int candidate) {
    if (s < slack) {
      slack = s;
      id = candidate;
    }
  }
};

template <int N, int M, int NC, int CD>
void violatedBoundsAndRows(const Problem<N, M, NC, CD>& p, const ConstraintData<N, M, NC, CD>& cd,
                           const Eigen::Matrix<double, N, 1>& x, Violated& v) {
  for (int j = 0; j < N; ++j) {
    v.consider(x(j) - p.lb(j), 2 * j);  // -inf bound: +inf slack
    v.consider(p.ub(j) - x(j), 2 * j + 1);
  }
  for (int r = 0; r < M; ++r) {
    const double nr = cd.row_norm(r);
    if (nr <= 0.0) continue;
    v.consider((cd.Ax(r) - p.lbA(r)) / nr, 2 * (N + r));
    v.consider((p.ubA(r) - cd.Ax(r)) / nr, 2 * (N + r) + 1);
  }
}

template <int N, int M, int NC, int CD>
void violatedCones(const Problem<N, M, NC, CD>& p, const ConstraintData<N, M, NC, CD>& cd,
                   const Eigen::Matrix<double, N, 1>& x, Violated& v) {
  using L = IdLayout<N, M, NC, CD>;
  for (int i = 0; i < NC; ++i) {
    if (!p.cones[i].enabled) continue;
    if (cd.cut_on[i]) {
      v.consider((cd.cut_n[i].dot(x) - cd.cut_b[i]) / cd.cut_norm[i], 2 * (L::kRowEnd + i));
    }
    // An apex cone with c != 0 (apex test, cone_rounds.hpp) has both its rows and the
    // half-space c^T x + d >= 0; a zero-energy cone only its rows.
    if (cd.apex[i]) {
      const Eigen::Matrix<double, CD, 1> w = p.cones[i].F * x + p.cones[i].g;
      for (int k = 0; k < CD; ++k) {
        const double nk = cd.apex_norm[i](k);
        if (nk <= 0.0) continue;
        const double s = w(k) / nk;
        const int id = 2 * (L::kCutEnd + i * CD + k);
        v.consider(s, id);
        v.consider(-s, id + 1);
      }
    }
  }
}

// Most violated constraint at x (scaled slack), -1 if none below -tol. Updates cd.Ax.
template <int N, int M, int NC, int CD>
int mostViolated(const Problem<N, M, NC, CD>& p, ConstraintData<N, M, NC, CD>& cd,
                 const Eigen::Matrix<double, N, 1>& x, double tol) {
  cd.Ax.noalias() = p.A * x;
  Violated v{-tol};
  violatedBoundsAndRows(p, cd, x, v);
  violatedCones(p, cd, x, v);
  return v.id;
}

// Scaled violation of cone i at x (> 0: violated), optionally its exact gradient normal
// c - F^T u and the direction u = (F x + g) / ||F x + g||.
template <int N, int M, int NC, int CD>
double coneViolation(const Problem<N, M, NC, CD>& p, int i, const Eigen::Matrix<double, N, 1>& x,
                     NoDeduce<Eigen::Matrix<double, N, 1>*> n_out,
                     NoDeduce<Eigen::Matrix<double, CD, 1>*> u_out) {
  const auto& cn = p.cones[i];
  const Eigen::Matrix<double, CD, 1> w = cn.F * x + cn.g;
  const double nw = w.norm();
  Eigen::Matrix<double, CD, 1> uu = Eigen::Matrix<double, CD, 1>::Zero();
  if (nw > 0.0) uu = w / nw;
  const Eigen::Matrix<double, N, 1> n = cn.c - cn.F.transpose() * uu;
  const double nn = n.norm();
  const double h = nw - cn.c.dot(x) - cn.d;
  if (n_out) *n_out = n;
  if (u_out) *u_out = uu;
  return h / (nn > tol::kConeGradientFloor ? nn : 1.0);
}

// Max scaled violation of x for the original problem (bounds, rows / ||row||, cones).
template <int N, int M, int NC, int CD>
double maxViolation(const Problem<N, M, NC, CD>& p, const ConstraintData<N, M, NC, CD>& cd,
                    const Eigen::Matrix<double, N, 1>& x) {
  double v = 0.0;
  for (int j = 0; j < N; ++j) {
    v = std::fmax(v, p.lb(j) - x(j));
    v = std::fmax(v, x(j) - p.ub(j));
  }
  const Eigen::Matrix<double, M, 1> ax = p.A * x;
  for (int r = 0; r < M; ++r) {
    const double nr = cd.row_norm(r) > 0.0 ? cd.row_norm(r) : 1.0;
    v = std::fmax(v, (p.lbA(r) - ax(r)) / nr);
    v = std::fmax(v, (ax(r) - p.ubA(r)) / nr);
  }
  for (int i = 0; i < NC; ++i) {
    if (!p.cones[i].enabled) continue;
    v = std::fmax(v, coneViolation(p, i, x, nullptr, nullptr));
  }
  return v;
}

// Whether every entry is finite and within tol::kMaxDataMagnitude (one pass: NaN and
// +-inf fail the comparison).
template <typename Derived>
bool finiteInRange(const Eigen::MatrixBase<Derived>& m) {
  // One compare an element (NaN and +-inf fail it), with an early exit: Eigen's
  // array().abs() <= ... .all() was an out-of-line reduction of several instructions an
  // element on the M7, a third of each solve's validation.
  for (Eigen::Index j = 0; j < m.cols(); ++j)
    for (Eigen::Index i = 0; i < m.rows(); ++i)
      if (!(std::fabs(m.coeff(i, j)) <= tol::kMaxDataMagnitude)) return false;
  return true;
}

// A bound: +-inf (absent) or finite within tol::kMaxDataMagnitude; not NaN.
inline bool boundInRange(double b) {
  return b == kInf || b == -kInf || std::fabs(b) <= tol::kMaxDataMagnitude;
}

// Finite data within tol::kMaxDataMagnitude (bounds: that or +-inf), lb <= ub,
// lbA <= ubA, no side at the wrong infinity.
template <int N, int M, int NC, int CD>
bool validProblem(const Problem<N, M, NC, CD>& p) {
  if (!finiteInRange(p.H) || !finiteInRange(p.f) || !finiteInRange(p.A)) return false;
  for (int j = 0; j < N; ++j) {
    if (!boundInRange(p.lb(j)) || !boundInRange(p.ub(j)) || p.lb(j) > p.ub(j)) return false;
    if (p.lb(j) == kInf || p.ub(j) == -kInf) return false;
  }
  for (int r = 0; r < M; ++r) {
    if (!boundInRange(p.lbA(r)) || !boundInRange(p.ubA(r)) || p.lbA(r) > p.ubA(r)) return false;
    if (p.lbA(r) == kInf || p.ubA(r) == -kInf) return false;
  }
  for (int i = 0; i < NC; ++i) {
    const auto& cn = p.cones[i];
    if (!cn.enabled) continue;
    if (!finiteInRange(cn.F) || !finiteInRange(cn.g) || !finiteInRange(cn.c) ||
        !(std::fabs(cn.d) <= tol::kMaxDataMagnitude))
      return false;
  }
  return true;
}

}  // namespace lwr::qp::detail
