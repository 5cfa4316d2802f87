// Work meter of the QP solver: a deterministic budget that bounds the cost of a solve by
// construction (docs/targets.md §4, "Tick certificate").
//
// Every data-dependent unit of work of a solve is charged its price before it runs, and
// does not run when the price exceeds what is left of Settings::max_work:
//   kStep        one pass of the dual active-set core (dual_active_set.hpp, addConstraint):
//                the selection of the most violated constraint, the step directions, the
//                dual step limit and the add (Givens rotations) or the drop of a column;
//   kRebuildAdd  a listed id of a working-set rebuild added to the factor (working_set.hpp,
//                addListedIds);
//   kRebuildDrop one equality-optimum pass of a rebuild with its drop (buildWorkingSet);
//   kEvaluation  the start of one QP of a cone round (cone_multiplier.hpp, evaluateNu;
//                cone_rounds.hpp): the Hessian H + 2 nu F^T F, its Cholesky factor,
//                J = L^-T, the unconstrained minimiser;
//   kAssessment  the end of a round of the multiplier search (cone_multiplier.hpp,
//                solveNu): the cone assessment at x(nu), the best point and the next nu.
// A unit's price covers the unit and the bookkeeping up to the next unit (the constraint
// selection that precedes each active-set step belongs to the unit before it).
// The prices are Cortex-M7 instructions by working-set size: the longest unit measured on
// the M7 image plus a margin, and every unit of the replayed solves is checked against its
// price there (target_replay ... certificate, ctest -R target_tick_certificate in the
// cortex-m7 tree). The meter is integer arithmetic: a solve stops at the same unit on
// every platform, so the replays stay bit for bit.
//
// The rest of a solve (validation, set-up, the end: multipliers, best point, warm start)
// runs once per solve and has no data-dependent loop; it is a fixed term of the tick's
// bound, not charged.
#pragma once

namespace lwr::qp {

// The units of work the meter charges (see the top of this file).
enum class WorkUnit : int { kStep = 0, kRebuildAdd, kRebuildDrop, kEvaluation, kAssessment };
inline constexpr int kNumWorkUnits = 5;

namespace price {
// Working-set sizes the tables cover: the controller's 7 variables (a working set holds at
// most N constraints). Other shapes use the price of the largest size (the tables are
// calibrated for the controller's shape: 7 variables, 8 rows, one 7-D cone).
inline constexpr int kSizes = 8;
// One active-set pass at working-set size s (selection, directions, ratio test, the add
// or the drop: its Givens rotations number N - 1 - s for an add, up to s - 1 for a drop).
inline constexpr int kStep[kSizes] = {3530, 3330, 3130, 2980, 2730, 2580, 2830, 3130};
// A listed id added at working-set size s (J^T n, independence test, N - 1 - s rotations).
inline constexpr int kRebuildAdd[kSizes] = {2030, 1880, 1630, 1430, 1230, 1030, 1580, 1580};
// An equality-optimum pass at working-set size s and its drop (up to s - 1 rotations).
inline constexpr int kRebuildDrop[kSizes] = {2230, 2230, 1980, 2580, 2580, 3580, 3580, 4930};
inline constexpr int kEvaluation = 5230;
inline constexpr int kAssessment = 3130;

constexpr int sizeIndex(int s) { return s < 0 ? 0 : (s >= kSizes ? kSizes - 1 : s); }
constexpr int of(WorkUnit u, int size) {
  switch (u) {
    case WorkUnit::kStep:
      return kStep[sizeIndex(size)];
    case WorkUnit::kRebuildAdd:
      return kRebuildAdd[sizeIndex(size)];
    case WorkUnit::kRebuildDrop:
      return kRebuildDrop[sizeIndex(size)];
    case WorkUnit::kEvaluation:
      return kEvaluation;
    case WorkUnit::kAssessment:
      return kAssessment;
  }
  return kEvaluation;
}
}  // namespace price

// Measurement hook of the certificate test (tests/targets/replay_on_target.cpp, mode
// "certificate"): called with every unit about to run (its kind, the working-set size and
// its price) and with the events below (size and price 0), so that the M7 image can time
// each unit of a real solve. The firmware's definition (firmware/src/qp/work_probe.cpp)
// is weak and empty; a test image links its own. A direct call, not a function pointer:
// the static stack analysis (docs/targets.md §5) resolves it.
// kWorkRefused: the first unit the budget could not pay for (what runs from there to the
// solve's end is bounded glue: at most the selection of one constraint and the clean-up).
enum WorkEvent : int {
  kWorkSolveBegin = -1,
  kWorkSolveEnd = -2,
  kWorkSolveReturn = -3,
  kWorkRefused = -4
};
void workProbe(int unit_or_event, int size, int price);
inline void probeWork(int unit_or_event, int size = 0, int price = 0) {
  workProbe(unit_or_event, size, price);
}

struct WorkMeter {
  int budget = -1;       // < 0: no budget (the compile-time step and round bounds still hold)
  int used = 0;          // sum of the prices of the units that ran
  bool refused = false;  // a unit did not run for want of budget

  void start(int max_work) {
    budget = max_work >= 0 ? max_work : -1;
    used = 0;
    refused = false;
  }
  // Charges the unit's price (at working-set size `size`) and returns true if it fits in
  // what is left; else false (the unit must not run) and the meter is closed: nothing
  // more runs in this solve.
  [[nodiscard]] bool charge(WorkUnit unit, int size = 0) {
    const int p = price::of(unit, size);
    if (budget >= 0 && (refused || p > budget - used)) {
      if (!refused) probeWork(kWorkRefused);
      refused = true;
      return false;
    }
    probeWork(static_cast<int>(unit), size, p);
    used += p;
    return true;
  }
};

}  // namespace lwr::qp
