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
#include "lwr/cli/numbers.hpp"

namespace {

namespace c = lwr::campaign;

struct Options {
  std::string out = "fault_campaign_out", scen = LWR_SCENARIO_DIR, filter;
  int shard = 0, nshards = 1;
  double duration = -1.0;
  bool list = false;
  std::vector<std::string> merge;
};

constexpr double kMaxDurationS = 86400.0;

void printHelp() {
  std::printf(
      "usage: lwr_fault_campaign [--out DIR] [--scenarios DIR] [--shard I/N] [--filter SUBSTR]\n"
      "                          [--duration S] [--list]\n"
      "       lwr_fault_campaign --merge A.csv B.csv ... [--out DIR]\n\n"
      "Runs the fault matrix (scenarios x faults with fixed seeds, docs/reliability.md §3) in\n"
      "the ODE simulator and writes DIR/campaign.csv and DIR/campaign.md; prints one line per\n"
      "run and every row that fails its pass criterion.\n\n"
      "  --out DIR        output directory (default fault_campaign_out)\n"
      "  --scenarios DIR  directory of the scenario files (default: the source tree's)\n"
      "  --shard I/N      run every N-th run of the matrix starting at run I (0 <= I < N)\n"
      "  --filter SUBSTR  only runs whose scenario/fault id contains SUBSTR (baselines kept)\n"
      "  --duration S     run S seconds instead of each run's duration (0 < S <= 86400)\n"
      "  --list           print the selected runs and exit\n"
      "  --merge CSV...   merge the campaign.csv files of several shards into DIR\n"
      "  --help           this text\n"
      "Exit status: 0 every row passes, 1 a row fails, 2 bad command line or input.\n");
}

// Returns 0 when the arguments are usable, else the exit code (2); -1 after --help.
int parseArgs(int argc, char** argv, Options& o) {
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
      o.out = next();
    } else if (a == "--scenarios") {
      o.scen = next();
    } else if (a == "--filter") {
      o.filter = next();
    } else if (a == "--duration") {
      const std::string v = next();
      if (!lwr::cli::parseDouble(v.c_str(), 1e-3, kMaxDurationS, o.duration)) {
        lwr::cli::reportBadNumber("lwr_fault_campaign", "--duration", v.c_str(), 1e-3,
                                  kMaxDurationS);
        return 2;
      }
    } else if (a == "--shard") {
      const std::string s = next();
      if (std::sscanf(s.c_str(), "%d/%d", &o.shard, &o.nshards) != 2 || o.nshards < 1 ||
          o.shard < 0 || o.shard >= o.nshards) {
        std::fprintf(stderr, "--shard I/N with 0 <= I < N\n");
        return 2;
      }
    } else if (a == "--list") {
      o.list = true;
    } else if (a == "--merge") {
      while (i + 1 < argc && argv[i + 1][0] != '-') o.merge.push_back(argv[++i]);
    } else if (a == "--help" || a == "-h") {
      printHelp();
      return -1;
    } else {
      std::fprintf(stderr, "lwr_fault_campaign: unknown argument %s (--help lists the options)\n",
                   a.c_str());
      return 2;
    }
  }
  return 0;
}

// The runs of this process: its shard of the matrix, filtered (baselines always kept).
std::vector<c::RunSpec> selectRuns(const Options& o) {
  const auto runs = c::buildMatrix(o.scen);
  std::vector<c::RunSpec> todo;
  for (std::size_t k = 0; k < runs.size(); ++k) {
    if (static_cast<int>(k % static_cast<std::size_t>(o.nshards)) != o.shard) continue;
    const std::string id = runs[k].scenario_name + "/" + runs[k].fault.name;
    if (!o.filter.empty() && id.find(o.filter) == std::string::npos && runs[k].fault.name != "none")
      continue;
    todo.push_back(runs[k]);
  }
  std::printf("matrix: %zu runs; this process: %zu\n", runs.size(), todo.size());
  return todo;
}

void runAll(const std::vector<c::RunSpec>& todo, double duration, std::vector<c::RunRow>& rows) {
  for (const auto& r : todo) {
    auto spec = r;
    if (duration > 0) spec.duration_s = duration;
    rows.push_back(c::runOne(spec));
    const auto& row = rows.back();
    std::printf("%-2s %-32s viol %10.3g J (tol %.3g) min_d %7.3f contact %d flags %08x %.2fs\n",
                row.scenario.c_str(), row.fault.c_str(), row.max_energy_violation_J,
                row.tolerance_J, row.min_distance_m, row.contact ? 1 : 0, row.fault_flags,
                row.wall_s);
    std::fflush(stdout);
  }
}

// Writes the tables and prints the failing rows; the exit code (1 if any row fails).
int writeAndCheck(std::vector<c::RunRow>& rows, const std::string& out) {
  c::markTaskCompletion(rows);
  ::mkdir(out.c_str(), 0755);
  c::writeCsv(rows, out + "/campaign.csv");
  c::writeMarkdown(rows, out + "/campaign.md");
  int fails = 0;
  for (const auto& r : rows) {
    const std::string why = c::checkRow(r);
    if (!why.empty()) {
      ++fails;
      std::printf("FAIL %s / %s: %s\n", r.scenario.c_str(), r.fault.c_str(), why.c_str());
    }
  }
  std::printf("%zu runs, %d failing; wrote %s/campaign.csv and %s/campaign.md\n", rows.size(),
              fails, out.c_str(), out.c_str());
  return fails == 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  if (const int rc = parseArgs(argc, argv, o); rc != 0) return rc < 0 ? 0 : rc;
  try {
    std::vector<c::RunRow> rows;
    if (!o.merge.empty()) {
      for (const auto& m : o.merge)
        for (auto& r : c::readCsv(m)) rows.push_back(r);
    } else {
      const std::vector<c::RunSpec> todo = selectRuns(o);
      if (o.list) {
        for (const auto& r : todo)
          std::printf("%s %s %s\n", r.scenario_name.c_str(), r.fault.name.c_str(),
                      c::toString(r.fault.category));
        return 0;
      }
      runAll(todo, o.duration, rows);
    }
    return writeAndCheck(rows, o.out);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  }
}
