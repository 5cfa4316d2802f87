// The production-shaped Cortex-M7 firmware image: board start-up, the controller, a HAL
// backend and the 1 kHz tick loop, nothing else (no test harness, no plant, no heap).
// The memory report (toolchain/memory_report.py, CTest m7_memory_budget) measures THIS
// image against the budgets: flash <= 256 KiB, static RAM <= 64 KiB, stack <= 16 KiB.
//
// The HAL backend here is a loopback stand-in for the board's drive/sensor interface
// (the drive bus is not part of this project): it reports a fixed, valid joint state and
// obstacle and accepts the torque, checking that it is finite and within the torque limits.
// The firmware's application loop (lwr/app/application_loop.hpp) runs kTicks ticks on
// absolute 1 ms deadlines, then the image reports the painted-stack high-water mark and
// exits 0 when every command was written and within the limits, no deadline was missed and
// the loop latched no fault.
#include <cmath>
#include <cstdint>

#include "controller_setup.hpp"
#include "harness/fake_lifecycle_hardware.hpp"
#include "lwr/app/application_loop.hpp"
#include "lwr/hal/cortex_m7/board.hpp"

namespace {

namespace board = lwr::hal::cortex_m7;
namespace hal = lwr::hal;
namespace app = lwr::app;
constexpr int kTicks = 200;

class LoopbackHardware final : public lwr::targets::FakeLifecycleHardware {
 public:
  hal::HalStatus readJointState(hal::JointStateMsg& out) override {
    out = lwr::targets::jointState(lwr::targets::homePosture(), lwr::Vec7<double>::Zero(), now_s);
    return hal::HalStatus::kOk;
  }
  hal::HalStatus readObstacle(hal::ObstacleMsg& out) override {
    out = lwr::targets::sphereObstacle(lwr::Vec3<double>(0.3, 0.6, 0.5), 0.1, now_s);
    return hal::HalStatus::kOk;
  }
  hal::HalStatus writeTorque(const hal::TorqueCommandMsg& cmd) override {
    if (!active()) return hal::HalStatus::kNotActive;
    for (int i = 0; i < lwr::kDof; ++i) {
      const double t = cmd.tau_Nm(i);
      out_of_limits += (std::isfinite(t) && std::fabs(t) <= tau_max_Nm(i)) ? 0 : 1;
    }
    ++written;
    return hal::HalStatus::kOk;
  }
  double now_s = 0.0;
  lwr::Vec7<double> tau_max_Nm = lwr::Vec7<double>::Zero();  // the drives' limits
  int out_of_limits = 0;
  int written = 0;
};

lwr::control::Controller g_controller;
LoopbackHardware g_hw;
app::ApplicationLoop g_loop(g_controller, g_hw);

// "METRIC stack_high_water_bytes N" for toolchain/memory_report.py (no harness here).
void writeStackMetric() {
  char line[64] = "METRIC stack_high_water_bytes ";
  unsigned long v = static_cast<unsigned long>(board::stackHighWaterBytes());
  char digits[12];
  int n = 0;
  do {
    digits[n++] = static_cast<char>('0' + v % 10U);
    v /= 10U;
  } while (v != 0U);
  int p = 30;
  while (n > 0) line[p++] = digits[--n];
  line[p++] = '\n';
  line[p] = '\0';
  board::writeString(line);
}

}  // namespace

// One-time configuration data, static (not on the 16 KiB stack).
lwr::control::ControllerConfig g_cfg;
lwr::control::TrajectoryParams g_traj;
lwr::targets::ModelPlant g_start;  // only for the start pose of the way-point cycle

int main() {
  g_cfg.energy = lwr::targets::scenarioEnergy('C');
  g_start.q = lwr::targets::homePosture();
  g_traj = lwr::targets::rectangleCycle(g_start.eePose());
  g_hw.tau_max_Nm = g_start.model.tau_max_Nm;
  if (g_loop.configure(g_cfg, g_traj) != app::AppStatus::kOk) {
    board::writeString("configure failed\n");
    return 1;
  }
  if (g_loop.activate() != app::AppStatus::kOk) return 1;

  board::TimerTickSource ticks(1000U);
  std::uint32_t missed_total = 0;
  for (int k = 0; k < kTicks; ++k) {
    std::uint32_t missed = 0;
    if (ticks.waitNextTick(missed) != hal::HalStatus::kOk) return 1;
    missed_total += missed;
    g_hw.now_s = k * 1e-3;
    (void)g_loop.tick(app::TickTiming{g_hw.now_s, missed});
  }
  const bool stopped = g_loop.deactivate() == app::AppStatus::kOk;

  writeStackMetric();
  const bool pass = stopped && g_hw.written == kTicks && g_hw.out_of_limits == 0 &&
                    missed_total == 0 && g_loop.latchedFaults() == app::kAppFaultNone;
  board::writeString(pass ? "firmware image: ok\n" : "firmware image: FAILED\n");
  return pass ? 0 : 1;
}
