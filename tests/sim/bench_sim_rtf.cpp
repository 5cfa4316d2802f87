// Simulation speed: real-time factor of the whole loop (ODE plant + firmware controller,
// no logging) on the shipped scenarios. Target >= 20x. A benchmark, not a pass/fail test.
//   build/host/tests/sim/bench_sim_rtf [--benchmark_filter=...]
#include <benchmark/benchmark.h>

#include <string>

#include "lwr/sim/runner.hpp"

namespace {

void BM_ScenarioRealTimeFactor(benchmark::State& state, const char* name, double seconds) {
  lwr::sim::UrdfChain chain;
  std::string err;
  if (!lwr::sim::loadUrdfChain(LWR_URDF_PATH, chain, err)) {
    state.SkipWithError(err.c_str());
    return;
  }
  const lwr::sim::LoadedScenario sc =
      lwr::sim::loadFullScenario(std::string(LWR_SCENARIO_DIR) + "/" + name + ".toml");
  lwr::sim::RunOptions opt;  // no files
  opt.duration_override_s = seconds;
  double sim_s = 0.0;
  for (auto _ : state) {
    const lwr::sim::RunResult r = lwr::sim::runScenario(sc, chain, opt);
    sim_s += r.get("duration_s");
    benchmark::DoNotOptimize(r.figures.data());
  }
  // Simulated seconds per wall second = the real-time factor.
  state.counters["real_time_factor"] = benchmark::Counter(sim_s, benchmark::Counter::kIsRate);
  state.counters["ticks"] = benchmark::Counter(sim_s * 1000.0, benchmark::Counter::kIsRate);
}

BENCHMARK_CAPTURE(BM_ScenarioRealTimeFactor, A, "A", 5.0)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ScenarioRealTimeFactor, C, "C", 5.0)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ScenarioRealTimeFactor, D, "D", 8.0)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
