// Explicit instantiations of the QP solver for the controller's problem shape (7 torques,
// the q+ / qdot+ rows plus the energy row, one energy cone of dimension 7; see
// lwr/qp/instantiations.hpp) and for the 16-row / 3-D-cone shapes of the tools: proves the
// header compiles, allocation-free, with the firmware flags on every target, and gives the
// linker one copy (the controller's translation units see `extern template`).
#include "lwr/qp/instantiations.hpp"
#include "lwr/qp/text_format.hpp"

namespace lwr::qp {

template SolveStatus solve<7, 8, 1, 7>(const Problem<7, 8, 1, 7>&, Workspace<7, 8, 1, 7>&,
                                       Solution<7, 8, 1, 7>&, const Settings&);
template SolveStatus solve<7, 16, 1, 7>(const Problem<7, 16, 1, 7>&, Workspace<7, 16, 1, 7>&,
                                        Solution<7, 16, 1, 7>&, const Settings&);
template SolveStatus solve<7, 16, 1, 3>(const Problem<7, 16, 1, 3>&, Workspace<7, 16, 1, 3>&,
                                        Solution<7, 16, 1, 3>&, const Settings&);
template std::size_t formatProblem<7, 16, 1, 7>(const Problem<7, 16, 1, 7>&, const char*, char*,
                                                std::size_t);

}  // namespace lwr::qp
