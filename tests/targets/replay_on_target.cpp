// Replay equivalence: feeds the inputs of a replay pack to the controller built for THIS
// target and compares every tick with the host's outputs: torques within 1e-9 relative (to
// max(1 N.m, |tau|_inf)), status word and fault flags exactly. On the host build the same
// program must reproduce the pack bit for bit (it is the same code and the same
// arithmetic). On the Cortex-M7 image every step is also counted (QEMU -icount:
// instructions) against the 320 000 budget.
//
//   target_replay PACK [MIN_BINDING_TICKS [stop | MIN_FOUR_ROW_TICKS]]
//     A simulator trace (replay_pack.cpp). Coverage of the window (the replay must
//     exercise the energy constraint): at least MIN_BINDING_TICKS ticks where the energy
//     constraint binds at the applied torque (StepReport::constraint_binding, eq. 10/14),
//     with "stop" the end-effector comes to rest at d_safe (min d within
//     [d_safe - 2 mm, d_safe + 5 mm], the scenario E stop), and with a number at least
//     that many ticks with 4 or more energy rows in the QP (the tool's and the links',
//     docs/controller.md "Whole-arm rows": scenario F).
//   target_replay BUNDLE [budget | equivalence | certificate]
//     Many short sequences, each with its own configuration (replay_format.hpp "bundle",
//     written by budget_search.cpp): the controller is configured afresh for each. With
//     "budget" (default) the M7 image also fails when a step exceeds 320 000
//     instructions; "equivalence" checks the outputs only; "certificate" (M7 image) also
//     times every unit of work of every solve (work_probe_recorder.hpp), prints the terms
//     of the certified tick bound and fails when a unit exceeds its price, a bound exceeds
//     its limit (160 000 instructions for every class: the signed energy row with or
//     without the whole-arm rows, and the cones) or a step exceeds its bound.
// The M7 image reports instructions worst/median/p99 over all ticks (and over the binding
// ticks and the ticks with 4 or more energy rows). Exit 77 = pack missing (CTest: skipped, or
// failed when configured with CI=true).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "harness/target_test.hpp"
#include "replay_format.hpp"
#include "work_probe_recorder.hpp"

#if defined(LWR_TARGET_CORTEX_M7)
#include "lwr/hal/cortex_m7/board.hpp"
#else
#include <cstdio>
#endif

namespace {

namespace tgt = lwr::targets;
constexpr int kSkip = 77;
constexpr double kRelTolerance = 1e-9;
constexpr std::uint64_t kBudgetInstructions = 320'000;
// The certified bound's limit: half of the 1 ms tick at 480 MHz and 1.5 cycles an
// instruction, the other half for I/O and the board (docs/targets.md §4, "Tick certificate").
constexpr std::uint64_t kCertifiedBoundLimit = 160'000;
bool g_certificate = false;
constexpr int kMaxSamples = 20000;
constexpr int kMaxPacks = 8192;

lwr::control::Controller g_ctrl;
lwr::control::ControllerConfig g_cfg;
lwr::control::TrajectoryParams g_traj;
lwr::hal::TorqueCommandMsg g_cmd;
lwr::control::StepReport g_report;
double g_config[tgt::kMaxConfigDoubles];
double g_record[tgt::kReplayFields];
[[maybe_unused]] std::uint32_t g_samples[kMaxSamples];
[[maybe_unused]] std::uint32_t g_four_row_samples[kMaxSamples];
constexpr int kFourRows = 4;
[[maybe_unused]] std::uint32_t g_binding_samples[kMaxSamples];
[[maybe_unused]] std::uint32_t g_pack_max[kMaxPacks];  // worst step of each pack of a bundle

// Decimal integer without strtol (newlib's needs reentrancy state); -1 if not a number.
int parseCount(const char* s) {
  if (s == nullptr || *s == '\0') return -1;
  long v = 0;
  for (int i = 0; i < 9 && s[i] != '\0'; ++i) {
    if (s[i] < '0' || s[i] > '9') return -1;
    v = v * 10 + (s[i] - '0');
  }
  return static_cast<int>(v);
}

#if defined(LWR_TARGET_CORTEX_M7)
using File = int;
bool openPack(const char* path, File& f) {
  f = lwr::hal::cortex_m7::fileOpen(path, lwr::hal::cortex_m7::FileMode::kReadBinary);
  return f >= 0;
}
bool readAll(File f, void* buf, std::size_t n) {
  return lwr::hal::cortex_m7::fileRead(f, buf, n) == static_cast<int>(n);
}
void closePack(File f) { (void)lwr::hal::cortex_m7::fileClose(f); }
#else
using File = std::FILE*;
bool openPack(const char* path, File& f) {
  f = std::fopen(path, "rb");
  return f != nullptr;
}
bool readAll(File f, void* buf, std::size_t n) { return std::fread(buf, 1, n, f) == n; }
void closePack(File f) { std::fclose(f); }
#endif

// Everything measured over the replayed ticks (all packs of a bundle together).
struct Totals {
  std::uint32_t ticks = 0;
  double max_rel = 0.0;
  std::uint32_t worst_tick = 0, status_mismatch = 0, fault_mismatch = 0, bitwise_equal = 0;
  std::uint32_t torque_mismatch = 0;  // ticks beyond kRelTolerance
  std::uint32_t binding_ticks = 0, applies_ticks = 0;
  std::uint32_t four_row_ticks = 0;  // >= kFourRows energy rows in the QP
  double min_d_m = 1e300;
  std::uint32_t min_d_tick = 0;
  std::uint32_t first_mismatch_tick = 0xFFFFFFFFU;
  std::uint64_t max_instructions = 0, max_binding_instructions = 0;
  std::uint64_t max_four_row_instructions = 0;
  std::uint32_t max_instructions_tick = 0;
  std::uint32_t over_budget_ticks = 0;
  int samples = 0, binding_samples = 0, four_row_samples = 0;
  int packs = 0;
  std::uint32_t worst_pack = 0;
  int printed_mismatches = 0;
};

constexpr int kMaxPrintedMismatches = 12;

// Where host and target part: tick, pack, expected and got (status word = mode, solver
// status, iterations: fault_flags.hpp packStatusWord).
void printMismatch(const tgt::ReplayTick& tick, double rel, const Totals& t) {
  lwr::tt::print("mismatch at tick ");
  lwr::tt::printUint(t.ticks);
  lwr::tt::print(" (pack ");
  lwr::tt::printInt(t.packs);
  lwr::tt::print("): status host ");
  lwr::tt::printUint(tick.status_word);
  lwr::tt::print(" here ");
  lwr::tt::printUint(g_cmd.status_word);
  lwr::tt::print(", faults host ");
  lwr::tt::printUint(tick.fault_flags);
  lwr::tt::print(" here ");
  lwr::tt::printUint(g_cmd.fault_flags);
  lwr::tt::print(", rel torque diff ");
  lwr::tt::printDouble(rel, 4);
  lwr::tt::print(", solver iterations ");
  lwr::tt::printInt(g_report.iterations);
  lwr::tt::print(", rounds ");
  lwr::tt::printInt(g_ctrl.lastSolution().outer_iterations);
  lwr::tt::print(", retreat iterations ");
  lwr::tt::printInt(g_report.retreat_iterations);
  lwr::tt::newline();
}

// One controller step, counted on the M7 (0 elsewhere).
std::uint64_t countedStep(const tgt::ReplayTick& tick, [[maybe_unused]] std::uint64_t index) {
#if defined(LWR_TARGET_CORTEX_M7)
  if (g_certificate) tgt::WorkProbeRecorder::instance().tickBegin();
  const std::uint64_t t0 = lwr::hal::cortex_m7::instructionsNow();
  g_ctrl.step(tick.js, tick.ob, tick.now_s, g_cmd, g_report);
  const std::uint64_t n = lwr::hal::cortex_m7::instructionsNow() - t0;
  if (g_certificate) tgt::WorkProbeRecorder::instance().tickEnd(n, index);
  return n;
#else
  g_ctrl.step(tick.js, tick.ob, tick.now_s, g_cmd, g_report);
  return 0;
#endif
}

// Energy rows in this tick's QP: the tool's (eq. 14) and the links' (docs/controller.md
// "Whole-arm rows").
int energyRows(const lwr::control::StepReport& r) {
  return (r.constraint_applies ? 1 : 0) + r.arm_rows;
}

[[maybe_unused]] void recordInstructions(std::uint64_t n, Totals& t) {
  if (n > t.max_instructions) {
    t.max_instructions = n;
    t.max_instructions_tick = t.ticks;
  }
  t.over_budget_ticks += n > kBudgetInstructions ? 1U : 0U;
  if (t.samples < kMaxSamples) g_samples[t.samples++] = static_cast<std::uint32_t>(n);
  if (g_report.constraint_binding) {
    t.max_binding_instructions = std::max(t.max_binding_instructions, n);
    if (t.binding_samples < kMaxSamples) {
      g_binding_samples[t.binding_samples++] = static_cast<std::uint32_t>(n);
    }
  }
  if (energyRows(g_report) >= kFourRows) {
    t.max_four_row_instructions = std::max(t.max_four_row_instructions, n);
    if (t.four_row_samples < kMaxSamples) {
      g_four_row_samples[t.four_row_samples++] = static_cast<std::uint32_t>(n);
    }
  }
}

void compareTick(const tgt::ReplayTick& tick, Totals& t) {
  t.binding_ticks += g_report.constraint_binding ? 1U : 0U;
  t.applies_ticks += g_report.constraint_applies ? 1U : 0U;
  t.four_row_ticks += energyRows(g_report) >= kFourRows ? 1U : 0U;
  if (g_report.obstacle_known && g_report.d_m < t.min_d_m) {
    t.min_d_m = g_report.d_m;
    t.min_d_tick = t.ticks;
  }
  const double scale = std::max(1.0, tick.tau_Nm.cwiseAbs().maxCoeff());
  const double rel = (g_cmd.tau_Nm - tick.tau_Nm).cwiseAbs().maxCoeff() / scale;
  if (!(rel <= t.max_rel)) {  // NaN-safe: a NaN difference becomes the worst
    t.max_rel = std::isnan(rel) ? 1e300 : rel;
    t.worst_tick = t.ticks;
  }
  t.bitwise_equal += std::memcmp(g_cmd.tau_Nm.data(), tick.tau_Nm.data(), sizeof(double) * 7) == 0;
  const bool status_differs = g_cmd.status_word != tick.status_word;
  const bool faults_differ = g_cmd.fault_flags != tick.fault_flags;
  t.torque_mismatch += rel <= kRelTolerance ? 0U : 1U;
  t.status_mismatch += status_differs ? 1U : 0U;
  t.fault_mismatch += faults_differ ? 1U : 0U;
  const bool mismatch = status_differs || faults_differ || !(rel <= kRelTolerance);
  if (mismatch && t.first_mismatch_tick == 0xFFFFFFFFU) t.first_mismatch_tick = t.ticks;
  if (mismatch && t.printed_mismatches < kMaxPrintedMismatches) {
    ++t.printed_mismatches;
    printMismatch(tick, rel, t);
  }
}

// Reads one pack (header, configuration, ticks) from the current position of `f`,
// configures the controller with its configuration and replays its ticks.
bool replayPack(File f, Totals& t) {
  std::uint32_t head[4] = {};
  if (!LWR_TT_CHECK(readAll(f, head, sizeof head))) return false;
  if (!LWR_TT_CHECK(head[0] == tgt::kReplayMagic && head[1] == tgt::kReplayVersion)) return false;
  const int n_config = static_cast<int>(head[2]);
  if (!LWR_TT_CHECK(n_config <= tgt::kMaxConfigDoubles)) return false;
  if (!LWR_TT_CHECK(readAll(f, g_config, sizeof(double) * static_cast<std::size_t>(n_config)))) {
    return false;
  }
  tgt::ConfigReader reader{g_config, n_config};
  tgt::visitConfig(reader, g_cfg, g_traj);
  LWR_TT_CHECK(!reader.overrun && reader.n == n_config);  // same field list on both sides
  LWR_TT_CHECK(lwr::ok(g_ctrl.configure(g_cfg, g_traj)));
  tgt::WorkProbeRecorder::instance().setClass(tgt::certificateClass(g_cfg));
  tgt::ReplayTick tick;
  std::uint64_t pack_max = 0;
  const std::uint64_t max_before = t.max_instructions;
  for (std::uint32_t k = 0; k < head[3]; ++k) {
    if (!LWR_TT_CHECK(readAll(f, g_record, sizeof g_record))) return false;
    tgt::decodeTick(g_record, tick);
    const std::uint64_t n = countedStep(tick, t.ticks);
#if defined(LWR_TARGET_CORTEX_M7)
    recordInstructions(n, t);
#endif
    pack_max = std::max(pack_max, n);
    compareTick(tick, t);
    ++t.ticks;
  }
  if (pack_max > max_before) t.worst_pack = static_cast<std::uint32_t>(t.packs);
  if (t.packs < kMaxPacks) g_pack_max[t.packs] = static_cast<std::uint32_t>(pack_max);
  ++t.packs;
  return true;
}

void reportTotals(const Totals& t) {
  lwr::tt::metricUint("replay_ticks", t.ticks);
  lwr::tt::metric("replay_max_rel_torque_diff", t.max_rel);
  lwr::tt::metricUint("replay_worst_tick", t.worst_tick);
  lwr::tt::metricUint("replay_bitwise_equal_ticks", t.bitwise_equal);
  lwr::tt::metricUint("replay_torque_mismatches", t.torque_mismatch);
  lwr::tt::metricUint("replay_status_mismatches", t.status_mismatch);
  lwr::tt::metricUint("replay_fault_mismatches", t.fault_mismatch);
  if (t.first_mismatch_tick != 0xFFFFFFFFU) {
    lwr::tt::metricUint("replay_first_mismatch_tick", t.first_mismatch_tick);
  }
  lwr::tt::metricUint("replay_constraint_applies_ticks", t.applies_ticks);
  lwr::tt::metricUint("replay_constraint_binding_ticks", t.binding_ticks);
  lwr::tt::metricUint("replay_four_energy_row_ticks", t.four_row_ticks);
  lwr::tt::metric("replay_min_distance_m", t.min_d_m);
  lwr::tt::metricUint("replay_min_distance_tick", t.min_d_tick);
}

// Instruction counts of the M7 image: worst / median / p99 over all ticks and binding ticks.
[[maybe_unused]] void reportInstructions(Totals& t) {
  if (t.samples == 0) return;
  std::sort(g_samples, g_samples + t.samples);
  lwr::tt::metricUint("replay_step_instructions_max", t.max_instructions);
  lwr::tt::metricUint("replay_step_instructions_max_tick", t.max_instructions_tick);
  lwr::tt::metricUint("replay_step_instructions_median", g_samples[t.samples / 2]);
  lwr::tt::metricUint("replay_step_instructions_p99", g_samples[(t.samples * 99) / 100]);
  lwr::tt::metricUint("replay_steps_over_budget", t.over_budget_ticks);
  if (t.packs > 1) {  // a bundle: the worst step of each pack
    const int n = std::min(t.packs, kMaxPacks);
    std::sort(g_pack_max, g_pack_max + n);
    lwr::tt::metricUint("replay_worst_pack", t.worst_pack);
    lwr::tt::metricUint("replay_pack_worst_step_median", g_pack_max[n / 2]);
    lwr::tt::metricUint("replay_pack_worst_step_p99", g_pack_max[(n * 99) / 100]);
    lwr::tt::metricUint("replay_pack_worst_step_min", g_pack_max[0]);
  }
  if (t.binding_samples > 0) {
    std::sort(g_binding_samples, g_binding_samples + t.binding_samples);
    lwr::tt::metricUint("replay_binding_step_instructions_max", t.max_binding_instructions);
    lwr::tt::metricUint("replay_binding_step_instructions_median",
                        g_binding_samples[t.binding_samples / 2]);
  }
  if (t.four_row_samples > 0) {
    std::sort(g_four_row_samples, g_four_row_samples + t.four_row_samples);
    lwr::tt::metricUint("replay_four_row_step_instructions_max", t.max_four_row_instructions);
    lwr::tt::metricUint("replay_four_row_step_instructions_median",
                        g_four_row_samples[t.four_row_samples / 2]);
  }
}

struct Args {
  const char* path = nullptr;
  const char* words[3] = {nullptr, nullptr, nullptr};
};

Args readArgs(int argc, char** argv) {
  Args a;
  a.path = argc > 1 ? argv[1] : nullptr;
  for (int i = 0; i < 3; ++i) a.words[i] = argc > 2 + i ? argv[2 + i] : nullptr;
#if defined(LWR_TARGET_CORTEX_M7)
  static char cmdline[512];
  if (lwr::hal::cortex_m7::commandLine(cmdline, sizeof cmdline) > 0) {
    // "image pack [word [word]]": split in place at spaces.
    const char* words[4] = {nullptr, nullptr, nullptr, nullptr};
    int n_words = 0;
    char* c = cmdline;
    for (int i = 0; i < 511 && *c != '\0' && n_words < 4; ++i) {
      while (*c == ' ') *c++ = '\0';
      if (*c == '\0') break;
      words[n_words++] = c;
      while (*c != ' ' && *c != '\0') ++c;
    }
    a.path = words[1];
    a.words[0] = words[2];
    a.words[1] = words[3];
    a.words[2] = nullptr;
  }
#endif
  return a;
}

// A simulator trace: one pack, coverage requirements of the scenario.

// Same outputs as the recording host: torques within kRelTolerance, status words and fault
// flags exactly (and every torque bit for bit where the build expects it).
void checkEquivalence(const Totals& t) {
  LWR_TT_CHECK(t.max_rel <= kRelTolerance);
  LWR_TT_CHECK(t.status_mismatch == 0U);
  LWR_TT_CHECK(t.fault_mismatch == 0U);
#if defined(LWR_REPLAY_EXPECT_BITWISE)
  LWR_TT_CHECK(t.bitwise_equal == t.ticks);
#endif
}
int replayTrace(File f, const Args& a) {
  const int min_binding = a.words[0] != nullptr ? parseCount(a.words[0]) : 0;
  const bool require_stop = a.words[1] != nullptr && std::strcmp(a.words[1], "stop") == 0;
  const int min_four_row = a.words[1] != nullptr && !require_stop ? parseCount(a.words[1]) : 0;
  if (min_binding < 0 || min_four_row < 0) {
    lwr::tt::print("usage: target_replay PACK [MIN_BINDING_TICKS [stop | MIN_FOUR_ROW_TICKS]]\n");
    closePack(f);
    return 2;
  }
  Totals t;
  (void)replayPack(f, t);
  closePack(f);
  reportTotals(t);
  LWR_TT_CHECK(t.binding_ticks >= static_cast<std::uint32_t>(min_binding));
  LWR_TT_CHECK(t.four_row_ticks >= static_cast<std::uint32_t>(min_four_row));
  if (require_stop) {  // scenario E: stops at d_safe, never inside it (beyond 2 mm)
    LWR_TT_CHECK(t.min_d_m <= g_cfg.energy.d_safe_m + 0.005);
    LWR_TT_CHECK(t.min_d_m >= g_cfg.energy.d_safe_m - 0.002);
  }
  LWR_TT_CHECK(t.ticks >= 2000U);  // >= 2 s of the scenario
  checkEquivalence(t);
#if defined(LWR_TARGET_CORTEX_M7)
  reportInstructions(t);
  LWR_TT_CHECK(t.max_instructions <= kBudgetInstructions);
#endif
  return lwr::tt::finish("replay");
}

// Per unit kind and working-set size: the longest timed unit, how many were timed, the
// price ("METRIC cert_unit_<kind>_s<size>_max / _price / _count").
[[maybe_unused]] void printUnitTable(const tgt::UnitMaxima& u) {
  char name[64];
  for (int k = 0; k < tgt::kUnits; ++k) {
    for (int s = 0; s < tgt::kSizes; ++s) {
      if (u.count[k][s] == 0U) continue;
      const lwr::qp::WorkUnit unit = static_cast<lwr::qp::WorkUnit>(k);
      const char* suffixes[3] = {"_max", "_price", "_count"};
      const unsigned long long values[3] = {
          u.max[k][s], static_cast<unsigned long long>(lwr::qp::price::of(unit, s)), u.count[k][s]};
      for (int v = 0; v < 3; ++v) {
        int n = 0;
        for (const char* p = "cert_unit_"; *p != '\0';) name[n++] = *p++;
        for (const char* p = tgt::kUnitNames[k]; *p != '\0';) name[n++] = *p++;
        name[n++] = '_';
        name[n++] = 's';
        name[n++] = static_cast<char>('0' + s);
        for (const char* p = suffixes[v]; *p != '\0';) name[n++] = *p++;
        name[n] = '\0';
        lwr::tt::metricUint(name, values[v]);
      }
    }
  }
}

// The terms of the certified tick bound, term by term, and its checks (M7 image).
[[maybe_unused]] void reportCertificate() {
  // Every class is held to half of the tick (docs/targets.md §4); the step budget stays
  // the limit of any single replayed step.
  const char* names[tgt::kCertificateClasses] = {"row", "cone", "whole_arm"};
  const char* titles[tgt::kCertificateClasses] = {"signed energy row or none", "cone variants",
                                                  "signed energy row with the whole-arm rows"};
  tgt::UnitMaxima units;  // both classes: the same solver code
  for (int cls = 0; cls < tgt::kCertificateClasses; ++cls) {
    // The whole-arm class runs the signed row's solves (same settings and code): their head,
    // refusal and tail are the larger of both classes', so that a term no whole-arm tick
    // reached (a refusal) is still in its bound.
    tgt::CertificateTotals c = tgt::WorkProbeRecorder::instance().totals(cls);
    if (cls == tgt::kClassWholeArm) {
      const tgt::CertificateTotals& row = tgt::WorkProbeRecorder::instance().totals(0);
      for (int i = 0; i < tgt::kMaxSolvesPerTick; ++i) {
        c.head_max[i] = std::max(c.head_max[i], row.head_max[i]);
        c.refusal_max[i] = std::max(c.refusal_max[i], row.refusal_max[i]);
        c.tail_max[i] = std::max(c.tail_max[i], row.tail_max[i]);
      }
    }
    for (int k = 0; k < tgt::kUnits; ++k) {
      for (int z = 0; z < tgt::kSizes; ++z) {
        units.max[k][z] = std::max(units.max[k][z], c.units.max[k][z]);
        units.count[k][z] += c.units.count[k][z];
      }
    }
    units.units += c.units.units;
    units.over_price += c.units.over_price;
    if (c.ticks == 0U) continue;
    const std::uint64_t bound = tgt::certifiedBound(c, cls);
    lwr::tt::print("tick certificate, ");
    lwr::tt::print(titles[cls]);
    lwr::tt::print(" (instructions): outside the solves ");
    lwr::tt::printUint(c.outside_max);
    const char* solve_names[2] = {" + tracking solve head ", " + retreat solve head "};
    for (int i = 0; i < tgt::kMaxSolvesPerTick; ++i) {
      lwr::tt::print(solve_names[i]);
      lwr::tt::printUint(c.head_max[i]);
      lwr::tt::print(" + refusal ");
      lwr::tt::printUint(c.refusal_max[i]);
      lwr::tt::print(" + tail ");
      lwr::tt::printUint(c.tail_max[i]);
    }
    lwr::tt::print(" + work budget ");
    lwr::tt::printUint(tgt::tickWork(cls));
    lwr::tt::print(" + counter resolution ");
    lwr::tt::printUint(tgt::kBoundResolutionTerm);
    lwr::tt::print(" = ");
    lwr::tt::printUint(bound);
    lwr::tt::print(" (limit ");
    lwr::tt::printUint(kCertifiedBoundLimit);
    lwr::tt::print("); measured worst step ");
    lwr::tt::printUint(c.worst_step);
    lwr::tt::print(" over ");
    lwr::tt::printUint(c.ticks);
    lwr::tt::print(" ticks\n");
    constexpr int kFields = 14;
    const unsigned long long values[kFields] = {c.outside_max, c.head_max[0],      c.refusal_max[0],
                                                c.tail_max[0], c.head_max[1],      c.refusal_max[1],
                                                c.tail_max[1], tgt::tickWork(cls), bound,
                                                c.worst_step,  c.worst_step_tick,  c.max_tick_work,
                                                c.ticks,       c.outside_max_tick};
    const char* fields[kFields] = {"outside_max",
                                   "tracking_head_max",
                                   "tracking_refusal_max",
                                   "tracking_tail_max",
                                   "retreat_head_max",
                                   "retreat_refusal_max",
                                   "retreat_tail_max",
                                   "tick_work",
                                   "bound",
                                   "measured_worst_step",
                                   "measured_worst_step_tick",
                                   "max_tick_work_charged",
                                   "ticks",
                                   "outside_max_tick"};
    char name[64];
    for (int v = 0; v < kFields; ++v) {
      int n = 0;
      for (const char* q = "cert_"; *q != '\0';) name[n++] = *q++;
      for (const char* q = names[cls]; *q != '\0';) name[n++] = *q++;
      name[n++] = '_';
      for (const char* q = fields[v]; *q != '\0';) name[n++] = *q++;
      name[n] = '\0';
      lwr::tt::metricUint(name, values[v]);
    }
    LWR_TT_CHECK(c.max_solves_in_tick <= static_cast<std::uint64_t>(tgt::kMaxSolvesPerTick));
    LWR_TT_CHECK(c.max_tick_work <= tgt::tickWork(cls));
    LWR_TT_CHECK(bound <= kCertifiedBoundLimit);
    LWR_TT_CHECK(c.worst_step <= bound);
  }
  printUnitTable(units);
  lwr::tt::metricUint("cert_units_timed", units.units);
  lwr::tt::metricUint("cert_units_over_price", units.over_price);
  LWR_TT_CHECK(units.units > 0U);
  LWR_TT_CHECK(units.over_price == 0U);
}

// A bundle of short sequences (budget hunt, random equivalence).
int replayBundle(File f, const Args& a) {
  const bool budget = a.words[0] == nullptr || std::strcmp(a.words[0], "budget") == 0;
  g_certificate = a.words[0] != nullptr && std::strcmp(a.words[0], "certificate") == 0;
  if (!budget && !g_certificate && std::strcmp(a.words[0], "equivalence") != 0) {
    lwr::tt::print("usage: target_replay BUNDLE [budget | equivalence | certificate]\n");
    closePack(f);
    return 2;
  }
#if !defined(LWR_TARGET_CORTEX_M7)
  if (g_certificate) {
    lwr::tt::print(
        "target_replay: the certificate mode needs the Cortex-M7 image (its "
        "instruction counter)\n");
    closePack(f);
    return 2;
  }
#endif
  std::uint32_t head[2] = {};  // version, pack count (the magic is read)
  LWR_TT_CHECK(readAll(f, head, sizeof head) && head[0] == tgt::kBundleVersion);
  Totals t;
  std::uint32_t packs = 0;
  for (; packs < head[1] && lwr::tt::failureCount() == 0; ++packs) {
    if (!replayPack(f, t)) break;
  }
  closePack(f);
  lwr::tt::metricUint("replay_packs", packs);
  reportTotals(t);
  LWR_TT_CHECK(packs == head[1] && packs > 0U);
  checkEquivalence(t);
#if defined(LWR_TARGET_CORTEX_M7)
  reportInstructions(t);
  if (budget) LWR_TT_CHECK(t.max_instructions <= kBudgetInstructions);
  if (g_certificate) reportCertificate();
#endif
  return lwr::tt::finish("replay");
}

}  // namespace

// The work meter's probe (lwr/qp/work_meter.hpp): this image's strong definition replaces
// the firmware's empty weak one; it times the units in the certificate mode only.
void lwr::qp::workProbe(int unit_or_event, int size, int price) {
  if (g_certificate) tgt::WorkProbeRecorder::probe(unit_or_event, size, price);
}

int main(int argc, char** argv) {
  const Args a = readArgs(argc, argv);
  if (a.path == nullptr || a.path[0] == '\0') {
    lwr::tt::print(
        "usage: target_replay PACK [MIN_BINDING_TICKS [stop | MIN_FOUR_ROW_TICKS]] | BUNDLE "
        "[budget]\n");
    return 2;
  }
  File f;
  if (!openPack(a.path, f)) {
    lwr::tt::print("no replay pack at ");
    lwr::tt::print(a.path);
    lwr::tt::print(" (run the host tests first): skipped\n");
    return kSkip;
  }
  std::uint32_t magic = 0;
  if (!LWR_TT_CHECK(readAll(f, &magic, sizeof magic))) {
    closePack(f);
    return lwr::tt::finish("replay");
  }
  if (magic == tgt::kBundleMagic) return replayBundle(f, a);
  // A single pack: rewind so that replayPack reads its whole header.
  closePack(f);
  if (!LWR_TT_CHECK(openPack(a.path, f))) return lwr::tt::finish("replay");
  return replayTrace(f, a);
}
