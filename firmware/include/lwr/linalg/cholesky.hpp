// The one Cholesky factorisation of the firmware: A = L L^T for a fixed-size symmetric
// positive definite matrix (the mass matrix M(q), the QP Hessian, the point-cone Gram
// matrix J_v M^-1 J_v^T). Fixed-size loops, no heap, no exceptions.
#pragma once

#include <Eigen/Core>
#include <cmath>

namespace lwr {

// How a column below the diagonal is scaled: times 1 / L(j, j) (the model's mass matrix,
// the point-cone Gram matrix) or divided by L(j, j) (the QP Hessian). The two differ in
// the last bit; each caller keeps the arithmetic its recorded behaviour (the golden
// replay packs, tests/targets/golden) was produced with.
enum class CholeskyScaling { kReciprocal, kDivide };

// Lower Cholesky factor of A (only the lower triangle of A is read), column by column.
// A pivot that is not finite or not above pivot_min (0: plain positive definiteness; the
// QP solver passes a relative floor) returns false and leaves L unchanged, so NaN/Inf
// anywhere in the lower triangle is caught by some pivot.
template <typename S, int Dim, CholeskyScaling kScaling = CholeskyScaling::kReciprocal>
[[nodiscard]] bool choleskyLower(const Eigen::Matrix<S, Dim, Dim>& A, S pivot_min,
                                 Eigen::Matrix<S, Dim, Dim>& L) {
  Eigen::Matrix<S, Dim, Dim> factor;  // every element is written below
  for (int j = 0; j < Dim; ++j) {
    for (int i = 0; i < j; ++i) factor(i, j) = S(0);  // the strict upper triangle
    S d = A(j, j);
    for (int k = 0; k < j; ++k) d -= factor(j, k) * factor(j, k);
    if (!(d > pivot_min) || !std::isfinite(d)) return false;
    const S ljj = std::sqrt(d);
    factor(j, j) = ljj;
    const S inv = S(1) / ljj;
    for (int i = j + 1; i < Dim; ++i) {
      S v = A(i, j);
      for (int k = 0; k < j; ++k) v -= factor(i, k) * factor(j, k);
      factor(i, j) = kScaling == CholeskyScaling::kReciprocal ? v * inv : v / ljj;
    }
  }
  L = factor;
  return true;
}

// b := L^{-1} b (forward substitution with the lower factor), column by column for a
// matrix right-hand side.
template <typename S, int Dim, int Cols>
void solveLowerInPlace(const Eigen::Matrix<S, Dim, Dim>& L, Eigen::Matrix<S, Dim, Cols>& b) {
  for (int c = 0; c < Cols; ++c) {
    for (int i = 0; i < Dim; ++i) {
      S v = b(i, c);
      for (int k = 0; k < i; ++k) v -= L(i, k) * b(k, c);
      b(i, c) = v / L(i, i);
    }
  }
}

}  // namespace lwr
