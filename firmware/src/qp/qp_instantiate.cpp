// Explicit instantiations of the QP solver for the controller's problem shapes (DESIGN
// section 1: 7 torques, q+ / qdot+ rows plus energy rows, one energy cone of dimension 3
// or 7): proves the header compiles, allocation-free, with the firmware flags on every
// target, and gives the linker one copy.
#include "lwr/qp/solver.hpp"
#include "lwr/qp/text_format.hpp"

namespace lwr::qp {

template SolveStatus solve<7, 16, 1, 7>(const Problem<7, 16, 1, 7>&, Workspace<7, 16, 1, 7>&,
                                        Solution<7, 16, 1, 7>&, const Settings&);
template SolveStatus solve<7, 16, 1, 3>(const Problem<7, 16, 1, 3>&, Workspace<7, 16, 1, 3>&,
                                        Solution<7, 16, 1, 3>&, const Settings&);
template std::size_t formatProblem<7, 16, 1, 7>(const Problem<7, 16, 1, 7>&, const char*, char*,
                                                std::size_t);

}  // namespace lwr::qp
