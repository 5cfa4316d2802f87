// The absolute deadline grid of a periodic tick, shared by every HAL backend (the Linux
// board counts CLOCK_MONOTONIC nanoseconds, the Cortex-M7 board counts timer ticks):
//
//   t_k = t_0 + k * period,   k = 1, 2, ...   (t_0: the time of the first request)
//
// A late tick never shifts the grid: the deadlines already passed are counted as missed
// and skipped, and the tick waits for the next grid point that has not passed.
//
// ONE comparison convention: a deadline d has PASSED (is missed) at time `now` exactly
// when now > d. A tick that starts at its deadline to the unit is on time.
//
// Overflow: times are unsigned integers in the backend's unit, below 2^63 (292 years in
// nanoseconds). No intermediate value exceeds now + period; the missed count of one
// request saturates at UINT32_MAX. Portable, no heap, constexpr.
#pragma once

#include <cstdint>

namespace lwr::hal {

// The grid point a tick waits for and what was skipped to reach it.
struct GridRelease {
  std::uint64_t deadline = 0;  // the grid point to wait for (>= now on entry)
  std::uint32_t missed = 0;    // grid points that had passed on entry (skipped)
};

// The convention, stated once: has `deadline` passed at `now`?
constexpr bool deadlinePassed(std::uint64_t deadline, std::uint64_t now) { return now > deadline; }

// Number of grid points deadline, deadline + period, ... that have passed at `now`
// (deadlinePassed of each), i.e. ceil((now - deadline) / period) when now > deadline.
constexpr std::uint64_t passedGridPoints(std::uint64_t deadline, std::uint64_t now,
                                         std::uint64_t period) {
  return deadlinePassed(deadline, now) ? (now - deadline - 1u) / period + 1u : 0u;
}

class DeadlineGrid {
 public:
  // period in the backend's unit; 0 is replaced by 1 (a grid needs a positive step).
  explicit constexpr DeadlineGrid(std::uint64_t period) : period_(period > 0u ? period : 1u) {}

  // The next grid point to wait for. The first call starts the grid at t_0 = now.
  constexpr GridRelease nextRelease(std::uint64_t now) {
    if (!started_) {
      started_ = true;
      origin_ = now;
      next_ = now + period_;
    }
    GridRelease release;
    const std::uint64_t passed = passedGridPoints(next_, now, period_);
    next_ += passed * period_;  // <= now + period - 1: see the overflow note
    release.missed = passed > UINT32_MAX ? UINT32_MAX : static_cast<std::uint32_t>(passed);
    release.deadline = next_;
    next_ += period_;
    return release;
  }

  [[nodiscard]] constexpr std::uint64_t period() const { return period_; }
  [[nodiscard]] constexpr std::uint64_t origin() const { return origin_; }
  [[nodiscard]] constexpr bool started() const { return started_; }
  // The grid point after the last release (what the next request starts from).
  [[nodiscard]] constexpr std::uint64_t upcomingDeadline() const { return next_; }

 private:
  std::uint64_t period_;
  std::uint64_t origin_ = 0;
  std::uint64_t next_ = 0;
  bool started_ = false;
};

}  // namespace lwr::hal
