// Replay equivalence (issue 6): feeds the inputs of a simulator replay trace (packed by
// replay_pack.cpp) to the controller built for THIS target and compares every tick with
// the host's outputs: torques within 1e-9 relative (to max(1 N.m, |tau|_inf)), status word
// and fault flags exactly. On the host build the same program must reproduce the trace
// bit for bit (it is the same code and the same arithmetic). On the Cortex-M7 image every
// step is also counted (QEMU -icount: instructions) against the 320 000 budget.
//   target_replay PACK      (exit 77 = pack missing: CTest reports the test as skipped)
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
#if defined(LWR_TARGET_CORTEX_M7)
  static char cmdline[512];
  if (lwr::hal::cortex_m7::commandLine(cmdline, sizeof cmdline) > 0) {
    char* space = std::strchr(cmdline, ' ');  // "image pack"
    path = space != nullptr ? space + 1 : nullptr;
  }
#endif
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
#else
    g_ctrl.step(tick.js, tick.ob, tick.now_s, g_cmd, g_report);
#endif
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
  LWR_TT_CHECK(max_instructions <= kBudgetInstructions);
#endif
  return lwr::tt::finish("replay");
}
