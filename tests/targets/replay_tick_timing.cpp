// replay_tick_timing PACK [--reference PACK] [--repeats R] [--ticks N]: host timing of every
// tick of a closed-loop replay pack (C or E, recorded by the host tests), warm and cold.
//
// Each tick is timed on copies of the controller as it stood before the tick: R runs with
// the solver's warm start (as the controller runs) and R with it off (the same tick solved
// from scratch), and the minimum of each kept, so that the machine's noise does not hide
// the code's own tail. Then the controller advances once, untimed, and its torque, status
// word and fault flags must equal the pack's bit for bit (they were recorded by this build's
// controller): the timed ticks are the recorded ones. Every timed copy must also produce
// the same torque as the advancing run. Exit 1 on any difference, 77 without the pack.
//
// Prints, in microseconds, the per-tick minima's median, p90, p99, p99.9 and maximum for
// warm and cold, the ratios max / median and cold / warm at each percentile, and the same
// over the ticks where the energy constraint binds and over the ticks with 4 or more energy
// rows in the QP (the tool's and the links': the whole-arm rows of scenario F). Two more
// rows time the tracking solve alone (qp::solve on the tick's QP from the workspace the
// previous tick left, with the tick's work budget less the retreat's reserve), warm, over
// the ticks that solved a QP and the binding ones; its solution must equal the controller's
// bit for bit. A last line counts the tracking solves by rounds (the cones' evaluations
// x(nu)). With --reference, a second pack is timed in the same process, its ticks in turn
// with the first pack's, and the ratios of the two packs' percentiles close the output (a
// ratio between two processes would carry the machine's drift between them). Timings are
// reported, never pass/fail (docs/targets.md §4 "Host tick timing").
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "lwr/cli/numbers.hpp"
#include "lwr/control/controller.hpp"
#include "lwr/qp/instantiations.hpp"
#include "pack_file.hpp"
#include "replay_format.hpp"

namespace {

namespace tgt = lwr::targets;
using lwr::control::Controller;

struct Options {
  const char* pack = nullptr;
  const char* reference = nullptr;  // --reference: a second pack timed in the same process
  int repeats = 7;
  long ticks = -1;  // all
};

// 0: parsed; 2: usage error (printed).
int parseOptions(int argc, char** argv, Options& o) {
  const char* usage =
      "usage: replay_tick_timing PACK [--reference PACK] [--repeats R (1..1000, default 7)] "
      "[--ticks N (first N ticks, default all)]\n";
  for (int i = 1; i < argc; ++i) {
    const bool repeats = std::strcmp(argv[i], "--repeats") == 0;
    const bool ticks = std::strcmp(argv[i], "--ticks") == 0;
    if (std::strcmp(argv[i], "--help") == 0) {
      std::printf("%s", usage);
      std::exit(0);
    } else if ((repeats || ticks) && i + 1 < argc) {
      const long hi = repeats ? 1000 : 100000000;
      long v = 0;
      if (!lwr::cli::parseLong(argv[i + 1], 1, hi, v)) {
        lwr::cli::reportBadNumber("replay_tick_timing", argv[i], argv[i + 1], 1.0,
                                  static_cast<double>(hi));
        return 2;
      }
      if (repeats) o.repeats = static_cast<int>(v);
      if (ticks) o.ticks = v;
      ++i;
    } else if (std::strcmp(argv[i], "--reference") == 0 && i + 1 < argc) {
      o.reference = argv[++i];
    } else if (argv[i][0] != '-' && o.pack == nullptr) {
      o.pack = argv[i];
    } else {
      std::fprintf(stderr, "replay_tick_timing: unknown argument %s (--help lists the options)\n",
                   argv[i]);
      return 2;
    }
  }
  if (o.pack == nullptr) {
    std::fprintf(stderr, "%s", usage);
    return 2;
  }
  return 0;
}

struct TickTimes {
  std::vector<double> warm_us, cold_us, warm_binding_us, cold_binding_us;
  std::vector<double> warm_four_row_us, cold_four_row_us;  // >= 4 energy rows in the QP
  std::vector<double> solve_us, solve_binding_us;          // the tracking solve alone, warm
  long solves_by_rounds[8] = {};  // tracking solves by evaluations / rounds (7: 7 or more)
  long torque_mismatches = 0;     // a timed copy or the advancing run differs
};

// Minimum over `repeats` runs of the tick on copies of `before` (warm start on or off);
// false if a copy's torque differs from `expected`.
double minTickTime(const Controller& before, const tgt::ReplayTick& tick, bool warm, int repeats,
                   const lwr::Vec7<double>& expected, bool& same) {
  double best = 1e300;
  for (int r = 0; r < repeats; ++r) {
    static Controller copy;  // static: a Controller is large; copied, never constructed here
    copy = before;
    copy.solverSettings().warm_start = warm;
    lwr::hal::TorqueCommandMsg cmd;
    lwr::control::StepReport report;
    const auto t0 = std::chrono::steady_clock::now();
    copy.step(tick.js, tick.ob, tick.now_s, cmd, report);
    const auto t1 = std::chrono::steady_clock::now();
    best = std::min(best, std::chrono::duration<double, std::micro>(t1 - t0).count());
    if (warm && !(cmd.tau_Nm.array() == expected.array()).all()) same = false;
  }
  return best;
}

// Minimum over `repeats` solves of the controller's last tracking QP from `before` (the
// workspace the previous tick left); false in `same` if a solution differs from the
// controller's.
double minSolveTime(const Controller& ctrl, const lwr::control::QpWorkspace& before,
                    const lwr::qp::Settings& st, int repeats, bool& same) {
  double best = 1e300;
  for (int r = 0; r < repeats; ++r) {
    static lwr::control::QpWorkspace ws;
    static lwr::control::QpSolution sol;
    ws = before;
    const auto t0 = std::chrono::steady_clock::now();
    (void)lwr::qp::solve(ctrl.lastProblem(), ws, sol, st);
    const auto t1 = std::chrono::steady_clock::now();
    best = std::min(best, std::chrono::duration<double, std::micro>(t1 - t0).count());
    if (!(sol.x.array() == ctrl.lastSolution().x.array()).all()) same = false;
  }
  return best;
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t k = static_cast<std::size_t>(p * static_cast<double>(v.size() - 1));
  return v[k];
}

void printRow(const char* name, const std::vector<double>& warm, const std::vector<double>& cold) {
  const double ps[5] = {0.5, 0.9, 0.99, 0.999, 1.0};
  std::printf("%-16s %7zu", name, warm.size());
  for (double p : ps) std::printf(" %8.2f", percentile(warm, p));
  std::printf(" | cold");
  for (double p : ps) std::printf(" %8.2f", percentile(cold, p));
  const double wm = percentile(warm, 0.5), cm = percentile(cold, 0.5);
  std::printf(" | max/median warm %.2f cold %.2f | cold/warm",
              wm > 0 ? percentile(warm, 1.0) / wm : 0, cm > 0 ? percentile(cold, 1.0) / cm : 0);
  for (double p : ps) {
    const double w = percentile(warm, p);
    std::printf(" %.2f", w > 0 ? percentile(cold, p) / w : 0.0);
  }
  std::printf("\n");
}

// The tracking solve alone: warm only (the cold solve would need the controller's own
// reset of the warm start).
void printSolveRow(const char* name, const std::vector<double>& us) {
  const double ps[5] = {0.5, 0.9, 0.99, 0.999, 1.0};
  std::printf("%-16s %7zu", name, us.size());
  for (double p : ps) std::printf(" %8.2f", percentile(us, p));
  const double m = percentile(us, 0.5);
  std::printf(" | max/median %.2f\n", m > 0 ? percentile(us, 1.0) / m : 0.0);
}

// One pack's replay: the pack, the controller advancing through it and what was timed.
struct PackRun {
  const char* path = nullptr;
  tgt::PackFile pack;
  Controller ctrl;
  lwr::control::QpWorkspace ws_before;
  TickTimes t;
};

// Reads the pack and configures its controller; 0, or the exit code (message printed).
int openRun(const char* path, PackRun& r) {
  r.path = path;
  std::string err;
  if (const int rc = tgt::readPackFile(path, r.pack, err); rc != 0) {
    std::fprintf(stderr, "replay_tick_timing: %s\n", err.c_str());
    return rc;
  }
  if (!lwr::ok(r.ctrl.configure(r.pack.cfg, r.pack.traj))) {
    std::fprintf(stderr, "replay_tick_timing: %s: the pack's configuration is refused\n", path);
    return 1;
  }
  return 0;
}

// Times tick k of the run (warm, cold, the tracking solve alone) and advances it.
void timeTick(PackRun& r, std::size_t k, int repeats) {
  TickTimes& t = r.t;
  tgt::ReplayTick tick;
  tgt::decodeTick(&r.pack.records[k * tgt::kReplayFields], tick);
  bool same = true;
  const double warm = minTickTime(r.ctrl, tick, true, repeats, tick.tau_Nm, same);
  const double cold = minTickTime(r.ctrl, tick, false, repeats, tick.tau_Nm, same);
  lwr::hal::TorqueCommandMsg cmd;
  lwr::control::StepReport report;
  r.ws_before = r.ctrl.lastWorkspace();
  r.ctrl.step(tick.js, tick.ob, tick.now_s, cmd, report);
  same = same && (cmd.tau_Nm.array() == tick.tau_Nm.array()).all() &&
         cmd.status_word == tick.status_word && cmd.fault_flags == tick.fault_flags;
  if (report.qp_solved) {
    const double solve =
        minSolveTime(r.ctrl, r.ws_before, r.ctrl.trackingSolveSettings(), repeats, same);
    t.solve_us.push_back(solve);
    if (report.constraint_binding) t.solve_binding_us.push_back(solve);
    ++t.solves_by_rounds[std::clamp(r.ctrl.lastSolution().outer_iterations, 0, 7)];
  }
  if (!same) ++t.torque_mismatches;
  t.warm_us.push_back(warm);
  t.cold_us.push_back(cold);
  if (report.constraint_binding) {
    t.warm_binding_us.push_back(warm);
    t.cold_binding_us.push_back(cold);
  }
  if ((report.constraint_applies ? 1 : 0) + report.arm_rows >= 4) {
    t.warm_four_row_us.push_back(warm);
    t.cold_four_row_us.push_back(cold);
  }
}

void printRun(const PackRun& r, std::size_t n, int repeats) {
  const TickTimes& t = r.t;
  std::printf("%s: %zu ticks, minimum of %d runs per tick, microseconds\n", r.path, n, repeats);
  std::printf("%-16s %7s %8s %8s %8s %8s %8s\n", "ticks", "n", "median", "p90", "p99", "p99.9",
              "max");
  printRow("all", t.warm_us, t.cold_us);
  printRow("binding", t.warm_binding_us, t.cold_binding_us);
  printRow(">=4 energy rows", t.warm_four_row_us, t.cold_four_row_us);
  printSolveRow("solve alone", t.solve_us);
  printSolveRow("solve, binding", t.solve_binding_us);
  std::printf("tracking solves by rounds (x(nu) evaluations or SQP rounds), 0..7+:");
  for (const long c : t.solves_by_rounds) std::printf(" %ld", c);
  std::printf("\nticks that differ from the pack: %ld\n", t.torque_mismatches);
}

// The pack's percentiles over the reference's, row by row (both timed in this process,
// tick by tick in turn, so that the machine's drift between processes does not enter).
void printRatioRow(const char* name, const std::vector<double>& a, const std::vector<double>& b) {
  const double ps[5] = {0.5, 0.9, 0.99, 0.999, 1.0};
  std::printf("%-16s", name);
  for (double p : ps) {
    const double ref = percentile(b, p);
    std::printf(" %8.2f", ref > 0 ? percentile(a, p) / ref : 0.0);
  }
  std::printf("\n");
}

void printRatios(const PackRun& a, const PackRun& ref) {
  std::printf("\n%s over the reference %s (same process), ratio of each percentile:\n", a.path,
              ref.path);
  std::printf("%-16s %8s %8s %8s %8s %8s\n", "ticks", "median", "p90", "p99", "p99.9", "max");
  printRatioRow("tick, warm", a.t.warm_us, ref.t.warm_us);
  printRatioRow("solve alone", a.t.solve_us, ref.t.solve_us);
  printRatioRow("solve, binding", a.t.solve_binding_us, ref.t.solve_binding_us);
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  if (const int rc = parseOptions(argc, argv, o); rc != 0) return rc;
  static PackRun runs[2];  // the pack and the reference (large: static storage)
  const int n_runs = o.reference != nullptr ? 2 : 1;
  for (int i = 0; i < n_runs; ++i) {
    if (const int rc = openRun(i == 0 ? o.pack : o.reference, runs[i]); rc != 0) return rc;
  }
  std::size_t n = runs[0].pack.ticks();
  if (n_runs == 2) n = std::min(n, runs[1].pack.ticks());
  if (o.ticks >= 0) n = std::min(n, static_cast<std::size_t>(o.ticks));
  for (std::size_t k = 0; k < n; ++k) {
    for (int i = 0; i < n_runs; ++i) timeTick(runs[i], k, o.repeats);
  }
  long mismatches = 0;
  for (int i = 0; i < n_runs; ++i) {
    if (i > 0) std::printf("\n");
    printRun(runs[i], n, o.repeats);
    mismatches += runs[i].t.torque_mismatches;
  }
  if (n_runs == 2) printRatios(runs[0], runs[1]);
  return mismatches == 0 ? 0 : 1;
}
