// 1 kHz loop on absolute deadlines (see periodic_loop.hpp).
#include "lwr/hal/linux/periodic_loop.hpp"

#include <sched.h>
#include <sys/mman.h>
#include <time.h>

#include <cerrno>

namespace lwr::hal::linux_rt {
namespace {

constexpr std::int64_t kNsPerS = 1'000'000'000;

// CLOCK_MONOTONIC is never negative; a failed read (0) or a negative fake stays at 0.
std::uint64_t toGridTime(std::int64_t now_ns) {
  return now_ns > 0 ? static_cast<std::uint64_t>(now_ns) : 0u;
}

}  // namespace

std::int64_t PosixMonotonicClock::nowNs() {
  timespec ts{};
  if (clock_gettime(CLOCK_MONOTONIC, &ts) != 0) {
    failed_ = true;
    return 0;
  }
  const std::int64_t seconds = ts.tv_sec;  // time_t is 64-bit on the supported Linux targets
  return seconds * kNsPerS + ts.tv_nsec;
}

bool PosixMonotonicClock::sleepUntilNs(std::int64_t deadline_ns) {
  timespec ts{};
  ts.tv_sec = deadline_ns / kNsPerS;
  ts.tv_nsec = deadline_ns % kNsPerS;
  for (;;) {
    const int rc = clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
    if (rc == 0) return true;
    if (rc != EINTR) {  // absolute sleep: simply retry after a signal
      failed_ = true;
      return false;
    }
  }
}

RealtimeStatus applyRealtime(const RealtimeRequest& request) {
  RealtimeStatus status;
  if (request.lock_memory) {
    if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
      status.memory_locked = true;
    } else {
      status.mlock_errno = errno;
    }
  }
  if (request.fifo) {
    sched_param param{};
    const int lo = sched_get_priority_min(SCHED_FIFO);
    const int hi = sched_get_priority_max(SCHED_FIFO);
    int prio = request.fifo_priority;
    prio = prio < lo ? lo : (prio > hi ? hi : prio);
    param.sched_priority = prio;
    if (sched_setscheduler(0, SCHED_FIFO, &param) == 0) {
      status.fifo_granted = true;
      status.fifo_priority = prio;
    } else {
      status.sched_errno = errno;
    }
  }
  return status;
}

void releaseRealtime() {
  (void)munlockall();
  sched_param param{};
  param.sched_priority = 0;
  (void)sched_setscheduler(0, SCHED_OTHER, &param);
}

PeriodicTickSource::PeriodicTickSource(MonotonicClock& clock, std::int64_t period_ns)
    : clock_(clock),
      period_ns_(period_ns > 0 ? period_ns : 1'000'000),
      grid_(static_cast<std::uint64_t>(period_ns_)) {}

hal::HalStatus PeriodicTickSource::waitNextTick(std::uint32_t& missed_ticks) {
  const hal::GridRelease release = grid_.nextRelease(toGridTime(clock_.nowNs()));
  last_.index = started_ ? last_.index + 1 : 0;
  started_ = true;
  missed_ticks = release.missed;
  const std::int64_t deadline_ns = static_cast<std::int64_t>(release.deadline);
  const bool slept = clock_.sleepUntilNs(deadline_ns);
  last_.deadline_ns = deadline_ns;
  last_.wake_ns = clock_.nowNs();
  last_.missed_before = missed_ticks;
  return slept ? hal::HalStatus::kOk : hal::HalStatus::kHardwareFault;
}

double PeriodicTickSource::nowSeconds() const {
  return static_cast<double>(clock_.nowNs()) / static_cast<double>(kNsPerS);
}

LoopStats runPeriodicLoop(MonotonicClock& clock, const LoopConfig& config, StepFunction step,
                          void* context) {
  LoopStats stats;
  PeriodicTickSource ticks(clock, config.period_ns);
  std::uint32_t consecutive = 0;
  for (;;) {
    if (config.max_ticks != 0 && stats.ticks >= config.max_ticks) break;
    std::uint32_t missed = 0;
    if (ticks.waitNextTick(missed) != hal::HalStatus::kOk) {
      stats.fault_flags |= kLoopFaultClockError;
    }
    // `missed` belongs to the previous step: it ran past its next deadline.
    if (missed > 0) {
      ++stats.overruns;
      stats.missed_deadlines += missed;
      ++consecutive;
      if (consecutive > stats.max_consecutive_overruns)
        stats.max_consecutive_overruns = consecutive;
      if (consecutive >= config.overrun_fault_threshold) {
        stats.fault_flags |= kLoopFaultDeadlineOverrun;
      }
    } else if (stats.ticks > 0) {
      consecutive = 0;
    }
    const TickInfo& tick = ticks.lastTick();
    const std::int64_t latency = tick.wake_ns - tick.deadline_ns;
    if (latency > stats.max_wake_latency_ns) stats.max_wake_latency_ns = latency;
    if (config.stop_on_fault && stats.fault_flags != kLoopFaultNone) break;

    const bool keep_going = step(context, tick, stats.fault_flags);
    ++stats.ticks;
    const std::int64_t duration = clock.nowNs() - tick.wake_ns;
    if (duration > stats.max_step_ns) stats.max_step_ns = duration;
    if (!keep_going) break;
  }
  return stats;
}

}  // namespace lwr::hal::linux_rt
