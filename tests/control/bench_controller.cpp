// Timing of the whole controller step with the energy constraint active, over 10^6
// closed-loop ticks on the model (docs/architecture.md §3: wall-clock worst case over a long
// run is a benchmark, not a pass/fail test). Reports median, p99, p99.9 and max of the
// per-step wall time (steady_clock around each step call).
// Run: build/<dir>/tests/control/bench_controller [--benchmark_filter=...]
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <vector>

#include "control_test_helpers.hpp"
#include "lwr/control/controller.hpp"
#include "lwr/model/algorithms.hpp"

using namespace lwr;
using namespace lwr::control;

namespace {

void closedLoop(benchmark::State& state, EnergyVariant variant) {
  const int ticks = static_cast<int>(state.range(0));
  static Controller ctrl;
  Model<double> model = makeLwr4Model<double>();
  Data<double> data;
  Vec7<double> q = test::homePosture(), qd = Vec7<double>::Zero();
  (void)forwardKinematics(model, data, q);
  const Pose<double> p0 = data.ee_pose;
  ControllerConfig cfg;
  cfg.energy.variant = variant;  // E_safe 0.01 J, k 0.44 N, d_safe 0.8 m, d_max 1.5 m
  if (!ok(ctrl.configure(cfg, test::squareCycle(p0)))) {
    state.SkipWithError("configure failed");
    return;
  }
  // Obstacle 1.0 m along +y: d in the transition zone at way-point 1 and below d_safe
  // near way-point 2, so the constraint applies every tick and binds on part of the cycle.
  hal::ObstacleMsg ob;
  ob.valid = true;
  ob.shape = hal::ObstacleShape::kSphere;
  ob.position_m = p0.p + Vec3<double>(0.0, 1.0, 0.0);
  ob.radius_m = 0.1;
  std::vector<double> ns(static_cast<std::size_t>(ticks));
  std::vector<double> cpu_ns(static_cast<std::size_t>(ticks));  // thread CPU time: no preemption
  hal::TorqueCommandMsg cmd;
  StepReport rep;
  long applies = 0, binding = 0, tracking = 0, iters = 0;
  int max_iters = 0;
  for (auto _ : state) {
    double t = 0.0;
    for (int k = 0; k < ticks; ++k) {
      hal::JointStateMsg js;
      js.valid = true;
      js.stamp_s = t;
      js.q_rad = q;
      js.qd_rad_s = qd;
      ob.stamp_s = t;
      timespec c0, c1;
      clock_gettime(CLOCK_THREAD_CPUTIME_ID, &c0);
      const auto t0 = std::chrono::steady_clock::now();
      ctrl.step(js, ob, t, cmd, rep);
      const auto t1 = std::chrono::steady_clock::now();
      clock_gettime(CLOCK_THREAD_CPUTIME_ID, &c1);
      ns[static_cast<std::size_t>(k)] = std::chrono::duration<double, std::nano>(t1 - t0).count();
      cpu_ns[static_cast<std::size_t>(k)] =
          1e9 * double(c1.tv_sec - c0.tv_sec) + double(c1.tv_nsec - c0.tv_nsec);
      applies += rep.constraint_applies;
      binding += rep.constraint_binding;
      tracking += rep.mode == Mode::kTracking;
      iters += rep.iterations;
      max_iters = std::max(max_iters, rep.iterations);
      // Plant: semi-implicit Euler on the model (not timed).
      (void)updateModel(model, data, q, qd);
      Vec7<double> qdd;
      solveMassMatrix(data, Vec7<double>(cmd.tau_Nm - data.b), qdd);
      qd += 1e-3 * qdd;
      q += 1e-3 * qd;
      t += 1e-3;
    }
  }
  std::vector<double> sorted = ns;
  std::sort(sorted.begin(), sorted.end());
  const auto pct = [&](double p) {
    return sorted[std::min(sorted.size() - 1,
                           static_cast<std::size_t>(p * static_cast<double>(sorted.size())))];
  };
  state.counters["median_us"] = pct(0.5) * 1e-3;
  state.counters["p99_us"] = pct(0.99) * 1e-3;
  state.counters["p999_us"] = pct(0.999) * 1e-3;
  state.counters["max_us"] = sorted.back() * 1e-3;
  std::sort(cpu_ns.begin(), cpu_ns.end());
  state.counters["cpu_median_us"] = cpu_ns[cpu_ns.size() / 2] * 1e-3;
  state.counters["cpu_max_us"] = cpu_ns.back() * 1e-3;
  state.counters["applies_frac"] = double(applies) / ticks;
  state.counters["binding_frac"] = double(binding) / ticks;
  state.counters["tracking_frac"] = double(tracking) / ticks;
  state.counters["mean_qp_iters"] = double(iters) / ticks;
  state.counters["max_qp_iters"] = max_iters;
}

}  // namespace

BENCHMARK_CAPTURE(closedLoop, signed_directional, EnergyVariant::kSignedDirectional)
    ->Arg(1000000)
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(closedLoop, point_kinetic_cone, EnergyVariant::kPointKineticCone)
    ->Arg(200000)
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(closedLoop, arm_kinetic_cone, EnergyVariant::kArmKineticCone)
    ->Arg(200000)
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(closedLoop, no_constraint, EnergyVariant::kNone)
    ->Arg(200000)
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);

// Short run for instruction counting (repeatable on a noisy machine):
//   valgrind --tool=callgrind --toggle-collect='lwr::control::Controller::step*'
//     bench_controller --benchmark_filter=short
BENCHMARK_CAPTURE(closedLoop, short_signed_directional, EnergyVariant::kSignedDirectional)
    ->Arg(5000)
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
