// The controller's QP shape is instantiated once, in firmware/src/qp/qp_instantiate.cpp
// (part of lwr_firmware); a translation unit that includes this header instead of
// solver.hpp links that copy instead of compiling the solver again.
#pragma once

#include "lwr/qp/solver.hpp"

namespace lwr::qp {

// 7 torques, 7 joint rows + the energy row, one cone of dimension 7 (controller.hpp).
extern template SolveStatus solve<7, 8, 1, 7>(const Problem<7, 8, 1, 7>&, Workspace<7, 8, 1, 7>&,
                                              Solution<7, 8, 1, 7>&, const Settings&);

// Solver settings of the controller's tick (docs/targets.md §4, "Tick certificate"). Each
// solve keeps its caps: 6 evaluations x(nu) of the cone multiplier search (closed-loop
// runs of C, D and E with either cone variant need up to 6) and 48 active-set steps; the
// tick's work budget below bounds both solves together by construction. A solve stopped at
// a cap returns kIterationLimit with its best feasible point (if any), which the controller
// checks against every hard constraint before use (else the retreat, else braking).
inline constexpr int kControllerMultiplierRounds = 6;
inline constexpr int kControllerMaxActiveSetSteps = 48;
// Work budget of a whole tick, both solves together, in priced Cortex-M7 instructions
// (work_meter.hpp): the tracking solve may spend all of it but the retreat's reserve, the
// retreat solve gets what the tracking solve left (controller_select.cpp). With the fixed
// part of the tick each is a certified bound of <= 160 000 instructions a tick, half the
// 1 ms tick (docs/targets.md §4, "Tick certificate"):
//   kControllerTickWork      the paper's energy row (signed directional, the default) and
//                            no energy row; no reserve;
//   kControllerConeTickWork  the point and arm cone variants, whose multiplier search
//                            rebuilds the working set every round; the tracking solve
//                            leaves kControllerConeRetreatWork to the retreat (without the
//                            reserve the point cone's runs with 0.1 m/s obstacle velocity
//                            noise of the fault campaign braked past the energy limit in
//                            ticks whose tracking solve had spent the budget);
//   kControllerWholeArmTickWork  the signed row with the whole-arm rows, whose link pairs
//                            lengthen the rest of the tick; the tracking solve leaves
//                            kControllerWholeArmRetreatWork to the retreat (without it, the
//                            walkers at 2.5 m/s into the arm of the whole-arm fault campaign
//                            got too little to retreat with, at 92 000 as at 78 000).
inline constexpr int kControllerTickWork = 96000;
inline constexpr int kControllerConeTickWork = 100000;
inline constexpr int kControllerConeRetreatWork = 15000;
inline constexpr int kControllerWholeArmTickWork = 90000;
inline constexpr int kControllerWholeArmRetreatWork = 30000;
inline Settings controllerSettings(bool cone_variant = false, bool whole_arm = false) {
  Settings s;
  s.max_multiplier_rounds = kControllerMultiplierRounds;
  s.max_iterations = kControllerMaxActiveSetSteps;
  s.max_work = cone_variant ? kControllerConeTickWork
                            : (whole_arm ? kControllerWholeArmTickWork : kControllerTickWork);
  return s;
}
// Of controllerSettings().max_work, what the tracking solve leaves to the retreat.
inline constexpr int controllerRetreatReserveWork(bool cone_variant, bool whole_arm) {
  return cone_variant ? kControllerConeRetreatWork
                      : (whole_arm ? kControllerWholeArmRetreatWork : 0);
}

}  // namespace lwr::qp
