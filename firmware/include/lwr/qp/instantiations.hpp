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
// Work budget of a whole tick, both solves together, in priced Cortex-M7 instructions
// (work_meter.hpp): the tracking solve may spend all of it, the retreat solve gets what the
// tracking solve left (controller_select.cpp). With the fixed part of the tick this is the
// certified bound of docs/targets.md §4 ("Tick certificate"):
//   kControllerTickWork      the paper's energy row (signed directional, the default) and
//                            no energy row: certified <= 160 000 instructions a tick;
//   kControllerConeTickWork  the point and arm cone variants, whose multiplier search
//                            rebuilds the working set every round: closed-loop runs with
//                            obstacle velocity noise need up to ~260 000 priced units in
//                            a tick, so their bound is <= 320 000 (it does not fit 1 ms).
inline constexpr int kControllerTickWork = 96000;
inline constexpr int kControllerConeTickWork = 250000;
inline Settings controllerSettings(bool cone_variant = false) {
  Settings s;
  s.max_multiplier_rounds = kControllerMultiplierRounds;
  s.max_iterations = kControllerMaxActiveSetSteps;
  s.max_work = cone_variant ? kControllerConeTickWork : kControllerTickWork;
  return s;
}

}  // namespace lwr::qp
