// The controller step on the target (docs/architecture.md §3, "deterministic 1 ms"):
//  - closed-loop runs on a model plant: free tracking, scenario C with the obstacle in the
//    transition zone and inside d_safe, scenario E (E_safe = 0) with an approaching
//    obstacle, the point and arm kinetic-energy cone variants;
//  - adversarial single states (cold solver start): postures near the joint limits at
//    full joint speed, obstacles at random places, stale / invalid / non-finite inputs.
// Every step must return a finite torque within the torque limits. On the Cortex-M7 image
// (QEMU -icount shift=0: 1 instruction = 1 ns) every step is counted: the worst step must
// stay <= 320 000 instructions and its stack <= 16 KiB (painted-stack probe).
// Reports worst / median / p99 as METRIC lines.
#include <algorithm>
#include <cmath>
#include <cstdint>

#include "controller_setup.hpp"
#include "harness/target_test.hpp"
#include "target_fixtures.hpp"

#if defined(LWR_TARGET_CORTEX_M7)
#include "lwr/hal/cortex_m7/board.hpp"
#endif

namespace {

using lwr::Vec3;
using lwr::Vec7;
namespace control = lwr::control;
namespace hal = lwr::hal;
namespace tgt = lwr::targets;

constexpr std::uint64_t kBudgetInstructions = 320'000;
constexpr std::size_t kStackBudgetBytes = 16 * 1024;
constexpr int kMaxSamples = 16384;
constexpr double kDt = 1e-3;

// Static storage: the controller and its workspace do not belong on a small stack.
control::Controller g_ctrl;
tgt::ModelPlant g_plant;
hal::TorqueCommandMsg g_cmd;
control::StepReport g_report;
std::uint32_t g_samples[kMaxSamples];
int g_num_samples = 0;

struct Worst {
  std::uint64_t instructions = 0;
  const char* where = "none";
  int tick = -1;
  std::size_t stack_bytes = 0;
  int iterations = 0;
  int bad_torques = 0;
  int steps = 0;
} g_worst;

// One measured controller step; checks the command.
void measuredStep(const hal::JointStateMsg& js, const hal::ObstacleMsg& ob, double now_s,
                  const char* where, int tick) {
#if defined(LWR_TARGET_CORTEX_M7)
  lwr::hal::cortex_m7::StackProbe probe;
  probe.begin();
  const std::uint64_t t0 = lwr::hal::cortex_m7::instructionsNow();
  g_ctrl.step(js, ob, now_s, g_cmd, g_report);
  const std::uint64_t t1 = lwr::hal::cortex_m7::instructionsNow();
  const std::size_t stack = probe.endBytes();
  const std::uint64_t n = t1 - t0;
#else
  g_ctrl.step(js, ob, now_s, g_cmd, g_report);
  const std::uint64_t n = 0;
  const std::size_t stack = 0;
#endif
  ++g_worst.steps;
  if (g_num_samples < kMaxSamples) g_samples[g_num_samples++] = static_cast<std::uint32_t>(n);
  if (n > g_worst.instructions) {
    g_worst.instructions = n;
    g_worst.where = where;
    g_worst.tick = tick;
  }
  if (stack > g_worst.stack_bytes) g_worst.stack_bytes = stack;
  if (g_report.iterations > g_worst.iterations) g_worst.iterations = g_report.iterations;
  bool good = true;
  for (int i = 0; i < lwr::kDof; ++i) {
    const double t = g_cmd.tau_Nm(i);
    good = good && std::isfinite(t) && std::fabs(t) <= g_plant.model.tau_max_Nm(i) * (1 + 1e-12);
  }
  if (!good) {
    ++g_worst.bad_torques;
    lwr::tt::print("bad torque in ");
    lwr::tt::print(where);
    lwr::tt::print(" tick ");
    lwr::tt::printInt(tick);
    lwr::tt::newline();
  }
}

// The links' energy rows (ControllerConfig::whole_arm) in the sets that turn them on.
bool g_whole_arm = false;

bool configure(const control::EnergyParams& energy, const Vec7<double>& q0) {
  g_plant.q = q0;
  g_plant.qd.setZero();
  control::ControllerConfig cfg;
  cfg.energy = energy;
  cfg.whole_arm.enabled = g_whole_arm;
  const lwr::Status st = g_ctrl.configure(cfg, tgt::rectangleCycle(g_plant.eePose()));
  g_ctrl.reset();
  return lwr::ok(st);
}

// Closed loop on the model plant; the obstacle moves at `obstacle_v` from `obstacle_p0`.
void closedLoop(const char* name, const control::EnergyParams& energy, int ticks,
                const Vec3<double>& obstacle_offset, const Vec3<double>& obstacle_v,
                double obstacle_radius) {
  const bool configured = configure(energy, tgt::homePosture());
  LWR_TT_CHECK(configured);
  const Vec3<double> p0 = g_plant.eePose().p + obstacle_offset;
  int tracking = 0, binding = 0;
  double worst_S_minus_E = -1e300;
  for (int k = 0; k < ticks; ++k) {
    const double t = k * kDt;
    const hal::JointStateMsg js = tgt::jointState(g_plant.q, g_plant.qd, t);
    const hal::ObstacleMsg ob =
        tgt::sphereObstacle(p0 + t * obstacle_v, obstacle_radius, t, obstacle_v);
    measuredStep(js, ob, t, name, k);
    tracking += g_report.mode == control::Mode::kTracking ? 1 : 0;
    binding += g_report.constraint_binding ? 1 : 0;
    if (g_report.constraint_applies) {
      const double excess = g_report.predicted_S_J - g_report.E_lim_J;
      worst_S_minus_E = excess > worst_S_minus_E ? excess : worst_S_minus_E;
    }
    if (!g_plant.advance(g_cmd.tau_Nm, kDt)) {
      LWR_TT_CHECK(false);
      break;
    }
  }
  lwr::tt::print(name);
  lwr::tt::print(": tracking ticks ");
  lwr::tt::printInt(tracking);
  lwr::tt::print(", binding ticks ");
  lwr::tt::printInt(binding);
  lwr::tt::print(", worst predicted S - E_lim ");
  lwr::tt::printDouble(worst_S_minus_E, 4);
  lwr::tt::newline();
  // The controller tracked (solver path exercised), not just braked.
  LWR_TT_CHECK(tracking > ticks / 2);
}

// Single adversarial states with a cold solver (reset before each).
void adversarialStates(int count) {
  tgt::Rng rng(424242);
  for (int s = 0; s < count; ++s) {
    control::EnergyParams energy = tgt::scenarioEnergy(s % 3 == 0 ? 'E' : 'C');
    const int variant = s % 4;
    energy.variant = variant == 0   ? control::EnergyVariant::kSignedDirectional
                     : variant == 1 ? control::EnergyVariant::kPointKineticCone
                     : variant == 2 ? control::EnergyVariant::kArmKineticCone
                                    : control::EnergyVariant::kSignedDirectional;
    // The signed-row states with and without the link rows (the cones refuse them).
    g_whole_arm = (s / 4) % 2 == 1 && energy.variant == control::EnergyVariant::kSignedDirectional;
    (void)configure(energy, tgt::randomPosture(rng, 0.5));
    // Near the limits (97% of the range) at up to full speed, towards the limit.
    Vec7<double> q = tgt::randomPosture(rng, 0.97);
    Vec7<double> qd = tgt::randomVelocity(rng, 1.0);
    for (int i = 0; i < lwr::kDof; ++i) {
      if (q(i) * qd(i) < 0.0) qd(i) = -qd(i);
    }
    hal::JointStateMsg js = tgt::jointState(q, qd, 0.0);
    (void)g_plant.eePose();
    g_plant.q = q;
    const Vec3<double> ee = g_plant.eePose().p;
    const Vec3<double> dir(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    const double dist = rng.uniform(0.05, 1.6);
    hal::ObstacleMsg ob = tgt::sphereObstacle(ee + dist * dir.normalized(), 0.1, 0.0,
                                              Vec3<double>(rng.uniform(-1, 1), 0.0, 0.0));
    const int kind = s % 8;
    if (kind == 5) ob.valid = false;                   // obstacle dropout
    if (kind == 6) js.qd_rad_s(s % 7) = std::nan("");  // non-finite joint state
    if (kind == 7) ob.position_m.x() = std::nan("");   // non-finite obstacle
    measuredStep(js, ob, 0.0, "adversarial_cold", s);
    // ... and the next tick with a warm solver and a slightly moved state.
    js.stamp_s = kDt;
    js.q_rad += kDt * js.qd_rad_s;
    ob.stamp_s = kDt;
    measuredStep(js, ob, kDt, "adversarial_warm", s);
  }
  g_whole_arm = false;
}

}  // namespace

int main() {
  const Vec3<double> far(1.5, 1.5, 0.0);  // |d| > d_max: no energy constraint
  closedLoop("free_tracking", tgt::scenarioEnergy('C'), 1500, far, Vec3<double>::Zero(), 0.1);
  // Scenario C: obstacle 1.0 m away (transition zone), then 0.5 m (inside d_safe).
  closedLoop("scenario_C_transition", tgt::scenarioEnergy('C'), 1500, Vec3<double>(0.0, 1.0, 0.0),
             Vec3<double>::Zero(), 0.1);
  closedLoop("scenario_C_inside", tgt::scenarioEnergy('C'), 1500, Vec3<double>(0.0, 0.45, 0.0),
             Vec3<double>::Zero(), 0.1);
  // Scenario E: E_safe = 0, obstacle approaching from 1.6 m at 0.4 m/s.
  closedLoop("scenario_E_approach", tgt::scenarioEnergy('E'), 2500, Vec3<double>(0.0, 1.6, 0.0),
             Vec3<double>(0.0, -0.4, 0.0), 0.1);
  control::EnergyParams cone = tgt::scenarioEnergy('C');
  cone.variant = control::EnergyVariant::kPointKineticCone;
  closedLoop("point_cone_inside", cone, 1000, Vec3<double>(0.0, 0.45, 0.0), Vec3<double>::Zero(),
             0.1);
  cone.variant = control::EnergyVariant::kArmKineticCone;
  closedLoop("arm_cone_inside", cone, 1000, Vec3<double>(0.0, 0.45, 0.0), Vec3<double>::Zero(),
             0.1);
  // Whole-arm rows: the obstacle 0.45 m from the tool puts every link inside d_max.
  g_whole_arm = true;
  closedLoop("whole_arm_C_inside", tgt::scenarioEnergy('C'), 1000, Vec3<double>(0.0, 0.45, 0.0),
             Vec3<double>::Zero(), 0.1);
  g_whole_arm = false;
  adversarialStates(400);

  LWR_TT_CHECK(g_worst.bad_torques == 0);
  lwr::tt::metricUint("step_count", static_cast<unsigned long long>(g_worst.steps));
  lwr::tt::metricUint("step_max_solver_iterations",
                      static_cast<unsigned long long>(g_worst.iterations));
#if defined(LWR_TARGET_CORTEX_M7)
  std::sort(g_samples, g_samples + g_num_samples);
  const std::uint32_t median = g_samples[g_num_samples / 2];
  const std::uint32_t p99 = g_samples[(g_num_samples * 99) / 100];
  lwr::tt::metricUint("step_instructions_max", g_worst.instructions);
  lwr::tt::metricUint("step_instructions_median", median);
  lwr::tt::metricUint("step_instructions_p99", p99);
  lwr::tt::metricUint("step_stack_bytes_max", g_worst.stack_bytes);
  lwr::tt::print("worst step: ");
  lwr::tt::print(g_worst.where);
  lwr::tt::print(" tick ");
  lwr::tt::printInt(g_worst.tick);
  lwr::tt::newline();
  LWR_TT_CHECK(g_worst.instructions <= kBudgetInstructions);
  LWR_TT_CHECK(g_worst.stack_bytes <= kStackBudgetBytes);
  LWR_TT_CHECK(g_worst.instructions > 1000U);  // the counter really ran
#endif
  return lwr::tt::finish("step_budget_on_target");
}
