// replay_tick_timing PACK [--repeats R] [--ticks N]: host timing of every tick of a
// closed-loop replay pack (C or E, recorded by the host tests), warm and cold.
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
// x(nu)). Timings are reported, never pass/fail (docs/targets.md §4 "Host tick timing").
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
  int repeats = 7;
  long ticks = -1;  // all
};

// 0: parsed; 2: usage error (printed).
int parseOptions(int argc, char** argv, Options& o) {
  const char* usage =
      "usage: replay_tick_timing PACK [--repeats R (1..1000, default 7)] "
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

}  // namespace

int main(int argc, char** argv) {
  Options o;
  if (const int rc = parseOptions(argc, argv, o); rc != 0) return rc;
  static tgt::PackFile pack;
  std::string err;
  if (const int rc = tgt::readPackFile(o.pack, pack, err); rc != 0) {
    std::fprintf(stderr, "replay_tick_timing: %s\n", err.c_str());
    return rc;
  }
  static Controller ctrl;
  if (!lwr::ok(ctrl.configure(pack.cfg, pack.traj))) {
    std::fprintf(stderr, "replay_tick_timing: the pack's configuration is refused\n");
    return 1;
  }
  const std::size_t n =
      o.ticks < 0 ? pack.ticks() : std::min(pack.ticks(), static_cast<std::size_t>(o.ticks));
  // The tracking solve's settings: the tick's budget less the retreat's reserve
  // (controller_select.cpp).
  lwr::qp::Settings solve_settings = ctrl.solverSettings();
  solve_settings.max_work = std::max(
      0, solve_settings.max_work -
             lwr::qp::controllerRetreatReserveWork(
                 lwr::control::isConeVariant(pack.cfg.energy.variant), pack.cfg.whole_arm.enabled));
  static lwr::control::QpWorkspace ws_before;
  TickTimes t;
  for (std::size_t k = 0; k < n; ++k) {
    tgt::ReplayTick tick;
    tgt::decodeTick(&pack.records[k * tgt::kReplayFields], tick);
    bool same = true;
    const double warm = minTickTime(ctrl, tick, true, o.repeats, tick.tau_Nm, same);
    const double cold = minTickTime(ctrl, tick, false, o.repeats, tick.tau_Nm, same);
    lwr::hal::TorqueCommandMsg cmd;
    lwr::control::StepReport report;
    ws_before = ctrl.lastWorkspace();
    ctrl.step(tick.js, tick.ob, tick.now_s, cmd, report);
    same = same && (cmd.tau_Nm.array() == tick.tau_Nm.array()).all() &&
           cmd.status_word == tick.status_word && cmd.fault_flags == tick.fault_flags;
    if (report.qp_solved) {
      const double solve = minSolveTime(ctrl, ws_before, solve_settings, o.repeats, same);
      t.solve_us.push_back(solve);
      if (report.constraint_binding) t.solve_binding_us.push_back(solve);
      ++t.solves_by_rounds[std::clamp(ctrl.lastSolution().outer_iterations, 0, 7)];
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
  std::printf("%s: %zu ticks, minimum of %d runs per tick, microseconds\n", o.pack, n, o.repeats);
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
  return t.torque_mismatches == 0 ? 0 : 1;
}
