// Worst-case hunt for the step budget (host program; docs/targets.md "On-target tests").
//
// Generates short input sequences (1-5 ticks) that change the controller's state abruptly:
// joint states that jump to postures near or past the position limits (within
// q_tolerance_rad) at up to full speed, obstacles of every shape at every distance and
// direction, dropped, stale (latent stamps) or frozen from an earlier tick, non-finite
// inputs, all three energy variants, payload estimator, obstacle filter, retreat and the
// whole-arm rows on or off (with them, half of the obstacles about a link), a warm start
// left by a different tick. Each sequence is scored on the host by the
// solver work of its most expensive tick (StepReport::solver_work: the priced units of the
// tracking and retreat solves, qp/work_meter.hpp, which the tick certificate bounds), ties
// broken by active-set steps. The worst are kept apart for the three certificate classes
// (the signed energy row, the cone variants: qp::controllerSettings; and the signed row with
// the whole-arm rows, whose outside part differs). The score does not hunt the outside part.
// Search: random candidates, then mutations of the worst found; seeded, deterministic,
// bounded in count. Writes
//   OUT/hunt.bundle    the worst KEEP sequences of each budget class (replayed on the M7
//                      against the budget)
//   OUT/random.bundle  random sequences of at least RANDOM_TICKS ticks (equivalence)
//   OUT/certificate.bundle  both of the above (the M7 tick certificate, docs/targets.md §4)
// as replay bundles (replay_format.hpp) with the host's outputs of every tick.
//
//   budget_search OUT_DIR [--candidates N] [--keep N] [--seed S] [--random-ticks N]
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "controller_setup.hpp"
#include "lwr/cli/numbers.hpp"
#include "replay_format.hpp"
#include "target_fixtures.hpp"

namespace {

using lwr::Vec3;
using lwr::Vec7;
namespace control = lwr::control;
namespace hal = lwr::hal;
namespace tgt = lwr::targets;

constexpr int kMaxTicks = 5;
constexpr double kDt = 1e-3;
// Score of a tick: its priced solver work, then its active-set steps.
constexpr long kWorkWeight = 1000;

// The configuration knobs a sequence runs under.
struct Knobs {
  int variant = 1;  // EnergyVariant 1..3
  bool scenario_E = false;
  bool payload_estimator = false;
  bool obstacle_filter = false;
  bool retreat = true;
  bool time_scaling = false;
  bool whole_arm = false;  // the links' energy rows (ControllerConfig::whole_arm)
};

struct Candidate {
  Knobs knobs;
  int n_ticks = 1;
  double now_s[kMaxTicks] = {};
  hal::JointStateMsg js[kMaxTicks];
  hal::ObstacleMsg ob[kMaxTicks];
};

struct TickOutput {
  Vec7<double> tau_Nm = Vec7<double>::Zero();
  std::uint32_t status_word = 0;
  std::uint32_t fault_flags = 0;
  long effort = 0;
};

struct Scored {
  Candidate c;
  long score = 0;
  int worst_tick = 0;
  int iterations = 0;
  int cone_rounds = 0;
};

control::Controller g_ctrl;
tgt::ModelPlant g_plant;
const control::JointLimitParams g_limits = control::defaultJointLimits();

control::ControllerConfig makeConfig(const Knobs& k) {
  control::ControllerConfig cfg;
  cfg.energy = tgt::scenarioEnergy(k.scenario_E ? 'E' : 'C');
  cfg.energy.variant = static_cast<control::EnergyVariant>(k.variant);
  cfg.retreat_when_infeasible = k.retreat;
  if (k.payload_estimator) {
    cfg.payload_max_kg = 2.0;
    cfg.payload_estimator.enabled = true;
    cfg.payload_estimator.com_m = Vec3<double>(0.0, 0.0, 0.05);
  }
  if (k.obstacle_filter) {
    cfg.obstacle_position_sigma_m = 0.005;
    cfg.obstacle_velocity_sigma_m_s = 0.05;
    cfg.obstacle_filter_time_constant_s = 0.02;
  }
  cfg.time_scaling.enabled = k.time_scaling;
  // The whole-arm rows need the signed energy row (configure refuses them with the cones).
  cfg.whole_arm.enabled = k.whole_arm && !control::isConeVariant(cfg.energy.variant);
  return cfg;
}

control::TrajectoryParams makeTrajectory() {
  g_plant.q = tgt::homePosture();
  return tgt::rectangleCycle(g_plant.eePose());
}

Vec3<double> eePosition(const Vec7<double>& q) {
  g_plant.q = q;
  return g_plant.eePose().p;
}

// A point on link_1..link_6's segment (the whole-arm rows' capsules) at posture q.
Vec3<double> linkPoint(tgt::Rng& rng, const Vec7<double>& q) {
  g_plant.q = q;
  (void)g_plant.eePose();
  const int link = 1 + static_cast<int>(rng.next() % 6U);
  const lwr::Pose<double>& X = g_plant.data.body_pose[link];
  return X.p + rng.uniform(0, 1) * (X.R * g_plant.model.joint_origin_m[link]);
}

Vec3<double> randomDirection(tgt::Rng& rng) {
  for (int i = 0; i < 16; ++i) {
    const Vec3<double> d(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    if (d.norm() > 0.1 && d.norm() <= 1.0) return d.normalized();
  }
  return Vec3<double>::UnitX();
}

// A posture with some joints near or past (inside q_tolerance_rad) a limit.
Vec7<double> nearLimitPosture(tgt::Rng& rng, double near_fraction) {
  Vec7<double> q = tgt::randomPosture(rng, 0.9);
  for (int i = 0; i < lwr::kDof; ++i) {
    if (rng.uniform(0, 1) >= near_fraction) continue;
    const double inside = rng.uniform(-0.049, 0.06);  // < 0: past the limit
    q(i) =
        rng.uniform(0, 1) < 0.5 ? g_limits.q_max_rad(i) - inside : g_limits.q_min_rad(i) + inside;
  }
  return q;
}

// Speeds up to full (sometimes a little beyond, still plausible), mostly towards the limit
// the joint is nearest.
Vec7<double> fastVelocity(tgt::Rng& rng, const Vec7<double>& q) {
  const double top = rng.uniform(0, 1) < 0.2 ? 1.3 : 1.0;
  Vec7<double> qd;
  for (int i = 0; i < lwr::kDof; ++i) {
    const double v = g_limits.qd_max_rad_s(i) * rng.uniform(0.0, top);
    const double mid = 0.5 * (g_limits.q_max_rad(i) + g_limits.q_min_rad(i));
    const double towards = q(i) > mid ? 1.0 : -1.0;
    qd(i) = (rng.uniform(0, 1) < 0.8 ? towards : -towards) * v;
  }
  return qd;
}

hal::JointStateMsg randomJointState(tgt::Rng& rng, double now_s, const hal::JointStateMsg* prev) {
  hal::JointStateMsg js;
  const double kind = rng.uniform(0, 1);
  if (prev != nullptr && kind < 0.25) {  // continuous motion from the previous tick
    js = *prev;
    js.q_rad += kDt * js.qd_rad_s;
    for (int i = 0; i < lwr::kDof; ++i) js.qd_rad_s(i) += rng.uniform(-0.05, 0.05);
  } else if (kind < 0.4) {
    js.q_rad = tgt::randomPosture(rng, 0.95);
    js.qd_rad_s = tgt::randomVelocity(rng, rng.uniform(0, 1));
  } else {  // a jump to a posture near the limits at speed
    js.q_rad = nearLimitPosture(rng, rng.uniform(0.2, 1.0));
    js.qd_rad_s = fastVelocity(rng, js.q_rad);
  }
  js.valid = rng.uniform(0, 1) > 0.05;
  js.stamp_s = rng.uniform(0, 1) < 0.1 ? now_s - rng.uniform(0.0, 0.015) : now_s;
  const double bad = rng.uniform(0, 1);
  if (bad < 0.01) js.qd_rad_s(static_cast<int>(rng.next() % 7U)) = std::nan("");
  if (bad > 0.99) js.q_rad(static_cast<int>(rng.next() % 7U)) = HUGE_VAL;
  return js;
}

hal::ObstacleMsg randomObstacle(tgt::Rng& rng, double now_s, const Vec3<double>& ee,
                                const hal::ObstacleMsg* prev) {
  if (prev != nullptr && rng.uniform(0, 1) < 0.25) {  // the same (stale) message again
    hal::ObstacleMsg ob = *prev;
    ob.valid = rng.uniform(0, 1) < 0.5 ? false : ob.valid;
    return ob;
  }
  hal::ObstacleMsg ob;
  const double shape = rng.uniform(0, 1);
  ob.shape = shape < 0.6   ? hal::ObstacleShape::kSphere
             : shape < 0.8 ? hal::ObstacleShape::kBox
                           : hal::ObstacleShape::kCapsule;
  ob.radius_m = rng.uniform(0.02, 0.3);
  ob.half_extents_m =
      Vec3<double>(rng.uniform(0.02, 0.3), rng.uniform(0.02, 0.3), rng.uniform(0.02, 0.3));
  ob.position_m = ee + rng.uniform(-0.05, 1.9) * randomDirection(rng);
  ob.segment_end_m = ob.position_m + rng.uniform(0.0, 0.5) * randomDirection(rng);
  ob.has_velocity = rng.uniform(0, 1) < 0.7;
  ob.velocity_m_s = rng.uniform(0.0, 2.0) * randomDirection(rng);
  ob.valid = rng.uniform(0, 1) > 0.2;
  ob.stamp_s = rng.uniform(0, 1) < 0.3 ? now_s - rng.uniform(0.0, 0.15) : now_s;
  const double bad = rng.uniform(0, 1);
  if (bad < 0.01) ob.position_m.x() = std::nan("");
  if (bad > 0.99) ob.velocity_m_s.y() = 50.0;  // implausible speed
  return ob;
}

Knobs randomKnobs(tgt::Rng& rng) {
  Knobs k;
  k.variant = 1 + static_cast<int>(rng.next() % 3U);
  k.scenario_E = rng.uniform(0, 1) < 0.4;
  k.payload_estimator = rng.uniform(0, 1) < 0.5;
  k.obstacle_filter = rng.uniform(0, 1) < 0.4;
  k.retreat = rng.uniform(0, 1) < 0.7;
  k.time_scaling = rng.uniform(0, 1) < 0.3;
  k.whole_arm = rng.uniform(0, 1) < 0.5;
  return k;
}

// Tick k of a candidate, regenerated (times of later ticks keep their offsets).
void regenerateTick(tgt::Rng& rng, Candidate& c, int k) {
  const hal::JointStateMsg* pjs = k > 0 ? &c.js[k - 1] : nullptr;
  const hal::ObstacleMsg* pob = k > 0 ? &c.ob[k - 1] : nullptr;
  c.js[k] = randomJointState(rng, c.now_s[k], pjs);
  const bool finite_q = c.js[k].q_rad.allFinite();
  Vec3<double> near = finite_q ? eePosition(c.js[k].q_rad) : Vec3<double>(0.5, 0, 0.5);
  // With the whole-arm rows, half of the obstacles are placed about a link instead.
  if (c.knobs.whole_arm && finite_q && rng.uniform(0, 1) < 0.5)
    near = linkPoint(rng, c.js[k].q_rad);
  c.ob[k] = randomObstacle(rng, c.now_s[k], near, pob);
}

Candidate randomCandidate(tgt::Rng& rng) {
  Candidate c;
  c.knobs = randomKnobs(rng);
  c.n_ticks = 1 + static_cast<int>(rng.next() % static_cast<std::uint64_t>(kMaxTicks));
  double t = 0.0;
  for (int k = 0; k < c.n_ticks; ++k) {
    c.now_s[k] = t;
    regenerateTick(rng, c, k);
    t += rng.uniform(0, 1) < 0.85 ? kDt : rng.uniform(kDt, 0.02);
  }
  return c;
}

// One to three small or large changes of a candidate.
Candidate mutate(tgt::Rng& rng, const Candidate& parent) {
  Candidate c = parent;
  const int changes = 1 + static_cast<int>(rng.next() % 3U);
  for (int m = 0; m < changes; ++m) {
    const int k = static_cast<int>(rng.next() % static_cast<std::uint64_t>(c.n_ticks));
    const int j = static_cast<int>(rng.next() % 7U);
    switch (rng.next() % 10U) {
      case 0:
        c.js[k].q_rad(j) += rng.uniform(-0.03, 0.03);
        break;
      case 1:
        c.js[k].qd_rad_s(j) += rng.uniform(-0.2, 0.2) * g_limits.qd_max_rad_s(j);
        break;
      case 2:
        c.ob[k].position_m += rng.uniform(0.0, 0.08) * randomDirection(rng);
        break;
      case 3:
        c.ob[k].velocity_m_s += rng.uniform(0.0, 0.5) * randomDirection(rng);
        break;
      case 4:
        c.ob[k].valid = !c.ob[k].valid;
        break;
      case 5:
        c.ob[k].stamp_s = c.now_s[k] - rng.uniform(0.0, 0.15);
        break;
      case 6: {  // a different configuration knob
        Knobs r = randomKnobs(rng);
        const std::uint64_t which = rng.next() % 6U;
        if (which == 0) c.knobs.variant = r.variant;
        if (which == 1) c.knobs.payload_estimator = !c.knobs.payload_estimator;
        if (which == 2) c.knobs.obstacle_filter = !c.knobs.obstacle_filter;
        if (which == 3) c.knobs.retreat = !c.knobs.retreat;
        if (which == 4) c.knobs.scenario_E = !c.knobs.scenario_E;
        if (which == 5) c.knobs.whole_arm = !c.knobs.whole_arm;
        break;
      }
      case 7:
        regenerateTick(rng, c, k);
        break;
      case 8:  // one tick more (a new one at the end) or one less (the first dropped)
        if (c.n_ticks < kMaxTicks && rng.uniform(0, 1) < 0.5) {
          c.now_s[c.n_ticks] = c.now_s[c.n_ticks - 1] + kDt;
          ++c.n_ticks;
          regenerateTick(rng, c, c.n_ticks - 1);
        } else if (c.n_ticks > 1) {
          for (int i = 1; i < c.n_ticks; ++i) {
            c.now_s[i - 1] = c.now_s[i];
            c.js[i - 1] = c.js[i];
            c.ob[i - 1] = c.ob[i];
          }
          --c.n_ticks;
        }
        break;
      default:  // the tick nearer or farther in time (latency of both messages)
        c.js[k].stamp_s = c.now_s[k] - rng.uniform(0.0, 0.01);
        break;
    }
  }
  return c;
}

// Budget class of a configuration (qp::controllerSettings): 1 for the cone variants.
int budgetClass(const Knobs& k) {
  if (control::isConeVariant(static_cast<control::EnergyVariant>(k.variant))) return 1;
  return k.whole_arm ? 2 : 0;
}

// Runs a candidate on a freshly configured controller; out (optional) gets every tick.
Scored run(const Candidate& c, const control::TrajectoryParams& traj, TickOutput* out) {
  Scored s;
  s.c = c;
  if (!lwr::ok(g_ctrl.configure(makeConfig(c.knobs), traj))) {
    std::fprintf(stderr, "budget_search: configuration rejected\n");
    std::exit(1);
  }
  hal::TorqueCommandMsg cmd;
  control::StepReport report;
  for (int k = 0; k < c.n_ticks; ++k) {
    g_ctrl.step(c.js[k], c.ob[k], c.now_s[k], cmd, report);
    const int rounds = report.qp_solved ? g_ctrl.lastSolution().outer_iterations : 0;
    const int iterations = (report.qp_solved ? report.iterations : 0) + report.retreat_iterations;
    const long effort = kWorkWeight * report.solver_work + iterations;
    if (effort > s.score) {
      s.score = effort;
      s.worst_tick = k;
      s.iterations = iterations;
      s.cone_rounds = rounds;
    }
    if (out != nullptr) out[k] = TickOutput{cmd.tau_Nm, cmd.status_word, cmd.fault_flags, effort};
  }
  return s;
}

bool sameTick(const Candidate& a, const Candidate& b, int k) {
  return a.now_s[k] == b.now_s[k] && a.js[k].stamp_s == b.js[k].stamp_s &&
         a.js[k].valid == b.js[k].valid && a.js[k].q_rad == b.js[k].q_rad &&
         a.js[k].qd_rad_s == b.js[k].qd_rad_s && a.ob[k].stamp_s == b.ob[k].stamp_s &&
         a.ob[k].valid == b.ob[k].valid && a.ob[k].position_m == b.ob[k].position_m &&
         a.ob[k].velocity_m_s == b.ob[k].velocity_m_s;
}

bool sameKnobs(const Knobs& x, const Knobs& y) {
  return x.variant == y.variant && x.scenario_E == y.scenario_E &&
         x.payload_estimator == y.payload_estimator && x.obstacle_filter == y.obstacle_filter &&
         x.retreat == y.retreat && x.time_scaling == y.time_scaling && x.whole_arm == y.whole_arm;
}

// Same knobs and inputs (a mutation that changed nothing, or only an unused field).
bool sameCandidate(const Candidate& a, const Candidate& b) {
  if (a.n_ticks != b.n_ticks || !sameKnobs(a.knobs, b.knobs)) return false;
  for (int k = 0; k < a.n_ticks; ++k) {
    if (!sameTick(a, b, k)) return false;
  }
  return true;
}

// The worst `keep` distinct candidates found, best (worst score) first.
class Pool {
 public:
  explicit Pool(std::size_t keep) : keep_(keep), family_cap_(std::max<std::size_t>(1, keep / 8)) {}
  void offer(const Scored& s) {
    if (pool_.size() == keep_ && s.score <= pool_.back().score) return;
    // At most family_cap_ entries per configuration, so that the kept set spans several
    // shapes (variants, estimator, filter, retreat) instead of 200 copies of one.
    std::size_t family = 0, weakest = 0;
    for (std::size_t i = 0; i < pool_.size(); ++i) {
      if (pool_[i].score == s.score && sameCandidate(pool_[i].c, s.c)) return;
      if (sameKnobs(pool_[i].c.knobs, s.c.knobs)) {
        ++family;
        weakest = i;
      }
    }
    if (family >= family_cap_) {
      if (s.score <= pool_[weakest].score) return;
      pool_.erase(pool_.begin() + static_cast<std::ptrdiff_t>(weakest));
    }
    auto at = std::upper_bound(pool_.begin(), pool_.end(), s,
                               [](const Scored& a, const Scored& b) { return a.score > b.score; });
    pool_.insert(at, s);
    if (pool_.size() > keep_) pool_.pop_back();
  }
  const std::vector<Scored>& items() const { return pool_; }
  // A parent for mutation, biased towards the worst.
  const Candidate& pick(tgt::Rng& rng) const {
    const double u = rng.uniform(0, 1);
    const auto i = static_cast<std::size_t>(u * u * static_cast<double>(pool_.size()));
    return pool_[std::min(i, pool_.size() - 1)].c;
  }

 private:
  std::size_t keep_;
  std::size_t family_cap_;
  std::vector<Scored> pool_;
};

// Appends one pack (replay_format.hpp) of candidate c with the host's outputs.
void writePack(std::FILE* f, const Candidate& c, const control::TrajectoryParams& traj) {
  TickOutput out[kMaxTicks];
  (void)run(c, traj, out);
  control::ControllerConfig cfg = makeConfig(c.knobs);
  control::TrajectoryParams t = traj;
  double config[tgt::kMaxConfigDoubles];
  tgt::ConfigWriter w{config};
  tgt::visitConfig(w, cfg, t);
  const std::uint32_t head[4] = {tgt::kReplayMagic, tgt::kReplayVersion,
                                 static_cast<std::uint32_t>(w.n),
                                 static_cast<std::uint32_t>(c.n_ticks)};
  std::fwrite(head, sizeof head, 1, f);  // x86-64 and both Arm targets are little-endian
  std::fwrite(config, sizeof(double), static_cast<std::size_t>(w.n), f);
  for (int k = 0; k < c.n_ticks; ++k) {
    tgt::ReplayTick tick;
    tick.now_s = c.now_s[k];
    tick.js = c.js[k];
    tick.ob = c.ob[k];
    tick.tau_Nm = out[k].tau_Nm;
    tick.status_word = out[k].status_word;
    tick.fault_flags = out[k].fault_flags;
    double record[tgt::kReplayFields];
    tgt::encodeTick(k, tick, record);
    std::fwrite(record, sizeof record, 1, f);
  }
}

bool writeBundle(const std::string& path, const std::vector<Candidate>& cs,
                 const control::TrajectoryParams& traj) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) {
    std::fprintf(stderr, "budget_search: cannot write %s\n", path.c_str());
    return false;
  }
  const std::uint32_t head[3] = {tgt::kBundleMagic, tgt::kBundleVersion,
                                 static_cast<std::uint32_t>(cs.size())};
  std::fwrite(head, sizeof head, 1, f);
  for (const Candidate& c : cs) writePack(f, c, traj);
  return std::fclose(f) == 0;
}

const char* variantName(int v) { return control::toString(static_cast<control::EnergyVariant>(v)); }

void describe(const Scored& s) {
  const Knobs& k = s.c.knobs;
  std::printf(
      "  score %ld (tick %d of %d: %d active-set steps, %d cone rounds) %s %s payload=%d "
      "filter=%d retreat=%d time_scaling=%d whole_arm=%d\n",
      s.score, s.worst_tick, s.c.n_ticks, s.iterations, s.cone_rounds, variantName(k.variant),
      k.scenario_E ? "E" : "C", k.payload_estimator, k.obstacle_filter, k.retreat, k.time_scaling,
      k.whole_arm);
}

struct Options {
  std::string out_dir;
  long candidates = 20000;
  long keep = 200;
  long random_ticks = 10000;
  std::uint64_t seed = 17;
};

constexpr const char* kUsage =
    "usage: budget_search OUT_DIR [--candidates N] [--keep N] [--seed S] [--random-ticks N]\n";

void printHelp() {
  std::printf(
      "%s\n"
      "Worst-case hunt of the tick certificate (docs/targets.md section 4, \"Tick\n"
      "certificate\"): scores 1-5 tick input sequences by the priced solver work of their\n"
      "worst tick on the host (random, then mutation of the worst) and writes, with the\n"
      "host's outputs, for target_replay on the boards:\n"
      "  OUT_DIR/hunt.bundle         the worst KEEP sequences of each budget class (the\n"
      "                              signed energy row, the cone variants)\n"
      "  OUT_DIR/random.bundle       random sequences, at least RANDOM_TICKS ticks\n"
      "  OUT_DIR/certificate.bundle  both (target_replay ... certificate, M7 image)\n\n"
      "  --candidates N    sequences scored (default 20000; 1 <= N <= 1e9)\n"
      "  --keep N          worst sequences kept per budget class (default 200; 1 <= N <= 100000)\n"
      "  --seed S          seed of the search (default 17; 0 <= S <= 2^62)\n"
      "  --random-ticks N  ticks of the random bundle (default 10000; 1 <= N <= 1e7)\n"
      "  --help            this text\n",
      kUsage);
}

struct NumericFlag {
  const char* name;
  long lo, hi;
  long* value;
};

// 0: usable; 1: --help printed; 2: bad command line (message printed).
int parse(int argc, char** argv, Options& o) {
  if (argc >= 2 && (std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0)) {
    printHelp();
    return 1;
  }
  if (argc < 2 || argv[1][0] == '-' || (argc % 2) != 0) {
    std::fprintf(stderr, "%s", kUsage);
    return 2;
  }
  o.out_dir = argv[1];
  long seed = static_cast<long>(o.seed);
  const NumericFlag flags[] = {{"--candidates", 1, 1000000000L, &o.candidates},
                               {"--keep", 1, 100000, &o.keep},
                               {"--seed", 0, 1L << 62, &seed},
                               {"--random-ticks", 1, 10000000L, &o.random_ticks}};
  for (int i = 2; i + 1 < argc; i += 2) {
    const NumericFlag* f = nullptr;
    for (const NumericFlag& c : flags)
      if (std::strcmp(argv[i], c.name) == 0) f = &c;
    if (f == nullptr) {
      std::fprintf(stderr, "budget_search: unknown argument %s (--help lists the options)\n",
                   argv[i]);
      return 2;
    }
    if (!lwr::cli::parseLong(argv[i + 1], f->lo, f->hi, *f->value)) {
      lwr::cli::reportBadNumber("budget_search", f->name, argv[i + 1], static_cast<double>(f->lo),
                                static_cast<double>(f->hi));
      return 2;
    }
  }
  o.seed = static_cast<std::uint64_t>(seed);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  if (const int rc = parse(argc, argv, o); rc != 0) return rc == 1 ? 0 : 2;
  const control::TrajectoryParams traj = makeTrajectory();
  tgt::Rng rng(o.seed);
  // One pool per budget class (0: the signed energy row, 1: the cone variants, 2: the signed
  // row with the whole-arm rows), each keeping the worst `keep`: the classes have their own
  // tick budgets or outside parts.
  constexpr int kClasses = 3;
  const auto keep = static_cast<std::size_t>(o.keep);
  Pool pools[kClasses] = {Pool(keep), Pool(keep), Pool(keep)};
  const long random_phase = o.candidates / 2;  // then mutations of the worst found
  constexpr long kBinWork = 32000;             // histogram bins of the worst tick's priced work
  std::vector<long> histogram(9, 0);
  for (long n = 0; n < o.candidates; ++n) {
    // A class with nothing kept yet (a small --candidates) has no parent: a random one.
    const auto cls = static_cast<std::size_t>(n % kClasses);
    const bool mutating = n >= random_phase && !pools[cls].items().empty();
    Candidate c = mutating ? mutate(rng, pools[cls].pick(rng)) : randomCandidate(rng);
    // The mutation phase alternates between the classes; keep the parent's class.
    if (n >= random_phase) {
      c.knobs.variant = cls == 1 ? std::max(2, c.knobs.variant) : 1;
      c.knobs.whole_arm = cls == 2;
    }
    const Scored s = run(c, traj, nullptr);
    histogram[static_cast<std::size_t>(std::min(8L, s.score / kWorkWeight / kBinWork))]++;
    pools[budgetClass(c.knobs)].offer(s);
  }
  std::printf("budget_search: %ld candidates (seed %llu), worst %zu + %zu + %zu kept\n",
              o.candidates, static_cast<unsigned long long>(o.seed), pools[0].items().size(),
              pools[1].items().size(), pools[2].items().size());
  for (std::size_t b = 0; b < histogram.size(); ++b) {
    std::printf("  priced work %6ld-%6ld: %ld\n", kBinWork * static_cast<long>(b),
                kBinWork * static_cast<long>(b + 1) - 1, histogram[b]);
  }
  std::vector<Candidate> worst;
  const char* class_names[kClasses] = {"row", "cone", "whole_arm"};
  for (int cls = 0; cls < kClasses; ++cls) {
    const std::vector<Scored>& items = pools[cls].items();
    for (std::size_t i = 0; i < std::min<std::size_t>(3, items.size()); ++i) describe(items[i]);
    std::printf("METRIC budget_search_worst_work_%s %ld\n", class_names[cls],
                items.empty() ? 0L : items.front().score / kWorkWeight);
    for (const Scored& s : items) worst.push_back(s.c);
  }
  std::printf("METRIC budget_search_candidates %ld\n", o.candidates);
  // Random equivalence sequences: a separate stream, so that the pack does not depend on
  // the search's count.
  tgt::Rng random_rng(o.seed ^ 0x5EEDULL);
  std::vector<Candidate> random;
  long random_ticks = 0;
  while (random_ticks < o.random_ticks) {
    random.push_back(randomCandidate(random_rng));
    random_ticks += random.back().n_ticks;
  }
  std::printf("METRIC budget_search_random_ticks %ld\n", random_ticks);
  std::vector<Candidate> both = worst;
  both.insert(both.end(), random.begin(), random.end());
  const bool ok = writeBundle(o.out_dir + "/hunt.bundle", worst, traj) &&
                  writeBundle(o.out_dir + "/random.bundle", random, traj) &&
                  writeBundle(o.out_dir + "/certificate.bundle", both, traj);
  return ok && !worst.empty() ? 0 : 1;
}
