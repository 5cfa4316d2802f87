// The solver's work meter (lwr/qp/work_meter.hpp, docs/targets.md §4 "Tick certificate"):
// a budget bounds the charged work of every solve, a budget that is never reached changes
// nothing, and a solve stopped by it (at any unit, including part-way through a warm-start
// rebuild) ends with a truthful status and a finite point.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "lwr/qp/solver.hpp"
#include "qp_kkt.hpp"
#include "qp_problem_set.hpp"

namespace {

using namespace lwr::qp;
using testset::TestProblem;
using WS = Workspace<testset::kN, testset::kM, testset::kNC, testset::kCD>;
using Sol = Solution<testset::kN, testset::kM, testset::kNC, testset::kCD>;

constexpr int kProblems = 2000;

Settings withBudget(int max_work, bool warm) {
  Settings s;
  s.warm_start = warm;
  s.max_work = max_work;
  return s;
}

// The price of every unit is positive and a working set never needs a size beyond N.
TEST(WorkMeter, PricesArePositiveForEverySize) {
  for (int u = 0; u < kNumWorkUnits; ++u) {
    for (int s = -1; s <= price::kSizes; ++s) {
      EXPECT_GT(price::of(static_cast<WorkUnit>(u), s), 0) << u << " " << s;
    }
  }
}

// The meter refuses exactly the unit that does not fit and everything after it.
TEST(WorkMeter, RefusesTheUnitThatDoesNotFitAndCloses) {
  WorkMeter m;
  const int step = price::of(WorkUnit::kStep, 3);
  const int eval = price::of(WorkUnit::kEvaluation, 0);
  m.start(step + eval - 1);
  EXPECT_TRUE(m.charge(WorkUnit::kStep, 3));
  EXPECT_EQ(m.used, step);
  EXPECT_FALSE(m.charge(WorkUnit::kEvaluation));  // one unit short
  EXPECT_TRUE(m.refused);
  EXPECT_FALSE(m.charge(WorkUnit::kRebuildAdd, 6));  // closed, although it would fit
  EXPECT_EQ(m.used, step);
  m.start(-1);  // no budget: everything runs
  for (int k = 0; k < 1000; ++k) ASSERT_TRUE(m.charge(WorkUnit::kEvaluation));
  EXPECT_FALSE(m.refused);
}

// A budget the solves never reach leaves every answer bit for bit as without a budget
// (cold and warm sequences over the whole test set).
TEST(WorkMeter, UnreachedBudgetChangesNothing) {
  for (const bool warm : {false, true}) {
    testset::Generator gen(11);
    WS wa, wb;
    Sol a, b;
    TestProblem p;
    for (int k = 0; k < kProblems; ++k) {
      gen.make(k, p);
      const SolveStatus sa = solve(p, wa, a, withBudget(-1, warm));
      const SolveStatus sb = solve(p, wb, b, withBudget(1 << 30, warm));
      ASSERT_EQ(sa, sb) << k;
      ASSERT_EQ(std::memcmp(a.x.data(), b.x.data(), sizeof(double) * testset::kN), 0) << k;
      ASSERT_EQ(a.iterations, b.iterations) << k;
      ASSERT_EQ(a.work, b.work) << k;  // the same units, charged or not
      ASSERT_FALSE(b.work_exhausted) << k;
    }
  }
}

// Every budget bounds the charged work; a stopped solve says so, never claims optimality
// it did not check, and returns a finite point; an optimal answer under a budget is the
// answer without one.
TEST(WorkMeter, BudgetBoundsWorkAndStoppedSolvesAreTruthful) {
  testset::Generator gen(23);
  TestProblem p;
  int stopped = 0, stopped_in_rebuild = 0;
  for (int k = 0; k < kProblems; ++k) {
    gen.make(k, p);
    WS free_ws;
    Sol free_sol;
    const SolveStatus free_status = solve(p, free_ws, free_sol, withBudget(-1, false));
    // A warm start from the free solve makes the next solves rebuild its working set.
    for (const int budget : {0, 3000, 9000, 20000, 45000, free_sol.work / 2, free_sol.work - 1}) {
      if (budget < 0) continue;
      WS ws = free_ws;
      Sol s;
      const bool warm = (k % 2) == 0;
      const bool rebuilds = warm && free_ws.warm.valid && free_ws.warm.count > 0;
      const SolveStatus st = solve(p, ws, s, withBudget(budget, warm));
      ASSERT_LE(s.work, budget) << k;
      ASSERT_TRUE(s.x.allFinite()) << k;
      if (s.work_exhausted) {
        ++stopped;
        if (rebuilds) ++stopped_in_rebuild;
        // Stopped: only a certificate-backed status or the iteration limit.
        ASSERT_TRUE(st == SolveStatus::kIterationLimit || st == SolveStatus::kInfeasible ||
                    st == SolveStatus::kOptimal)
            << k;
      }
      if (st == SolveStatus::kOptimal && free_status == SolveStatus::kOptimal) {
        const check::Kkt r = check::kkt(p, s);
        EXPECT_LE(r.primal, 1e-7) << k << " budget " << budget;
        EXPECT_NEAR(s.objective, free_sol.objective, 1e-6 * (1.0 + std::fabs(free_sol.objective)))
            << k << " budget " << budget;
      }
      if (st == SolveStatus::kInfeasible) {
        EXPECT_NE(free_status, SolveStatus::kOptimal) << k << " budget " << budget;
      }
    }
  }
  EXPECT_GT(stopped, kProblems);  // the budgets above do stop solves
  EXPECT_GT(stopped_in_rebuild, 0);
}

}  // namespace
