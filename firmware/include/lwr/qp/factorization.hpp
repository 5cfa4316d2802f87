// Factorisation module of the QP solver (method: solver.hpp, part 1): the Cholesky
// factor of the Hessian and the Goldfarb-Idnani factor J = L^{-T} Q, L^{-1} N_W = Q [R; 0]
// of the working set, updated by Givens rotations when a constraint is added or dropped
// (O(N^2) each, never refactorised from scratch inside a solve).
#pragma once

#include <Eigen/Core>
#include <cmath>

#include "lwr/linalg/cholesky.hpp"
#include "lwr/math/portable_math.hpp"
#include "lwr/qp/tolerances.hpp"
#include "lwr/qp/workspace.hpp"

namespace lwr::qp::detail {

// H = L L^T; false if H is not (numerically) positive definite: a pivot at or below
// tol::kCholeskyPivotRel * max |H_jj|. Columns divided by the pivot (the arithmetic the
// controller's recorded behaviour was produced with).
template <int N>
[[nodiscard]] bool factorHessian(const Eigen::Matrix<double, N, N>& H, FactorState<N>& f) {
  double max_diag = 0.0;
  for (int i = 0; i < N; ++i) max_diag = std::fmax(max_diag, std::fabs(H(i, i)));
  return choleskyLower<double, N, CholeskyScaling::kDivide>(H, tol::kCholeskyPivotRel * max_diag,
                                                            f.L);
}

// J = L^{-T} (upper triangular), R = 0: the factor of an empty working set.
template <int N>
void resetWorkingSetFactor(FactorState<N>& f) {
  using Mat = Eigen::Matrix<double, N, N>;
  Mat Linv = Mat::Zero();
  for (int j = 0; j < N; ++j) {
    Linv(j, j) = 1.0 / f.L(j, j);
    for (int i = j + 1; i < N; ++i) {
      double s = 0.0;
      for (int k = j; k < i; ++k) s -= f.L(i, k) * Linv(k, j);
      Linv(i, j) = s / f.L(i, i);
    }
  }
  f.J = Linv.transpose();
  f.R.setZero();
}

// Appends a constraint as column `size` of R, given its transformed normal d = J^T n:
// Givens rotations on the columns size..N-1 of J zero d(size+1:). Caller has checked
// that ||d(size:)|| is not negligible (linearly independent of the working set).
// The rotations' hypot is the portable one (lwr/math/portable_math.hpp): libm's differs
// in the last bit between glibc and newlib, and a working-set decision can follow it.
template <int N>
void addColumn(FactorState<N>& f, Eigen::Matrix<double, N, 1>& d, int size) {
  for (int j = N - 1; j > size; --j) {
    const double a = d(j - 1);
    const double bb = d(j);
    if (bb == 0.0) continue;
    const double h = math::hypotPortable(a, bb);
    const double c = a / h;
    const double s = bb / h;
    d(j - 1) = h;
    d(j) = 0.0;
    for (int k = 0; k < N; ++k) {
      const double t1 = f.J(k, j - 1);
      const double t2 = f.J(k, j);
      f.J(k, j - 1) = c * t1 + s * t2;
      f.J(k, j) = -s * t1 + c * t2;
    }
  }
  for (int k = 0; k <= size; ++k) f.R(k, size) = d(k);
  for (int k = size + 1; k < N; ++k) f.R(k, size) = 0.0;
}

// Removes column l of R (of a working set of `size` columns), restores R upper
// triangular with Givens rotations on its rows l..size-2 and applies the same rotations
// to the columns of J.
template <int N>
void dropColumn(FactorState<N>& f, int size, int l) {
  for (int k = l; k < size - 1; ++k) {
    for (int row = 0; row < N; ++row) f.R(row, k) = f.R(row, k + 1);
  }
  for (int row = 0; row < N; ++row) f.R(row, size - 1) = 0.0;
  const int new_size = size - 1;
  for (int j = l; j < new_size; ++j) {
    const double a = f.R(j, j);
    const double bb = f.R(j + 1, j);
    if (bb == 0.0) continue;
    const double h = math::hypotPortable(a, bb);
    const double c = a / h;
    const double s = bb / h;
    f.R(j, j) = h;
    f.R(j + 1, j) = 0.0;
    for (int col = j + 1; col < new_size; ++col) {
      const double t1 = f.R(j, col);
      const double t2 = f.R(j + 1, col);
      f.R(j, col) = c * t1 + s * t2;
      f.R(j + 1, col) = -s * t1 + c * t2;
    }
    for (int k = 0; k < N; ++k) {
      const double t1 = f.J(k, j);
      const double t2 = f.J(k, j + 1);
      f.J(k, j) = c * t1 + s * t2;
      f.J(k, j + 1) = -s * t1 + c * t2;
    }
  }
}

// r = R(0:size, 0:size)^{-1} d(0:size), r(size:) = 0 (back substitution).
template <int N>
void solveUpper(const FactorState<N>& f, int size, const Eigen::Matrix<double, N, 1>& d,
                Eigen::Matrix<double, N, 1>& r) {
  for (int i = N - 1; i >= 0; --i) {
    if (i >= size) {
      r(i) = 0.0;
      continue;
    }
    double s = d(i);
    for (int k = i + 1; k < size; ++k) s -= f.R(i, k) * r(k);
    r(i) = s / f.R(i, i);
  }
}

// ||d(size:)||^2 (the part of J^T n outside the working set's span) and ||d||^2.
template <int N>
void tailNorms(const Eigen::Matrix<double, N, 1>& d, int size, double& tail2, double& all2) {
  tail2 = 0.0;
  all2 = 0.0;
  for (int i = 0; i < N; ++i) {
    const double v = d(i) * d(i);
    all2 += v;
    if (i >= size) tail2 += v;
  }
}

// Whether d = J^T n has a component outside the working set's span: ||d(size:)|| above
// dependency_tol ||d|| (else n is linearly dependent on the working set).
template <int N>
bool independentOfWorkingSet(const Eigen::Matrix<double, N, 1>& d, int size, double dependency_tol,
                             double& tail2) {
  double all2 = 0.0;
  tailNorms<N>(d, size, tail2, all2);
  return tail2 > dependency_tol * dependency_tol * all2;
}

}  // namespace lwr::qp::detail
