// The controller's QP shape is instantiated once, in firmware/src/qp/qp_instantiate.cpp
// (part of lwr_firmware); a translation unit that includes this header instead of
// solver.hpp links that copy instead of compiling the solver again.
#pragma once

#include "lwr/qp/solver.hpp"

namespace lwr::qp {

// 7 torques, 7 joint rows + the energy row, one cone of dimension 7 (controller.hpp).
extern template SolveStatus solve<7, 8, 1, 7>(const Problem<7, 8, 1, 7>&, Workspace<7, 8, 1, 7>&,
                                              Solution<7, 8, 1, 7>&, const Settings&);

// Solver settings of the controller's tick: every phase of the tracking solve has a cap, so
// that the worst tick is the one that reaches all of them (docs/targets.md §4, "Step budget").
// Measured on the Cortex-M7 (instructions, regression over hunted ticks): ~33 000 outside the
// solver, ~19 000 per evaluation x(nu) of the c = 0 cone multiplier search (H + 2 nu F^T F,
// Cholesky, working-set rebuild, cone assessment), ~600 per active-set step of the tracking
// solve, ~1 700 per step of the retreat solve (controller_select.cpp). With 6 rounds, 48
// tracking steps and the retreat's 42 steps the hunted worst tick is ~284 000 of the
// 320 000 budget. Closed-loop runs of C, D and E with either cone variant never needed more
// than 6 rounds nor 19 steps (their logs are the same with 10 rounds).
// A solve stopped at a cap returns kIterationLimit with its best feasible point (if any),
// which the controller checks against every hard constraint before use (else it brakes).
inline constexpr int kControllerMultiplierRounds = 6;
inline constexpr int kControllerMaxActiveSetSteps = 48;
inline Settings controllerSettings() {
  Settings s;
  s.max_multiplier_rounds = kControllerMultiplierRounds;
  s.max_iterations = kControllerMaxActiveSetSteps;
  return s;
}

}  // namespace lwr::qp
