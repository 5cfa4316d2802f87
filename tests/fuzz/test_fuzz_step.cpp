// Seeded random fuzz driver of the controller step, run as a CTest test, plus the
// replay of the stored corpus (inputs found by libFuzzer, tools/fuzz/run_libfuzzer.sh).
// Properties: see fuzz_step.hpp. Deterministic: the seed is fixed; a failure prints the
// seed, the input index and the input bytes (hex) so it can be replayed.
//
// --steps=N  number of controller steps (default 1000000, see CMakeLists.txt for the
//            numbers used under sanitizers and emulation), --seed=S.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>
#include <vector>

#include "fuzz_step.hpp"

namespace {

std::uint64_t g_steps = 1000000;
std::uint64_t g_seed = 20261213;

std::string hex(const std::uint8_t* d, std::size_t n) {
  static const char* k = "0123456789abcdef";
  std::string s;
  for (std::size_t i = 0; i < n; ++i) {
    s += k[d[i] >> 4];
    s += k[d[i] & 15];
  }
  return s;
}

void printStats(const lwr::fuzz::FuzzStats& st) {
  char flags[1024];
  lwr::control::faultsToString(st.faults_seen, flags, sizeof flags);
  std::printf(
      "fuzz: inputs %llu, steps %llu, configure rejected %llu, max solver iterations %d "
      "(bound %d), energy constraint applied in %llu steps, whole-arm rows in %llu\n",
      static_cast<unsigned long long>(st.inputs), static_cast<unsigned long long>(st.steps),
      static_cast<unsigned long long>(st.configure_rejected), st.max_iterations,
      lwr::control::QpWorkspace::kMaxIterations, static_cast<unsigned long long>(st.energy_applies),
      static_cast<unsigned long long>(st.arm_rows));
  std::printf(
      "fuzz: modes tracking %llu, best_point %llu, damped_braking %llu, hold_last_valid "
      "%llu, not_configured %llu, retreat %llu\n",
      static_cast<unsigned long long>(st.mode_count[0]),
      static_cast<unsigned long long>(st.mode_count[1]),
      static_cast<unsigned long long>(st.mode_count[2]),
      static_cast<unsigned long long>(st.mode_count[3]),
      static_cast<unsigned long long>(st.mode_count[4]),
      static_cast<unsigned long long>(st.mode_count[5]));
  std::printf("fuzz: solver optimal %llu, infeasible %llu, iteration_limit %llu, invalid %llu\n",
              static_cast<unsigned long long>(st.solver_status_count[0]),
              static_cast<unsigned long long>(st.solver_status_count[1]),
              static_cast<unsigned long long>(st.solver_status_count[2]),
              static_cast<unsigned long long>(st.solver_status_count[3]));
  std::printf("fuzz: fault flags seen: %s\n", flags);
  std::printf(
      "fuzz: soft P5 non-finite report fields: d %llu, v %llu, S %llu, E_lim %llu, "
      "m_eq %llu%s%s (input %llu)\n",
      static_cast<unsigned long long>(st.report_non_finite[0]),
      static_cast<unsigned long long>(st.report_non_finite[1]),
      static_cast<unsigned long long>(st.report_non_finite[2]),
      static_cast<unsigned long long>(st.report_non_finite[3]),
      static_cast<unsigned long long>(st.report_non_finite[4]),
      st.first_report_non_finite ? "; first: " : "",
      st.first_report_non_finite ? st.first_report_non_finite : "",
      static_cast<unsigned long long>(st.first_report_non_finite_input));
}

}  // namespace

TEST(FuzzControllerStep, SeededRandomInputsKeepAllProperties) {
  const auto model = lwr::makeLwr4Model<double>();
  auto fuzzer = std::make_unique<lwr::fuzz::StepFuzzer>(model);
  lwr::fuzz::SeededBytes gen(g_seed);
  std::uint8_t buf[1024];
  std::uint64_t index = 0;
  while (fuzzer->stats().steps < g_steps) {
    const std::size_t n = 8 + gen.next() % (sizeof buf - 8);
    gen.fill(buf, n);
    lwr::fuzz::PropertyFailure fail;
    const bool ok = fuzzer->runOne(buf, n, fail);
    ASSERT_TRUE(ok) << "seed " << g_seed << " input " << index << " tick " << fail.tick << ": "
                    << fail.what << " (joint " << fail.joint << ", value " << fail.value
                    << ")\ninput hex: " << hex(buf, n);
    ++index;
  }
  printStats(fuzzer->stats());
  // The driver must reach the interesting paths, not only the input checks.
  const auto& st = fuzzer->stats();
  EXPECT_GT(st.mode_count[0], st.steps / 20) << "tracking mode rarely reached";
  EXPECT_GT(st.energy_applies, st.steps / 20) << "energy constraint rarely in the QP";
  EXPECT_GT(st.arm_rows, st.steps / 1000) << "whole-arm rows rarely in the QP";
  EXPECT_GT(st.configure_rejected, 0u);
  EXPECT_NE(st.faults_seen & lwr::control::kJointStateNonFinite, 0u);
  EXPECT_NE(st.faults_seen & lwr::control::kObstacleInvalid, 0u);
}

#ifdef LWR_FUZZ_CORPUS_DIR
TEST(FuzzControllerStep, StoredCorpusReplays) {
  namespace fs = std::filesystem;
  const auto model = lwr::makeLwr4Model<double>();
  auto fuzzer = std::make_unique<lwr::fuzz::StepFuzzer>(model);
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(LWR_FUZZ_CORPUS_DIR)) {
    if (e.is_regular_file()) files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  ASSERT_FALSE(files.empty()) << "no corpus in " << LWR_FUZZ_CORPUS_DIR;
  for (const auto& f : files) {
    std::ifstream is(f, std::ios::binary);
    std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(is)),
                                    std::istreambuf_iterator<char>());
    lwr::fuzz::PropertyFailure fail;
    const bool ok = fuzzer->runOne(bytes.data(), bytes.size(), fail);
    EXPECT_TRUE(ok) << f << " tick " << fail.tick << ": " << fail.what << " (joint " << fail.joint
                    << ", value " << fail.value << ")";
  }
  std::printf("corpus: %zu files\n", files.size());
  printStats(fuzzer->stats());
}
#endif

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  for (int i = 1; i < argc; ++i) {
    if (std::strncmp(argv[i], "--steps=", 8) == 0)
      g_steps = std::strtoull(argv[i] + 8, nullptr, 10);
    if (std::strncmp(argv[i], "--seed=", 7) == 0) g_seed = std::strtoull(argv[i] + 7, nullptr, 10);
  }
  return RUN_ALL_TESTS();
}
