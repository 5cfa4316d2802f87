// Finite checks of fixed-size vectors and matrices, element by element with an early exit.
// Eigen's DenseBase::allFinite() forms x - x for every element and compares (an out-of-line
// reduction on the Cortex-M7, about ten instructions an element); std::isfinite is an
// absolute value and one compare. Same answer: false iff some element is NaN or infinite.
#pragma once

#include <Eigen/Core>
#include <cmath>

namespace lwr {

template <typename Derived>
[[nodiscard]] bool allFinite(const Eigen::DenseBase<Derived>& x) {
  for (Eigen::Index j = 0; j < x.cols(); ++j)
    for (Eigen::Index i = 0; i < x.rows(); ++i)
      if (!std::isfinite(x.coeff(i, j))) return false;
  return true;
}

}  // namespace lwr
