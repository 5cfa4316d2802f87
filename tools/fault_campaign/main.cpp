// lwr_fault_campaign: runs the fault matrix (scenarios x faults, fixed seeds) in the ODE
// simulator and writes <out>/campaign.csv and <out>/campaign.md (docs/reliability.md).
//   lwr_fault_campaign [--out DIR] [--scenarios DIR] [--shard I/N] [--filter SUBSTR]
//                      [--duration S] [--list]
// --shard I/N runs every N-th run starting at I (to split the matrix over processes);
// the CSVs of several shards can be merged with --merge a.csv b.csv ... (writes DIR/).
// Exit code 1 if any run fails a pass criterion.
#include <sys/stat.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <string>
#include <vector>

#include "campaign.hpp"

int main(int argc, char** argv) {
  std::string out = "fault_campaign_out", scen = LWR_SCENARIO_DIR, filter;
  int shard = 0, nshards = 1;
  double duration = -1.0;
  bool list = false;
  std::vector<std::string> merge;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "%s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--out") {
      out = next();
    } else if (a == "--scenarios") {
      scen = next();
    } else if (a == "--filter") {
      filter = next();
    } else if (a == "--duration") {
      duration = std::atof(next().c_str());
    } else if (a == "--shard") {
      const std::string s = next();
      if (std::sscanf(s.c_str(), "%d/%d", &shard, &nshards) != 2 || nshards < 1 || shard < 0 ||
          shard >= nshards) {
        std::fprintf(stderr, "--shard I/N with 0 <= I < N\n");
        return 2;
      }
    } else if (a == "--list") {
      list = true;
    } else if (a == "--merge") {
      while (i + 1 < argc && argv[i + 1][0] != '-') merge.push_back(argv[++i]);
    } else {
      std::fprintf(stderr, "unknown argument %s (see the header of main.cpp)\n", a.c_str());
      return 2;
    }
  }
  try {
    std::vector<lwr::campaign::RunRow> rows;
    if (!merge.empty()) {
      for (const auto& m : merge)
        for (auto& r : lwr::campaign::readCsv(m)) rows.push_back(r);
    } else {
      const auto runs = lwr::campaign::buildMatrix(scen);
      std::vector<lwr::campaign::RunSpec> todo;
      for (std::size_t k = 0; k < runs.size(); ++k) {
        if (static_cast<int>(k % nshards) != shard) continue;
        const std::string id = runs[k].scenario_name + "/" + runs[k].fault.name;
        if (!filter.empty() && id.find(filter) == std::string::npos && runs[k].fault.name != "none")
          continue;
        todo.push_back(runs[k]);
      }
      std::printf("matrix: %zu runs; this process: %zu\n", runs.size(), todo.size());
      for (const auto& r : todo) {
        if (list) {
          std::printf("%s %s %s\n", r.scenario_name.c_str(), r.fault.name.c_str(),
                      lwr::campaign::toString(r.fault.category));
          continue;
        }
        auto spec = r;
        if (duration > 0) spec.duration_s = duration;
        rows.push_back(lwr::campaign::runOne(spec));
        const auto& row = rows.back();
        std::printf("%-2s %-32s viol %10.3g J (tol %.3g) min_d %7.3f contact %d flags %08x %.2fs\n",
                    row.scenario.c_str(), row.fault.c_str(), row.max_energy_violation_J,
                    row.tolerance_J, row.min_distance_m, row.contact ? 1 : 0, row.fault_flags,
                    row.wall_s);
        std::fflush(stdout);
      }
      if (list) return 0;
    }
    lwr::campaign::markTaskCompletion(rows);
    ::mkdir(out.c_str(), 0755);
    lwr::campaign::writeCsv(rows, out + "/campaign.csv");
    lwr::campaign::writeMarkdown(rows, out + "/campaign.md");
    int fails = 0;
    for (const auto& r : rows) {
      const std::string c = lwr::campaign::checkRow(r);
      if (!c.empty()) {
        ++fails;
        std::printf("FAIL %s / %s: %s\n", r.scenario.c_str(), r.fault.c_str(), c.c_str());
      }
    }
    std::printf("%zu runs, %d failing; wrote %s/campaign.csv and %s/campaign.md\n", rows.size(),
                fails, out.c_str(), out.c_str());
    return fails == 0 ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  }
}
