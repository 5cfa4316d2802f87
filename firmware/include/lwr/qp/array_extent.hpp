#pragma once
// Bound of a C array sized by one of the solver's int dimensions. Eigen's dimensions are
// int, C array bounds are std::size_t: the one explicit conversion lives here so that the
// -Wsign-conversion build stays quiet without changing any index type of the solver.

#include <cstddef>

namespace lwr::qp {

template <int Dim>
constexpr std::size_t kExtent = static_cast<std::size_t>(Dim);

}  // namespace lwr::qp
