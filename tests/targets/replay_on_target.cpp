// Replay equivalence (issue 6): feeds the inputs of a simulator replay trace (packed by
// replay_pack.cpp) to the controller built for THIS target and compares every tick with
// the host's outputs: torques within 1e-9 relative (to max(1 N.m, |tau|_inf)), status word
// and fault flags exactly. On the host build the same program must reproduce the trace
// bit for bit (it is the same code and the same arithmetic). On the Cortex-M7 image every
// step is also counted (QEMU -icount: instructions) against the 320 000 budget.
// Coverage of the window (issue 6: the replay must exercise the energy constraint):
//   target_replay PACK [MIN_BINDING_TICKS [stop]]
// requires at least MIN_BINDING_TICKS ticks where the energy constraint binds at the
// applied torque (StepReport::constraint_binding, eq. 10/14), and with "stop" that the
// end-effector comes to rest at d_safe (min d within [d_safe - 2 mm, d_safe + 5 mm], the
// scenario E stop). The M7 image reports instructions worst/median over all ticks and
// over the binding ticks.
// Exit 77 = pack missing (CTest: skipped, or failed when configured with CI=true).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "harness/target_test.hpp"
#include "replay_format.hpp"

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
constexpr int kMaxSamples = 20000;

lwr::control::Controller g_ctrl;
lwr::control::ControllerConfig g_cfg;
lwr::control::TrajectoryParams g_traj;
lwr::hal::TorqueCommandMsg g_cmd;
lwr::control::StepReport g_report;
double g_config[tgt::kMaxConfigDoubles];
double g_record[tgt::kReplayFields];
[[maybe_unused]] std::uint32_t g_samples[kMaxSamples];
[[maybe_unused]] std::uint32_t g_binding_samples[kMaxSamples];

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

}  // namespace

int main(int argc, char** argv) {
  const char* path = argc > 1 ? argv[1] : nullptr;
  const char* min_binding_arg = argc > 2 ? argv[2] : nullptr;
  const char* stop_arg = argc > 3 ? argv[3] : nullptr;
#if defined(LWR_TARGET_CORTEX_M7)
  static char cmdline[512];
  if (lwr::hal::cortex_m7::commandLine(cmdline, sizeof cmdline) > 0) {
    // "image pack [min_binding [stop]]": split in place at spaces.
    const char* words[4] = {nullptr, nullptr, nullptr, nullptr};
    int n_words = 0;
    char* c = cmdline;
    for (int i = 0; i < 511 && *c != '\0' && n_words < 4; ++i) {
      while (*c == ' ') *c++ = '\0';
      if (*c == '\0') break;
      words[n_words++] = c;
      while (*c != ' ' && *c != '\0') ++c;
    }
    path = words[1];
    min_binding_arg = words[2];
    stop_arg = words[3];
  }
#endif
  const int min_binding = min_binding_arg != nullptr ? parseCount(min_binding_arg) : 0;
  const bool require_stop = stop_arg != nullptr && std::strcmp(stop_arg, "stop") == 0;
  if (min_binding < 0 || (stop_arg != nullptr && !require_stop)) {
    lwr::tt::print("usage: target_replay PACK [MIN_BINDING_TICKS [stop]]\n");
    return 2;
  }
  if (path == nullptr || path[0] == '\0') {
    lwr::tt::print("usage: target_replay PACK\n");
    return 2;
  }
  File f;
  if (!openPack(path, f)) {
    lwr::tt::print("no replay pack at ");
    lwr::tt::print(path);
    lwr::tt::print(" (run the host tests first): skipped\n");
    return kSkip;
  }
  std::uint32_t head[4] = {};
  LWR_TT_CHECK(readAll(f, head, sizeof head));
  LWR_TT_CHECK(head[0] == tgt::kReplayMagic && head[1] == tgt::kReplayVersion);
  const int n_config = static_cast<int>(head[2]);
  const std::uint32_t ticks = head[3];
  if (lwr::tt::failureCount() > 0 || n_config > tgt::kMaxConfigDoubles) {
    closePack(f);
    return lwr::tt::finish("replay");
  }
  LWR_TT_CHECK(readAll(f, g_config, sizeof(double) * static_cast<std::size_t>(n_config)));
  tgt::ConfigReader reader{g_config, n_config};
  tgt::visitConfig(reader, g_cfg, g_traj);
  LWR_TT_CHECK(!reader.overrun && reader.n == n_config);  // same field list on both sides
  LWR_TT_CHECK(lwr::ok(g_ctrl.configure(g_cfg, g_traj)));

  double max_rel = 0.0;
  std::uint32_t worst_tick = 0, status_mismatch = 0, fault_mismatch = 0, bitwise_equal = 0;
  [[maybe_unused]] std::uint64_t max_instructions = 0;
  [[maybe_unused]] int samples = 0;
  [[maybe_unused]] int binding_samples = 0;
  [[maybe_unused]] std::uint64_t max_binding_instructions = 0;
  std::uint32_t binding_ticks = 0, applies_ticks = 0;
  double min_d_m = 1e300;
  std::uint32_t min_d_tick = 0;
  tgt::ReplayTick tick;
  for (std::uint32_t k = 0; k < ticks; ++k) {
    if (!readAll(f, g_record, sizeof g_record)) {
      LWR_TT_CHECK(false);
      break;
    }
    tgt::decodeTick(g_record, tick);
#if defined(LWR_TARGET_CORTEX_M7)
    const std::uint64_t t0 = lwr::hal::cortex_m7::instructionsNow();
    g_ctrl.step(tick.js, tick.ob, tick.now_s, g_cmd, g_report);
    const std::uint64_t n = lwr::hal::cortex_m7::instructionsNow() - t0;
    max_instructions = n > max_instructions ? n : max_instructions;
    if (samples < kMaxSamples) g_samples[samples++] = static_cast<std::uint32_t>(n);
    if (g_report.constraint_binding) {
      max_binding_instructions = n > max_binding_instructions ? n : max_binding_instructions;
      if (binding_samples < kMaxSamples) {
        g_binding_samples[binding_samples++] = static_cast<std::uint32_t>(n);
      }
    }
#else
    g_ctrl.step(tick.js, tick.ob, tick.now_s, g_cmd, g_report);
#endif
    binding_ticks += g_report.constraint_binding ? 1U : 0U;
    applies_ticks += g_report.constraint_applies ? 1U : 0U;
    if (g_report.obstacle_known && g_report.d_m < min_d_m) {
      min_d_m = g_report.d_m;
      min_d_tick = k;
    }
    const double scale = std::max(1.0, tick.tau_Nm.cwiseAbs().maxCoeff());
    const double rel = (g_cmd.tau_Nm - tick.tau_Nm).cwiseAbs().maxCoeff() / scale;
    if (!(rel <= max_rel)) {  // NaN-safe: a NaN difference becomes the worst
      max_rel = std::isnan(rel) ? 1e300 : rel;
      worst_tick = k;
    }
    bitwise_equal += std::memcmp(g_cmd.tau_Nm.data(), tick.tau_Nm.data(), sizeof(double) * 7) == 0;
    status_mismatch += g_cmd.status_word != tick.status_word ? 1U : 0U;
    fault_mismatch += g_cmd.fault_flags != tick.fault_flags ? 1U : 0U;
  }
  closePack(f);

  lwr::tt::metricUint("replay_ticks", ticks);
  lwr::tt::metric("replay_max_rel_torque_diff", max_rel);
  lwr::tt::metricUint("replay_worst_tick", worst_tick);
  lwr::tt::metricUint("replay_bitwise_equal_ticks", bitwise_equal);
  lwr::tt::metricUint("replay_status_mismatches", status_mismatch);
  lwr::tt::metricUint("replay_fault_mismatches", fault_mismatch);
  lwr::tt::metricUint("replay_constraint_applies_ticks", applies_ticks);
  lwr::tt::metricUint("replay_constraint_binding_ticks", binding_ticks);
  lwr::tt::metric("replay_min_distance_m", min_d_m);
  lwr::tt::metricUint("replay_min_distance_tick", min_d_tick);
  LWR_TT_CHECK(binding_ticks >= static_cast<std::uint32_t>(min_binding));
  if (require_stop) {  // scenario E: stops at d_safe, never inside it (beyond 2 mm)
    LWR_TT_CHECK(min_d_m <= g_cfg.energy.d_safe_m + 0.005);
    LWR_TT_CHECK(min_d_m >= g_cfg.energy.d_safe_m - 0.002);
  }
  LWR_TT_CHECK(ticks >= 2000U);  // >= 2 s of the scenario
  LWR_TT_CHECK(max_rel <= kRelTolerance);
  LWR_TT_CHECK(status_mismatch == 0U);
  LWR_TT_CHECK(fault_mismatch == 0U);
#if defined(LWR_REPLAY_EXPECT_BITWISE)
  LWR_TT_CHECK(bitwise_equal == ticks);
#endif
#if defined(LWR_TARGET_CORTEX_M7)
  std::sort(g_samples, g_samples + samples);
  lwr::tt::metricUint("replay_step_instructions_max", max_instructions);
  lwr::tt::metricUint("replay_step_instructions_median", g_samples[samples / 2]);
  if (binding_samples > 0) {
    std::sort(g_binding_samples, g_binding_samples + binding_samples);
    lwr::tt::metricUint("replay_binding_step_instructions_max", max_binding_instructions);
    lwr::tt::metricUint("replay_binding_step_instructions_median",
                        g_binding_samples[binding_samples / 2]);
  }
  LWR_TT_CHECK(max_instructions <= kBudgetInstructions);
#endif
  return lwr::tt::finish("replay");
}
