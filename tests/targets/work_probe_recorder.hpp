// The tick certificate's measurements on the Cortex-M7 image (docs/targets.md §4, "Tick
// certificate"): called from the image's lwr::qp::workProbe, it times every unit of work of
// every real solve with the emulator's instruction counter and splits each tick into
//   outside   the step minus its solves (inputs, dynamics, rows, selection, report);
//   head      a solve's start up to its first unit (validation, set-up);
//   units     each charged unit up to the next event: must stay within its price;
//   refusal   from the first unit the budget refused to the solve's end (the glue that
//             still runs: one constraint selection, the clean-up);
//   tail      a solve's end (multipliers, best point, warm start) up to its return.
// The certified bound of a tick is then
//   outside_max + (head + refusal + tail of the tracking solve)
//   + (head + refusal + tail of the retreat solve)
//   + the tick's work budget (qp::controllerSettings: by energy variant),
// because the meter charges the tick's units at most that budget in all and each unit
// costs at most its price (checked here on every unit of every replayed solve). The terms
// are kept apart for the two budget classes (the paper's row / no row, and the cones).
#pragma once

#include <cstdint>

#include "lwr/control/controller_config.hpp"
#include "lwr/qp/instantiations.hpp"
#include "lwr/qp/work_meter.hpp"

#if defined(LWR_TARGET_CORTEX_M7)
#include "lwr/hal/cortex_m7/board.hpp"
#endif

namespace lwr::targets {

// Solves per tick: the tracking QP and, when its point is rejected, the retreat QP
// (controller_select.cpp); no other call of qp::solve is in the step.
inline constexpr int kMaxSolvesPerTick = 2;
// The emulator's counter resolution (board.hpp): each reading may be this much late.
inline constexpr std::uint64_t kCounterResolution = 40;

inline constexpr int kUnits = qp::kNumWorkUnits;
inline constexpr int kSizes = qp::price::kSizes;
inline constexpr const char* kUnitNames[kUnits] = {"step", "rebuild_add", "rebuild_drop",
                                                   "evaluation", "assessment"};

// Longest timed unit of each kind and working-set size (0: none timed), its price, and
// the units whose time reached their price.
struct UnitMaxima {
  std::uint64_t max[kUnits][kSizes] = {};
  std::uint64_t count[kUnits][kSizes] = {};
  std::uint64_t over_price = 0;
  std::uint64_t units = 0;
};

// The certificate's classes: the tick budget (qp::controllerSettings) and what runs outside
// the solves differ between them.
inline constexpr int kCertificateClasses = 3;
inline constexpr int kClassWholeArm = 2;

struct CertificateTotals {
  UnitMaxima units;
  std::uint64_t head_max[kMaxSolvesPerTick] = {}, tail_max[kMaxSolvesPerTick] = {};
  std::uint64_t refusal_max[kMaxSolvesPerTick] = {};
  std::uint64_t outside_max = 0, outside_max_tick = 0, worst_step = 0, worst_step_tick = 0;
  std::uint64_t solves = 0, max_solves_in_tick = 0;
  std::uint64_t max_tick_work = 0;  // charged prices of one tick, both solves
  std::uint64_t ticks = 0;
};

class WorkProbeRecorder {
 public:
  static WorkProbeRecorder& instance() {
    static WorkProbeRecorder r;
    return r;
  }
  static void probe(int unit_or_event, int size, int price) {
    instance().onEvent(unit_or_event, size, price);
  }

  // Budget class of the ticks that follow (0: signed row or none, 1: cone variants, 2: the
  // signed row with the whole-arm rows, kCertificateClasses).
  void setClass(int c) { cls_ = c >= 0 && c < kCertificateClasses ? c : 0; }
  void tickBegin() {
    solve_instructions_ = 0;
    solves_in_tick_ = 0;
    tick_work_ = 0;
  }
  // After the step: its whole instruction count and its index in the bundle.
  void tickEnd(std::uint64_t step_instructions, std::uint64_t global_tick) {
    CertificateTotals& t = t_[cls_];
    t.ticks += 1;
    const std::uint64_t outside =
        step_instructions > solve_instructions_ ? step_instructions - solve_instructions_ : 0;
    if (outside > t.outside_max) t.outside_max_tick = global_tick;
    keepMax(t.outside_max, outside);
    if (step_instructions > t.worst_step) t.worst_step_tick = global_tick;
    keepMax(t.worst_step, step_instructions);
    keepMax(t.max_solves_in_tick, solves_in_tick_);
    keepMax(t.max_tick_work, tick_work_);
  }
  const CertificateTotals& totals(int c) const {
    return t_[c >= 0 && c < kCertificateClasses ? c : 0];
  }

 private:
  static constexpr int kNone = -10, kHead = -11, kTail = -12, kRefusal = -13;

  static std::uint64_t now() {
#if defined(LWR_TARGET_CORTEX_M7)
    return lwr::hal::cortex_m7::instructionsNow();
#else
    return 0;
#endif
  }
  static void keepMax(std::uint64_t& acc, std::uint64_t v) { acc = v > acc ? v : acc; }

  // The segment from the previous event to `at` belonged to open_ (the head or a unit).
  int solveIndex() const {
    return solves_in_tick_ < kMaxSolvesPerTick ? static_cast<int>(solves_in_tick_)
                                               : kMaxSolvesPerTick - 1;
  }
  void closeSegment(std::uint64_t at) {
    CertificateTotals& t = t_[cls_];
    const std::uint64_t seg = at - t_open_;
    if (open_ == kHead) keepMax(t.head_max[solveIndex()], seg);
    if (open_ == kRefusal) keepMax(t.refusal_max[solveIndex()], seg);
    if (open_ < 0 || open_ >= kUnits) return;
    const int k = open_size_ < 0 ? 0 : (open_size_ >= kSizes ? kSizes - 1 : open_size_);
    t.units.units += 1;
    t.units.count[open_][k] += 1;
    keepMax(t.units.max[open_][k], seg);
    // Each reading may be late by one resolution: the unit took at most seg + resolution.
    if (seg + kCounterResolution > static_cast<std::uint64_t>(open_price_)) t.units.over_price += 1;
  }

  void onEvent(int e, int size, int price) {
    const std::uint64_t at = now();
    if (e == qp::kWorkSolveBegin) {
      solve_begin_ = at;
      open_ = kHead;
    } else if (e == qp::kWorkRefused) {
      closeSegment(at);
      open_ = kRefusal;
    } else if (e == qp::kWorkSolveEnd) {
      closeSegment(at);
      open_ = kTail;
    } else if (e == qp::kWorkSolveReturn) {
      if (open_ == kTail) keepMax(t_[cls_].tail_max[solveIndex()], at - t_open_);
      solve_instructions_ += at - solve_begin_;
      solves_in_tick_ += 1;
      t_[cls_].solves += 1;
      open_ = kNone;
    } else {
      closeSegment(at);
      open_ = e;
      open_size_ = size;
      open_price_ = price;
      tick_work_ += static_cast<std::uint64_t>(price);
    }
    t_open_ = at;
  }

  CertificateTotals t_[kCertificateClasses];
  int cls_ = 0;
  int open_ = kNone, open_size_ = 0, open_price_ = 0;
  std::uint64_t t_open_ = 0, solve_begin_ = 0, solve_instructions_ = 0;
  std::uint64_t solves_in_tick_ = 0, tick_work_ = 0;
};

// The work budget of a budget class (0: the signed row or none, 1: the cone variants, 2: the
// signed row with the whole-arm rows).
inline std::uint64_t tickWork(int cls) {
  return static_cast<std::uint64_t>(qp::controllerSettings(cls == 1, cls == 2).max_work);
}

// The class of a configuration.
inline int certificateClass(const control::ControllerConfig& cfg) {
  if (control::isConeVariant(cfg.energy.variant)) return 1;
  return cfg.whole_arm.enabled ? kClassWholeArm : 0;
}

// Each measured term (outside, and head, refusal, tail of each solve) may be read late by
// one counter resolution.
inline constexpr std::uint64_t kBoundResolutionTerm =
    (1 + 3 * kMaxSolvesPerTick) * kCounterResolution;

// outside_max + the heads, refusals and tails of both solves + the tick's work budget + the
// counter's resolution on each measured term.
inline std::uint64_t certifiedBound(const CertificateTotals& t, int cls) {
  std::uint64_t frames = 0;
  for (int i = 0; i < kMaxSolvesPerTick; ++i)
    frames += t.head_max[i] + t.refusal_max[i] + t.tail_max[i];
  return t.outside_max + frames + tickWork(cls) + kBoundResolutionTerm;
}

}  // namespace lwr::targets
