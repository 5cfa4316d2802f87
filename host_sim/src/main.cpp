// lwr_sim: the scenario runner CLI (docs/scenarios.md).
//   lwr_sim run FILE... [--out DIR] [--replay] [--no-csv] [--duration S]
//   lwr_sim check FILE...        parse and validate only
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "lwr/sim/runner.hpp"

namespace {

int usage() {
  std::fprintf(stderr,
               "usage: lwr_sim run FILE... [--out DIR] [--replay] [--no-csv] [--duration S]\n"
               "       lwr_sim check FILE...\n");
  return 2;
}

void printRow(const lwr::sim::RunResult& r) {
  auto f = [&](const char* k, const char* fmt) {
    const double v = r.get(k);
    if (std::isfinite(v)) {
      std::printf(fmt, v);
    } else {
      std::printf("%10s", "-");
    }
  };
  std::printf("%-4s", r.name.c_str());
  f("max_position_error_m", "%10.2e");
  f("max_orientation_error_rad", "%10.2e");
  f("peak_ee_speed_m_s", "%8.2f");
  f("max_joint_velocity_ratio", "%7.2f");
  f("max_joint_torque_ratio", "%7.2f");
  f("max_energy_violation_J", "%10.1e");
  f("fraction_constraint_binding", "%7.3f");
  f("min_distance_m", "%8.3f");
  f("peak_contact_force_N", "%8.1f");
  f("peak_transient_contact_force_N", "%8.1f");
  f("energy_at_first_contact_J", "%9.4f");
  f("cycles_completed", "%4.0f");
  f("mean_cycle_duration_s", "%7.2f");
  f("max_solver_iterations", "%5.0f");
  f("fault_ticks", "%6.0f");
  f("real_time_factor", "%7.1f");
  f("real_time_factor_cpu", "%8.1f");
  std::printf("\n");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) return usage();
  const std::string cmd = argv[1];
  std::vector<std::string> files;
  lwr::sim::RunOptions opt;
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--out" && i + 1 < argc) {
      opt.out_dir = argv[++i];
    } else if (a == "--replay") {
      opt.write_replay = true;
    } else if (a == "--no-csv") {
      opt.write_csv = false;
    } else if (a == "--duration" && i + 1 < argc) {
      opt.duration_override_s = std::atof(argv[++i]);
    } else if (!a.empty() && a[0] == '-') {
      return usage();
    } else {
      files.push_back(a);
    }
  }
  if (files.empty() || (cmd != "run" && cmd != "check")) return usage();
  std::vector<lwr::sim::LoadedScenario> scenarios;
  for (const std::string& f : files) {
    try {
      scenarios.push_back(lwr::sim::loadFullScenario(f));
    } catch (const lwr::sim::ParseError& e) {
      std::fprintf(stderr, "%s\n", e.what());
      return 1;
    }
  }
  if (cmd == "check") {
    for (const auto& s : scenarios)
      std::printf("%s: ok (%s)\n", s.scenario.file.c_str(), s.scenario.name.c_str());
    return 0;
  }
  lwr::sim::UrdfChain chain;
  std::string err;
  if (!lwr::sim::loadUrdfChain(LWR_URDF_PATH, chain, err)) {
    std::fprintf(stderr, "%s\n", err.c_str());
    return 1;
  }
  std::printf("%-4s%10s%10s%8s%7s%7s%10s%7s%8s%8s%8s%9s%4s%7s%5s%6s%7s%8s\n", "case", "pos_err",
              "ori_err", "v_ee", "qd/max", "tau/mx", "E_viol", "bind", "min_d", "F_peak", "F_20ms",
              "E_contact", "cyc", "T_cyc", "iter", "faults", "RTF", "RTF_cpu");
  int status = 0;
  for (const auto& s : scenarios) {
    try {
      const lwr::sim::RunResult r = lwr::sim::runScenario(s, chain, opt);
      printRow(r);
      std::fflush(stdout);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "%s: %s\n", s.scenario.file.c_str(), e.what());
      status = 1;
    }
  }
  if (!opt.out_dir.empty()) std::printf("outputs in %s/<case>/\n", opt.out_dir.c_str());
  return status;
}
