// The 1 kHz periodic loop of the Linux control board (PREEMPT_RT, docs/architecture.md §3-4).
//
// - Absolute deadlines: t_k = t_0 + k * period (hal/deadline_grid.hpp, shared with the
//   Cortex-M7 board), slept to with clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME); a late
//   tick never shifts the grid.
// - A step that runs past the next deadline is an overrun: the deadlines it covered
//   (deadlinePassed: now > deadline) are counted as missed and skipped (the loop waits for
//   the next future grid point instead of bursting to catch up), and
//   `overrun_fault_threshold` consecutive overruns raise the named fault
//   kLoopFaultDeadlineOverrun (the application loop's own overrun count then commands the
//   safe stop, lwr/app/application_loop.hpp).
// - Real-time setup (SCHED_FIFO, mlockall) is requested and reported; when not permitted
//   (no CAP_SYS_NICE / RLIMIT_MEMLOCK, e.g. under qemu-aarch64 or in CI) the loop still
//   runs with the normal scheduler and says so.
//
// The clock is an interface so the deadline/overrun logic is tested deterministically
// with a simulated clock (tests/targets/test_linux_periodic_loop.cpp).
#pragma once

#include <cstdint>

#include "lwr/hal/deadline_grid.hpp"
#include "lwr/hal/interfaces.hpp"

namespace lwr::hal::linux_rt {

// Named faults of the loop (bit set, reported in LoopStats::fault_flags).
enum LoopFault : std::uint32_t {
  kLoopFaultNone = 0,
  kLoopFaultDeadlineOverrun = 1U << 0,  // >= threshold consecutive overrunning ticks
  kLoopFaultClockError = 1U << 1,       // clock_gettime / clock_nanosleep failed
};

// Monotonic time source, nanoseconds.
class MonotonicClock {
 public:
  [[nodiscard]] virtual std::int64_t nowNs() = 0;
  // Sleeps until the absolute time `deadline_ns` (returns at once if it has passed).
  // Returns false on a clock error.
  [[nodiscard]] virtual bool sleepUntilNs(std::int64_t deadline_ns) = 0;

 protected:
  ~MonotonicClock() = default;
};

// CLOCK_MONOTONIC with clock_nanosleep(TIMER_ABSTIME), retried on EINTR.
class PosixMonotonicClock final : public MonotonicClock {
 public:
  [[nodiscard]] std::int64_t nowNs() override;
  [[nodiscard]] bool sleepUntilNs(std::int64_t deadline_ns) override;
  [[nodiscard]] bool failed() const { return failed_; }

 private:
  bool failed_ = false;
};

struct RealtimeRequest {
  bool lock_memory = true;  // mlockall(MCL_CURRENT | MCL_FUTURE): no page faults in the loop
  bool fifo = true;         // SCHED_FIFO for the calling thread
  int fifo_priority = 80;   // 1..99; PREEMPT_RT IRQ threads run at 50
};

struct RealtimeStatus {
  bool memory_locked = false;
  bool fifo_granted = false;
  int fifo_priority = 0;
  int mlock_errno = 0;  // 0 when granted or not requested (EPERM/ENOMEM: not permitted)
  int sched_errno = 0;  // 0 when granted or not requested (EPERM: not permitted)
};

// Requests the real-time settings; never fails hard (the status says what was granted).
[[nodiscard]] RealtimeStatus applyRealtime(const RealtimeRequest& request);
// Undoes mlockall and returns the thread to SCHED_OTHER (tests, orderly shutdown).
void releaseRealtime();

struct TickInfo {
  std::uint64_t index = 0;          // 0, 1, 2, ... (ticks actually run)
  std::int64_t deadline_ns = 0;     // the grid point this tick was released at
  std::int64_t wake_ns = 0;         // when it actually started (>= deadline_ns)
  std::uint32_t missed_before = 0;  // deadlines skipped just before this tick (overrun)
};

struct LoopStats {
  std::uint64_t ticks = 0;             // steps run
  std::uint64_t overruns = 0;          // steps that ran past the next deadline
  std::uint64_t missed_deadlines = 0;  // grid points skipped because of overruns
  std::uint32_t max_consecutive_overruns = 0;
  std::int64_t max_wake_latency_ns = 0;  // wake_ns - deadline_ns, worst
  std::int64_t max_step_ns = 0;          // step duration, worst
  std::uint32_t fault_flags = kLoopFaultNone;
};

// Absolute-deadline tick source; also usable on its own through hal::TickSource.
class PeriodicTickSource final : public hal::TickSource {
 public:
  explicit PeriodicTickSource(MonotonicClock& clock, std::int64_t period_ns = 1'000'000);
  // Waits for the next grid deadline; `missed_ticks` = deadlines already passed on entry.
  [[nodiscard]] hal::HalStatus waitNextTick(std::uint32_t& missed_ticks) override;
  [[nodiscard]] double nowSeconds() const override;
  // The last tick's details (valid after waitNextTick()).
  [[nodiscard]] const TickInfo& lastTick() const { return last_; }
  [[nodiscard]] std::int64_t periodNs() const { return period_ns_; }

 private:
  MonotonicClock& clock_;
  std::int64_t period_ns_;
  hal::DeadlineGrid grid_;  // t_k = t_0 + k * period_ns, the shared convention
  bool started_ = false;
  TickInfo last_{};
};

struct LoopConfig {
  std::int64_t period_ns = 1'000'000;         // 1 kHz
  std::uint64_t max_ticks = 0;                // 0: until the step returns false
  std::uint32_t overrun_fault_threshold = 3;  // consecutive overruns -> kLoopFaultDeadlineOverrun
  bool stop_on_fault = false;                 // leave the loop when a fault is raised
};

// One step of the application: called once per tick; returns false to stop the loop.
// A plain function pointer plus context (no std::function: nothing may allocate).
using StepFunction = bool (*)(void* context, const TickInfo& tick, std::uint32_t fault_flags);

// Runs `step` on the 1 kHz grid of `clock` and returns the loop statistics.
[[nodiscard]] LoopStats runPeriodicLoop(MonotonicClock& clock, const LoopConfig& config,
                                        StepFunction step, void* context);

}  // namespace lwr::hal::linux_rt
