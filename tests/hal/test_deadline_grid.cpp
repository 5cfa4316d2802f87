// The absolute deadline grid shared by the Linux and Cortex-M7 tick sources
// (hal/include/lwr/hal/deadline_grid.hpp): t_k = t_0 + k * period, a deadline is missed
// exactly when now > deadline. The expected values are worked out by hand from that rule.
#include <gtest/gtest.h>

#include <cstdint>

#include "lwr/hal/deadline_grid.hpp"

namespace hal = lwr::hal;

namespace {

constexpr std::uint64_t kPeriod = 1'000'000;  // 1 ms in ns
constexpr std::uint64_t kT0 = 5'000'123;      // arbitrary, not on a millisecond

}  // namespace

TEST(DeadlineGrid, FirstReleaseIsOnePeriodAfterTheFirstRequest) {
  hal::DeadlineGrid grid(kPeriod);
  EXPECT_FALSE(grid.started());
  const hal::GridRelease r = grid.nextRelease(kT0);
  EXPECT_TRUE(grid.started());
  EXPECT_EQ(grid.origin(), kT0);
  EXPECT_EQ(r.deadline, kT0 + kPeriod);
  EXPECT_EQ(r.missed, 0U);
  EXPECT_EQ(grid.upcomingDeadline(), kT0 + 2 * kPeriod);
}

TEST(DeadlineGrid, OnTimeTicksFollowTheAbsoluteGrid) {
  hal::DeadlineGrid grid(kPeriod);
  std::uint64_t now = kT0;
  for (std::uint64_t k = 1; k <= 1000; ++k) {
    const hal::GridRelease r = grid.nextRelease(now);
    EXPECT_EQ(r.deadline, kT0 + k * kPeriod);
    EXPECT_EQ(r.missed, 0U);
    now = r.deadline + 40'000 + (k % 7) * 1000;  // wake latency + work, well inside a period
  }
}

// The case the two backends used to disagree on: the request comes exactly AT the
// deadline. It has not passed (now > deadline is false): released at once, nothing missed.
TEST(DeadlineGrid, RequestExactlyAtTheDeadlineIsOnTime) {
  hal::DeadlineGrid grid(kPeriod);
  (void)grid.nextRelease(kT0);  // released at kT0 + 1 ms
  const hal::GridRelease r = grid.nextRelease(kT0 + 2 * kPeriod);
  EXPECT_EQ(r.missed, 0U);
  EXPECT_EQ(r.deadline, kT0 + 2 * kPeriod);
}

TEST(DeadlineGrid, OneUnitPastTheDeadlineMissesIt) {
  hal::DeadlineGrid grid(kPeriod);
  (void)grid.nextRelease(kT0);
  const hal::GridRelease r = grid.nextRelease(kT0 + 2 * kPeriod + 1);
  EXPECT_EQ(r.missed, 1U);
  EXPECT_EQ(r.deadline, kT0 + 3 * kPeriod);
}

// Exactly one period late: the deadline at 2 ms has passed, the one at 3 ms is `now`
// itself and has not: one missed, released at once at 3 ms (the old Linux formula
// (now - d) / period + 1 counted two here and released at 4 ms).
TEST(DeadlineGrid, ExactlyOnePeriodLateMissesOne) {
  hal::DeadlineGrid grid(kPeriod);
  (void)grid.nextRelease(kT0);
  const hal::GridRelease r = grid.nextRelease(kT0 + 3 * kPeriod);
  EXPECT_EQ(r.missed, 1U);
  EXPECT_EQ(r.deadline, kT0 + 3 * kPeriod);
}

TEST(DeadlineGrid, OverrunSkipsPassedPointsAndKeepsTheGrid) {
  hal::DeadlineGrid grid(kPeriod);
  (void)grid.nextRelease(kT0);  // tick at 1 ms ...
  // ... runs 2.5 periods: now = 3.5 ms; 2 ms and 3 ms have passed.
  const hal::GridRelease r = grid.nextRelease(kT0 + 3 * kPeriod + kPeriod / 2);
  EXPECT_EQ(r.missed, 2U);
  EXPECT_EQ(r.deadline, kT0 + 4 * kPeriod);
  const hal::GridRelease next = grid.nextRelease(r.deadline + 10);
  EXPECT_EQ(next.missed, 0U);
  EXPECT_EQ(next.deadline, kT0 + 5 * kPeriod);
}

TEST(DeadlineGrid, PassedGridPointsFollowsTheOneConvention) {
  EXPECT_FALSE(hal::deadlinePassed(100, 100));
  EXPECT_TRUE(hal::deadlinePassed(100, 101));
  EXPECT_FALSE(hal::deadlinePassed(100, 99));
  EXPECT_EQ(hal::passedGridPoints(100, 99, 10), 0U);
  EXPECT_EQ(hal::passedGridPoints(100, 100, 10), 0U);
  EXPECT_EQ(hal::passedGridPoints(100, 101, 10), 1U);
  EXPECT_EQ(hal::passedGridPoints(100, 110, 10), 1U);  // 110 itself has not passed
  EXPECT_EQ(hal::passedGridPoints(100, 111, 10), 2U);
  EXPECT_EQ(hal::passedGridPoints(100, 125, 10), 3U);  // 100, 110, 120
}

TEST(DeadlineGrid, MissedCountSaturatesAndNothingOverflows) {
  // Timer ticks of a 25 MHz counter, 1 ms period; a stall of 2^40 periods.
  constexpr std::uint64_t period = 25'000;
  hal::DeadlineGrid grid(period);
  (void)grid.nextRelease(0);
  const std::uint64_t stalls = std::uint64_t{1} << 40;
  const std::uint64_t now = period + stalls * period + 7;
  const hal::GridRelease r = grid.nextRelease(now);
  EXPECT_EQ(r.missed, UINT32_MAX);
  EXPECT_GT(r.deadline, now);
  EXPECT_LE(r.deadline, now + period);
  EXPECT_EQ(r.deadline % period, 0U);  // still on the grid (t_0 = 0)
}

TEST(DeadlineGrid, ZeroPeriodIsReplacedByOne) {
  hal::DeadlineGrid grid(0);
  EXPECT_EQ(grid.period(), 1U);
  EXPECT_EQ(grid.nextRelease(10).deadline, 11U);
}

TEST(DeadlineGrid, UsableInConstantExpressions) {
  constexpr hal::GridRelease r = [] {
    hal::DeadlineGrid grid(10);
    (void)grid.nextRelease(0);
    return grid.nextRelease(35);  // released at 10; then 20 and 30 have passed
  }();
  static_assert(r.missed == 2U && r.deadline == 40U, "grid arithmetic at compile time");
  SUCCEED();
}
