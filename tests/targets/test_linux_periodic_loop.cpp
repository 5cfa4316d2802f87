// The Linux board's 1 kHz loop (hal/linux): absolute deadlines, overrun counting and the
// named overrun fault, checked deterministically with a simulated clock; plus a smoke run
// on the real CLOCK_MONOTONIC (lower bounds only: a loaded machine can only make it later)
// and the graceful real-time setup.
#include <gtest/gtest.h>

#include <cerrno>
#include <cstdint>
#include <vector>

#include "lwr/hal/linux/periodic_loop.hpp"

namespace rt = lwr::hal::linux_rt;

namespace {

constexpr std::int64_t kMs = 1'000'000;

// Simulated monotonic clock: sleeping jumps to the deadline plus a fixed wake latency.
class FakeClock final : public rt::MonotonicClock {
 public:
  std::int64_t t = 5 * kMs + 123;  // arbitrary, not on any grid
  std::int64_t wake_latency = 0;
  bool fail_sleep = false;
  std::int64_t nowNs() override { return t; }
  bool sleepUntilNs(std::int64_t deadline) override {
    if (fail_sleep) return false;
    if (t < deadline) t = deadline;
    t += wake_latency;
    return true;
  }
};

struct Script {
  FakeClock* clock = nullptr;
  std::vector<std::int64_t> step_ns;  // duration of step k (last value repeats)
  std::vector<rt::TickInfo> seen;
  std::vector<std::uint32_t> faults_seen;
};

bool scriptedStep(void* context, const rt::TickInfo& tick, std::uint32_t faults) {
  auto& s = *static_cast<Script*>(context);
  const std::size_t k = s.seen.size();
  s.seen.push_back(tick);
  s.faults_seen.push_back(faults);
  s.clock->t += s.step_ns[k < s.step_ns.size() ? k : s.step_ns.size() - 1];
  return true;
}

}  // namespace

TEST(LinuxPeriodicLoop, DeadlinesStayOnTheAbsoluteGrid) {
  FakeClock clock;
  clock.wake_latency = 40'000;  // 40 us of wake-up latency must not accumulate (absolute)
  Script s;
  s.clock = &clock;
  s.step_ns = {300'000};
  rt::LoopConfig config;
  config.max_ticks = 100;
  const std::int64_t t0 = clock.t;
  const rt::LoopStats stats = rt::runPeriodicLoop(clock, config, scriptedStep, &s);
  ASSERT_EQ(s.seen.size(), 100U);
  for (std::size_t k = 0; k < s.seen.size(); ++k) {
    EXPECT_EQ(s.seen[k].index, k);
    EXPECT_EQ(s.seen[k].deadline_ns, t0 + static_cast<std::int64_t>(k + 1) * kMs);
    EXPECT_EQ(s.seen[k].wake_ns, s.seen[k].deadline_ns + 40'000);
    EXPECT_EQ(s.seen[k].missed_before, 0U);
  }
  EXPECT_EQ(stats.ticks, 100U);
  EXPECT_EQ(stats.overruns, 0U);
  EXPECT_EQ(stats.missed_deadlines, 0U);
  EXPECT_EQ(stats.max_wake_latency_ns, 40'000);
  EXPECT_EQ(stats.max_step_ns, 300'000);
  EXPECT_EQ(stats.fault_flags, rt::kLoopFaultNone);
}

TEST(LinuxPeriodicLoop, OverrunSkipsMissedDeadlinesAndKeepsTheGrid) {
  FakeClock clock;
  Script s;
  s.clock = &clock;
  s.step_ns.assign(20, 200'000);
  s.step_ns[10] = 3'500'000;  // tick 10 takes 3.5 periods
  rt::LoopConfig config;
  config.max_ticks = 20;
  const std::int64_t t0 = clock.t;
  const rt::LoopStats stats = rt::runPeriodicLoop(clock, config, scriptedStep, &s);
  ASSERT_EQ(s.seen.size(), 20U);
  // Tick 10 released at t0 + 11 ms ends at t0 + 14.5 ms: the deadlines at 12, 13 and 14 ms
  // are missed and tick 11 starts on the grid at 15 ms.
  EXPECT_EQ(s.seen[10].deadline_ns, t0 + 11 * kMs);
  EXPECT_EQ(s.seen[11].missed_before, 3U);
  EXPECT_EQ(s.seen[11].deadline_ns, t0 + 15 * kMs);
  EXPECT_EQ(s.seen[12].deadline_ns, t0 + 16 * kMs);
  EXPECT_EQ(s.seen[12].missed_before, 0U);
  EXPECT_EQ(stats.overruns, 1U);
  EXPECT_EQ(stats.missed_deadlines, 3U);
  EXPECT_EQ(stats.max_consecutive_overruns, 1U);
  EXPECT_EQ(stats.max_step_ns, 3'500'000);
  EXPECT_EQ(stats.fault_flags, rt::kLoopFaultNone);  // one overrun is counted, not a fault
}

// The boundary of the shared convention (hal/deadline_grid.hpp: missed when now > deadline):
// a step of exactly one period ends ON the next deadline (on time); a step of exactly two
// periods has passed one deadline and ends on the following one, released at once.
TEST(LinuxPeriodicLoop, StepEndingExactlyOnADeadlineIsOnTime) {
  FakeClock clock;
  Script s;
  s.clock = &clock;
  s.step_ns = {kMs, 2 * kMs, 100'000};
  rt::LoopConfig config;
  config.max_ticks = 4;
  const std::int64_t t0 = clock.t;
  const rt::LoopStats stats = rt::runPeriodicLoop(clock, config, scriptedStep, &s);
  ASSERT_EQ(s.seen.size(), 4U);
  EXPECT_EQ(s.seen[1].missed_before, 0U);  // step 0 ended at 2 ms exactly
  EXPECT_EQ(s.seen[1].deadline_ns, t0 + 2 * kMs);
  EXPECT_EQ(s.seen[2].missed_before, 1U);  // step 1 ended at 4 ms: 3 ms passed, 4 ms is now
  EXPECT_EQ(s.seen[2].deadline_ns, t0 + 4 * kMs);
  EXPECT_EQ(s.seen[2].wake_ns, t0 + 4 * kMs);
  EXPECT_EQ(stats.overruns, 1U);
  EXPECT_EQ(stats.missed_deadlines, 1U);
}

TEST(LinuxPeriodicLoop, ConsecutiveOverrunsRaiseTheNamedFault) {
  FakeClock clock;
  Script s;
  s.clock = &clock;
  s.step_ns.assign(30, 100'000);
  for (std::size_t k = 5; k < 8; ++k) s.step_ns[k] = 1'200'000;  // three overruns in a row
  rt::LoopConfig config;
  config.max_ticks = 30;
  config.overrun_fault_threshold = 3;
  config.stop_on_fault = true;
  const rt::LoopStats stats = rt::runPeriodicLoop(clock, config, scriptedStep, &s);
  EXPECT_EQ(stats.overruns, 3U);
  EXPECT_EQ(stats.max_consecutive_overruns, 3U);
  EXPECT_EQ(stats.fault_flags, rt::kLoopFaultDeadlineOverrun);
  // Steps 0..7 ran; the fault is detected before step 8, which is not run.
  EXPECT_EQ(stats.ticks, 8U);
  ASSERT_EQ(s.faults_seen.size(), 8U);
  EXPECT_EQ(s.faults_seen[7], rt::kLoopFaultNone);  // step 7 saw two overruns, not yet a fault
}

TEST(LinuxPeriodicLoop, FaultIsReportedToTheStepWhenNotStopping) {
  FakeClock clock;
  Script s;
  s.clock = &clock;
  s.step_ns.assign(10, 100'000);
  for (std::size_t k = 2; k < 6; ++k) s.step_ns[k] = 1'500'000;
  rt::LoopConfig config;
  config.max_ticks = 10;
  config.overrun_fault_threshold = 2;
  const rt::LoopStats stats = rt::runPeriodicLoop(clock, config, scriptedStep, &s);
  EXPECT_EQ(stats.ticks, 10U);
  EXPECT_EQ(stats.overruns, 4U);
  EXPECT_EQ(s.faults_seen[3], rt::kLoopFaultNone);             // one overrun (step 2) so far
  EXPECT_EQ(s.faults_seen[4], rt::kLoopFaultDeadlineOverrun);  // after steps 2 and 3
  EXPECT_EQ(s.faults_seen[9], rt::kLoopFaultDeadlineOverrun);  // latched
}

TEST(LinuxPeriodicLoop, ClockErrorIsAFault) {
  FakeClock clock;
  clock.fail_sleep = true;
  Script s;
  s.clock = &clock;
  s.step_ns = {100'000};
  rt::LoopConfig config;
  config.max_ticks = 3;
  config.stop_on_fault = true;
  const rt::LoopStats stats = rt::runPeriodicLoop(clock, config, scriptedStep, &s);
  EXPECT_EQ(stats.fault_flags & rt::kLoopFaultClockError, rt::kLoopFaultClockError);
  EXPECT_EQ(stats.ticks, 0U);
}

TEST(LinuxPeriodicLoop, RealMonotonicClockSmoke) {
  rt::PosixMonotonicClock clock;
  struct Ctx {
    std::vector<rt::TickInfo> ticks;
  } ctx;
  ctx.ticks.reserve(64);
  rt::LoopConfig config;
  config.max_ticks = 50;
  config.overrun_fault_threshold = 1'000'000;  // a loaded CI machine may overrun: count only
  const std::int64_t t0 = clock.nowNs();
  const rt::LoopStats stats = rt::runPeriodicLoop(
      clock, config,
      [](void* c, const rt::TickInfo& t, std::uint32_t) {
        static_cast<Ctx*>(c)->ticks.push_back(t);
        return true;
      },
      &ctx);
  const std::int64_t elapsed = clock.nowNs() - t0;
  ASSERT_EQ(ctx.ticks.size(), 50U);
  EXPECT_FALSE(clock.failed());
  EXPECT_GE(elapsed, 50 * kMs);  // 50 absolute deadlines, 1 ms apart, after t0
  const std::int64_t first = ctx.ticks[0].deadline_ns;
  std::uint64_t skipped = 0;
  for (std::size_t k = 0; k < ctx.ticks.size(); ++k) {
    skipped += ctx.ticks[k].missed_before;
    EXPECT_GE(ctx.ticks[k].wake_ns, ctx.ticks[k].deadline_ns);  // never woken early
    EXPECT_EQ(ctx.ticks[k].deadline_ns - first,
              static_cast<std::int64_t>(k + skipped) * kMs);  // on the grid
  }
  EXPECT_EQ(skipped, stats.missed_deadlines);
  EXPECT_EQ(clock.failed(), false);
}

TEST(LinuxPeriodicLoop, RealtimeSetupIsGracefulWhenNotPermitted) {
  rt::RealtimeRequest request;
  request.fifo_priority = 10;  // low: this is a shared test machine
  const rt::RealtimeStatus status = rt::applyRealtime(request);
  if (!status.memory_locked) {
    EXPECT_NE(status.mlock_errno, 0);
  }
  if (status.fifo_granted) {
    EXPECT_EQ(status.fifo_priority, 10);
    EXPECT_EQ(status.sched_errno, 0);
  } else {
    EXPECT_TRUE(status.sched_errno == EPERM || status.sched_errno == ENOSYS ||
                status.sched_errno == EINVAL)
        << status.sched_errno;
  }
  rt::releaseRealtime();
  // The loop works whatever was granted.
  rt::PosixMonotonicClock clock;
  rt::LoopConfig config;
  config.max_ticks = 5;
  const rt::LoopStats stats = rt::runPeriodicLoop(
      clock, config, [](void*, const rt::TickInfo&, std::uint32_t) { return true; }, nullptr);
  EXPECT_EQ(stats.ticks, 5U);
}
