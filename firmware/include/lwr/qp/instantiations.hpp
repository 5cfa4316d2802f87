// The controller's QP shape is instantiated once, in firmware/src/qp/qp_instantiate.cpp
// (part of lwr_firmware); a translation unit that includes this header instead of
// solver.hpp links that copy instead of compiling the solver again.
#pragma once

#include "lwr/qp/solver.hpp"

namespace lwr::qp {

// 7 torques, 7 joint rows + the energy row, one cone of dimension 7 (controller.hpp).
extern template SolveStatus solve<7, 8, 1, 7>(const Problem<7, 8, 1, 7>&, Workspace<7, 8, 1, 7>&,
                                              Solution<7, 8, 1, 7>&, const Settings&);

}  // namespace lwr::qp
