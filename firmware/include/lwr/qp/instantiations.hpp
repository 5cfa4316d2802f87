// The controller's QP shape is instantiated once, in firmware/src/qp/qp_instantiate.cpp
// (part of lwr_firmware); a translation unit that includes this header instead of
// solver.hpp links that copy instead of compiling the solver again.
#pragma once

#include "lwr/qp/solver.hpp"

namespace lwr::qp {

// 7 torques, 7 joint rows + the energy row, one cone of dimension 7 (controller.hpp).
extern template SolveStatus solve<7, 8, 1, 7>(const Problem<7, 8, 1, 7>&, Workspace<7, 8, 1, 7>&,
                                              Solution<7, 8, 1, 7>&, const Settings&);

// Solver settings of the controller's tick. The c = 0 cone multiplier search (point and
// kinetic cones) is limited to kControllerMultiplierRounds evaluations of x(nu), about
// 11 000 Cortex-M7 instructions each (Hessian from F^T F, Cholesky, working-set rebuild;
// docs/targets.md): the hunted worst tick then stays below the 320 000-instruction budget.
// A search stopped there returns kIterationLimit with its best feasible point, which the
// controller checks against every hard constraint before use (else it brakes).
inline constexpr int kControllerMultiplierRounds = 10;
inline Settings controllerSettings() {
  Settings s;
  s.max_multiplier_rounds = kControllerMultiplierRounds;
  return s;
}

}  // namespace lwr::qp
