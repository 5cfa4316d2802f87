// Determinism of the whole loop (plant + firmware controller + logging): the same scenario
// gives the same per-tick log and replay trace, byte for byte.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include "lwr/sim/runner.hpp"

namespace lwr::sim {
namespace {

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(SimDeterminism, SameScenarioGivesBitIdenticalLogs) {
  UrdfChain chain;
  std::string err;
  ASSERT_TRUE(loadUrdfChain(LWR_URDF_PATH, chain, err)) << err;
  // D: energy constraint binding and contact with O1 (the most state-dependent case).
  const LoadedScenario sc = loadFullScenario(std::string(LWR_SCENARIO_DIR) + "/D.toml");
  char tmpl[] = "/tmp/lwr_sim_det_XXXXXX";
  ASSERT_NE(mkdtemp(tmpl), nullptr);
  const std::string base = tmpl;
  RunOptions opt;
  opt.write_replay = true;
  opt.out_dir = base + "/1";
  const RunResult r1 = runScenario(sc, chain, opt);
  opt.out_dir = base + "/2";
  const RunResult r2 = runScenario(sc, chain, opt);
  ASSERT_GT(r1.get("contact_ticks"), 0.0);  // the run exercised contacts
  const std::string log1 = slurp(base + "/1/D/log.csv"), log2 = slurp(base + "/2/D/log.csv");
  const std::string rep1 = slurp(base + "/1/D/replay.txt");
  const std::string rep2 = slurp(base + "/2/D/replay.txt");
  ASSERT_GT(log1.size(), 100000u);
  ASSERT_GT(rep1.size(), 100000u);
  EXPECT_TRUE(log1 == log2) << "log.csv differs between two runs";
  EXPECT_TRUE(rep1 == rep2) << "replay.txt differs between two runs";
  for (const auto& [k, v] : r1.figures) {
    if (k == "wall_time_s" || k == "real_time_factor" || k == "cpu_time_s" ||
        k == "real_time_factor_cpu")
      continue;
    EXPECT_TRUE(v == r2.get(k) || (std::isnan(v) && std::isnan(r2.get(k)))) << k;
  }
  std::system(("rm -rf " + base).c_str());
}

}  // namespace
}  // namespace lwr::sim
