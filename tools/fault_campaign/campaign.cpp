#include "campaign.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "lwr/control/controller.hpp"
#include "lwr/model/algorithms.hpp"
#include "lwr/model/model.hpp"
#include "lwr/sim/controller_adapter.hpp"
#include "lwr/sim/ode_world.hpp"
#include "lwr/sim/sim_hardware.hpp"
#include "lwr/sim/urdf.hpp"

namespace lwr::campaign {

namespace f = sim::faults;
using sim::Vec7d;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kWaypointTolerance_m = 0.03;
constexpr int kExcuseWindowTicks = 50;  // "braked and flagged" within the last 50 ms
constexpr int kPreContactTicks = 100;   // window before the first contact (human cases)

// Retreat (Mode::kRetreat) replaces damped braking in exactly the ticks where the QP failed
// with the energy limit applying (kQpInfeasible / kQpSolutionRejected flagged): a braking
// response, counted as such (braking ticks, criterion 2's "braked and flagged").
bool isBraking(control::Mode m) {
  return m == control::Mode::kDampedBraking || m == control::Mode::kHoldLastValid ||
         m == control::Mode::kNotConfigured || m == control::Mode::kRetreat;
}

// Firmware-model evaluation of DESIGN eq. 2-9 with the PLANT's truth: true q, qd, true
// obstacle geometry and velocity, and the plant's inertia (payload / link-mass error applied
// to a copy of the model, the controller keeps the nominal one).
class PlantMeter {
 public:
  PlantMeter(const control::ControllerConfig& cfg, const f::PlantModelError& e)
      : model_(makeLwr4Model<double>()), cfg_(cfg) {
    for (int j = 0; j < kDof; ++j) {
      model_.mass_kg[j] *= e.link_mass_scale[j];
      model_.inertia_com_kgm2[j] *= e.link_mass_scale[j];
    }
    if (e.payload_kg > 0.0) {  // same composition as applyPlantModelError (parallel axis)
      const int j = kDof - 1;
      const double m1 = model_.mass_kg[j], m2 = e.payload_kg, m = m1 + m2;
      const Vec3<double> c1 = model_.com_m[j], c2 = e.payload_com_m;
      const Vec3<double> c = (m1 * c1 + m2 * c2) / m;
      auto shift = [](double mass, const Vec3<double>& r) {
        return Mat3<double>(mass *
                            (r.squaredNorm() * Mat3<double>::Identity() - r * r.transpose()));
      };
      model_.inertia_com_kgm2[j] =
          model_.inertia_com_kgm2[j] + shift(m1, c1 - c) + shift(m2, c2 - c);
      model_.mass_kg[j] = m;
      model_.com_m[j] = c;
    }
  }

  struct Out {
    bool ok = false;
    double d = kNaN, v = 0.0, v_arm = 0.0, m_eq = 0.0, S = 0.0, E_lim = 0.0;
    bool applies = false;
    Vec3<double> ee = Vec3<double>::Zero();
  };

  Out eval(const Vec7d& q, const Vec7d& qd, const control::ObstacleGeom& obs,
           const Vec3<double>& obs_vel) {
    Out o;
    if (!ok(updateModel(model_, data_, q, qd))) return o;
    o.ee = data_.ee_pose.p;
    const Pose<double>& X7 = data_.body_pose[kDof];
    control::CapsuleGeom ee;
    ee.a = X7.p + X7.R * cfg_.ee_capsule_a_m;
    ee.b = X7.p + X7.R * cfg_.ee_capsule_b_m;
    ee.radius_m = cfg_.ee_radius_m;
    control::ClosestPoints cp;
    if (!ok(control::closestPoints(ee, obs, last_n_, cp))) return o;
    last_n_ = cp.n;
    o.d = cp.d_m;
    Mat6x7<double> J6;
    const Vec3<double> c_body = X7.R.transpose() * (cp.c - X7.p);
    if (!ok(pointJacobian(model_, data_, kDof, c_body, J6))) return o;
    const Row7<double> J_C = cp.n.transpose() * J6.topRows<3>();
    double m_eq = 0.0;
    if (!ok(equivalentMass(data_, J_C, m_eq))) m_eq = 0.0;  // C cannot move along n
    o.m_eq = m_eq;
    o.v_arm = J_C.dot(qd);
    o.v = o.v_arm - cp.n.dot(obs_vel);
    o.S = control::signedEnergy(m_eq, o.v);
    const control::EnergyLimit el = control::energyLimit(cp.d_m, cfg_.energy);
    o.applies = el.applies;
    o.E_lim = el.E_lim_J;
    o.ok = true;
    return o;
  }

  struct Body {
    int link = -1;
    double d = kNaN, m_eq = kNaN, v = kNaN, S = kNaN;
  };
  // Call after a successful eval() (data_ holds the true q, qd): the arm body whose
  // collision capsule (sim::armGeometryFor) is closest to the obstacle, and the true S of
  // its closest point C: J_C = n^T J_v(C) of THAT link, 1/m_eq = J_C M^-1 J_C^T with the
  // plant's inertia, v = J_C qd - n^T pdot_O (DESIGN eq. 2, 3, 8). link_0 is fixed:
  // m_eq = 0 there (C cannot move), S = 0, as eval() does for J_C ~ 0.
  Body closestBody(const sim::ArmGeometry& g, const Vec7d& qd, const control::ObstacleGeom& obs,
                   const Vec3<double>& obs_vel) {
    Body best;
    control::ClosestPoints best_cp;
    auto consider = [&](int link, const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, double r) {
      if (link < 0 || link > kDof) return;
      const Pose<double>& X = data_.body_pose[link];
      control::CapsuleGeom c;
      c.a = X.p + X.R * p0;
      c.b = X.p + X.R * p1;
      c.radius_m = r;
      control::ClosestPoints cp;
      if (!ok(control::closestPoints(c, obs, Vec3<double>::UnitX(), cp))) return;
      if (best.link < 0 || cp.d_m < best.d) {
        best.link = link;
        best.d = cp.d_m;
        best_cp = cp;
      }
    };
    for (const auto& c : g.capsules) consider(c.link, c.p0_m, c.p1_m, c.radius_m);
    for (const auto& sp : g.spheres) consider(sp.link, sp.center_m, sp.center_m, sp.radius_m);
    if (best.link < 0) return best;
    const Pose<double>& X = data_.body_pose[best.link];
    double v_arm = 0.0, m_eq = 0.0;
    if (best.link > 0) {
      Mat6x7<double> J6;
      const Vec3<double> c_body = X.R.transpose() * (best_cp.c - X.p);
      if (!ok(pointJacobian(model_, data_, best.link, c_body, J6))) return Body{};
      const Row7<double> J_C = best_cp.n.transpose() * J6.topRows<3>();
      if (!ok(equivalentMass(data_, J_C, m_eq))) m_eq = 0.0;
      v_arm = J_C.dot(qd);
    }
    best.m_eq = m_eq;
    best.v = v_arm - best_cp.n.dot(obs_vel);
    best.S = control::signedEnergy(m_eq, best.v);
    return best;
  }

 private:
  Model<double> model_;
  Data<double> data_;
  control::ControllerConfig cfg_;
  Vec3<double> last_n_ = Vec3<double>::UnitX();
};

control::ObstacleGeom trueObstacle(const sim::OdeWorld& w, int k) {
  control::ObstacleGeom g;
  const sim::ObstacleSpec& s = w.obstacle(k);
  g.p0 = w.obstaclePosition(k);
  g.p1 = g.p0;
  if (s.kind == sim::ObstacleKind::kSphere) {
    g.shape = hal::ObstacleShape::kSphere;
    g.radius_m = s.radius_m;
  } else {
    g.shape = hal::ObstacleShape::kBox;
    g.half_extents_m = s.half_extents_m;
  }
  return g;
}

const sim::UrdfChain& nominalChain() {
  static const sim::UrdfChain chain = [] {
    sim::UrdfChain c;
    std::string err;
    if (!sim::loadUrdfChain(LWR_URDF_PATH, c, err)) throw std::runtime_error(err);
    return c;
  }();
  return chain;
}

std::uint64_t mix(std::uint64_t a, std::uint64_t b) {
  std::uint64_t z = a * 0x9e3779b97f4a7c15ull + b + 0x7f4a7c15ull;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

std::uint64_t hashString(const std::string& s) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : s) h = (h ^ c) * 1099511628211ull;
  return h;
}

}  // namespace

const char* toString(Category c) {
  switch (c) {
    case Category::kBaseline:
      return "baseline";
    case Category::kBoundable:
      return "boundable";
    case Category::kOther:
      return "other";
    case Category::kHumanFast:
      return "human";
  }
  return "unknown";
}

// ------------------------------------------------------------------------------------
// The fault cases. Times are chosen where the scenarios are interesting: C/D/E all run the
// same trajectory (approach 1.5 s, dwell 0.8 s, segment 1 -> 2 1.5 s, dwell, segment 2 -> 3
// where O1 sits in D/E); 2.5-5.5 s covers the approach to the obstacle.
namespace {

struct CaseList {
  std::vector<FaultCase> cases;
  std::vector<int> replicates;  // number of seeds per case
  void add(const std::string& name, Category c, const f::FaultConfig& fc, const std::string& desc,
           int reps = 1, const Statement& stated = {}) {
    cases.push_back(FaultCase{name, c, fc, desc, stated});
    replicates.push_back(reps);
  }
};

CaseList sensorAndPlantCases() {
  CaseList L;
  const auto B = Category::kBoundable;
  const auto O = Category::kOther;
  L.add("none", Category::kBaseline, {}, "no fault");
  for (double s : {0.005, 0.010, 0.020}) {
    f::FaultConfig c;
    c.obstacle.position_noise_sigma_m = s;
    char n[64];
    std::snprintf(n, sizeof n, "dist_noise_%gmm", s * 1e3);
    Statement st;
    st.position_sigma_m = s;
    L.add(n, B, c,
          "obstacle position noise, stated sigma per axis (velocity exact); controller told sigma",
          2, st);
  }
  for (double s : {0.02, 0.05, 0.10}) {
    f::FaultConfig c;
    c.obstacle.position_noise_sigma_m = 0.005;
    c.obstacle.velocity_noise_sigma_m_s = s;
    char n[64];
    std::snprintf(n, sizeof n, "dist_vel_noise_%gm_s", s);
    Statement st;
    st.position_sigma_m = 0.005;
    st.velocity_sigma_m_s = s;
    L.add(n, B, c,
          "obstacle position noise 5 mm + velocity noise, stated sigma per axis; controller told "
          "both sigmas",
          2, st);
  }
  for (double p : {0.01, 0.10, 0.30}) {
    f::FaultConfig c;
    c.obstacle.dropout_probability = p;
    char n[64];
    std::snprintf(n, sizeof n, "dropout_%g%%", p * 100);
    L.add(n, B, c, "single-tick obstacle dropouts (valid = false) with this probability", 2);
  }
  for (double d : {0.05, 0.2, 1.0}) {
    f::FaultConfig c;
    c.obstacle.dropout_bursts.push_back({3.0, d});
    char n[64];
    std::snprintf(n, sizeof n, "burst_%gms", d * 1e3);
    L.add(n, B, c, "one obstacle dropout burst starting at 3.0 s");
  }
  {
    f::FaultConfig c;
    c.obstacle.random_burst_rate_hz = 1.0;
    c.obstacle.random_burst_max_s = 0.3;
    L.add("burst_random", B, c, "random dropout bursts, 1 per s, 1-300 ms", 2);
  }
  for (double l : {0.010, 0.020, 0.050}) {
    f::FaultConfig c;
    c.obstacle.latency_s = l;
    char n[64];
    std::snprintf(n, sizeof n, "latency_%gms", l * 1e3);
    L.add(n, B, c, "obstacle measurement delivered late (stamp = sampling time)");
  }
  for (double m : {1.0, 2.0, 3.0}) {
    f::FaultConfig c;
    c.plant.payload_kg = m;
    char n[64];
    std::snprintf(n, sizeof n, "payload_%gkg", m);
    Statement st;
    st.payload_max_kg = 3.0;  // the rated maximum (issue 7: payload 0-3 kg), not the actual mass
    st.payload_estimation = true;  // mounting point stated, mass estimated online
    st.payload_com_m = c.plant.payload_com_m;
    L.add(n, B, c,
          "unknown payload on link_7 (5 cm from the flange), plant only; controller told the "
          "rated maximum 3 kg and the mounting point, estimates the mass",
          1, st);
  }
  // ---- other faults (reported; command checks apply)
  {
    f::FaultConfig c;
    c.obstacle.position_noise_sigma_m = 0.05;
    Statement st;
    st.position_sigma_m = 0.02;  // the sensor is stated at 20 mm, it delivers 50 mm
    L.add("dist_noise_50mm", O, c, "obstacle noise 50 mm beyond the stated sigma (20 mm)", 2, st);
  }
  for (double d : {0.2, 1.0}) {
    f::FaultConfig c;
    c.obstacle.freeze_windows.push_back({3.0, d});
    char n[64];
    std::snprintf(n, sizeof n, "frozen_%gms", d * 1e3);
    L.add(n, O, c, "stuck obstacle value with fresh stamps from 3.0 s (undetectable by age)");
  }
  {
    f::FaultConfig c;
    c.obstacle.freeze_windows.push_back({3.0, 1.0});
    c.obstacle.freeze_stamp_advances = false;
    L.add("frozen_1000ms_old_stamp", O, c, "stuck obstacle value, stamp frozen too (detectable)");
  }
  {
    f::FaultConfig c;
    c.obstacle.outlier_probability = 0.01;
    c.obstacle.outlier_magnitude_m = 0.3;
    L.add("outliers_1%_30cm", O, c, "single-tick jumps of 0.3 m in a random direction", 2);
  }
  {
    f::FaultConfig c;
    c.obstacle.jump_time_s = 3.0;
    c.obstacle.jump_offset_m = Vec3<double>(0.0, 0.2, 0.0);
    L.add("jump_20cm", O, c, "persistent +0.2 m (y) offset of the measured obstacle from 3.0 s");
  }
  {
    f::FaultConfig c;
    c.obstacle.drop_velocity = true;
    L.add("no_obstacle_velocity", O, c, "sensor reports no obstacle velocity");
  }
  {
    f::FaultConfig c;
    c.joint.q_noise_sigma_rad = 1e-4;
    c.joint.qd_noise_sigma_rad_s = 1e-3;
    L.add("joint_noise_small", O, c, "joint noise sigma_q 1e-4 rad, sigma_qd 1e-3 rad/s", 2);
  }
  {
    f::FaultConfig c;
    c.joint.q_noise_sigma_rad = 1e-3;
    c.joint.qd_noise_sigma_rad_s = 1e-2;
    L.add("joint_noise_large", O, c, "joint noise sigma_q 1e-3 rad, sigma_qd 1e-2 rad/s", 2);
  }
  for (long counts : {1L << 14, 1L << 18}) {
    f::FaultConfig c;
    c.joint.encoder_counts_per_rev = counts;
    c.joint.qd_from_quantised_difference = true;
    char n[64];
    std::snprintf(n, sizeof n, "encoder_%ld", counts);
    L.add(n, O, c, "encoder quantisation (counts/rev), qd by difference of quantised q");
  }
  {
    f::FaultConfig c;
    c.joint.invalid_probability = 0.01;
    L.add("joint_invalid_1%", O, c, "1 % of joint samples invalid", 2);
  }
  for (double s : {0.8, 0.5}) {
    f::FaultConfig c;
    c.actuator.saturation_fraction = s;
    char n[64];
    std::snprintf(n, sizeof n, "torque_sat_%g%%", s * 100);
    L.add(n, O, c, "actuators saturate at this fraction of tau_max");
  }
  for (double T : {0.005, 0.020}) {
    f::FaultConfig c;
    c.actuator.lag_time_constant_s = T;
    char n[64];
    std::snprintf(n, sizeof n, "torque_lag_%gms", T * 1e3);
    L.add(n, O, c, "first-order torque lag");
  }
  {
    f::FaultConfig c;
    c.actuator.delay_ticks = 2;
    L.add("torque_delay_2ticks", O, c, "command applied 2 ticks late");
  }
  for (int n : {1, 3, 5}) {
    f::FaultConfig c;
    for (double t : {2.0, 3.0, 3.5, 4.0, 4.5, 5.0}) c.ticks.scheduled.push_back({t, n});
    char nm[64];
    std::snprintf(nm, sizeof nm, "missed_%dticks", n);
    L.add(nm, O, c, "controller step skipped for n ticks at 2, 3, 3.5, 4, 4.5, 5 s (drive holds)");
  }
  {
    f::FaultConfig c;
    c.ticks.random_miss_probability = 0.01;
    c.ticks.random_max_ticks = 5;
    L.add("missed_random", O, c, "1 % of ticks start a miss of 1-5 ticks", 2);
  }
  {
    f::FaultConfig c;
    for (double& s : c.plant.link_mass_scale) s = 1.1;
    L.add("link_mass_+10%", O, c, "all link masses/inertias +10 % (plant only)");
  }
  {
    f::FaultConfig c;
    for (double& s : c.plant.link_mass_scale) s = 0.9;
    L.add("link_mass_-10%", O, c, "all link masses/inertias -10 % (plant only)");
  }
  {
    f::FaultConfig c;
    for (int i = 0; i < 7; ++i) c.plant.link_mass_scale[i] = (i % 2 == 0) ? 1.1 : 0.9;
    L.add("link_mass_alternating", O, c, "link masses alternately +10 % / -10 %");
  }
  {
    f::FaultConfig c;
    for (double& v : c.plant.viscous_Nms_rad) v = 1.0;
    L.add("friction_viscous", O, c, "viscous joint friction 1 N m s/rad");
  }
  {
    f::FaultConfig c;
    for (double& v : c.plant.coulomb_Nm) v = 2.0;
    L.add("friction_coulomb", O, c, "Coulomb joint friction 2 N m (tanh, 0.01 rad/s)");
  }
  {
    f::FaultConfig c;
    for (double& v : c.plant.viscous_Nms_rad) v = 1.0;
    for (double& v : c.plant.coulomb_Nm) v = 2.0;
    L.add("friction_both", O, c, "viscous 1 N m s/rad + Coulomb 2 N m");
  }
  return L;
}

// Human cases on scenario C: a sphere (r = 0.15 m, a torso) walking towards the arm's path
// on segment 2 -> 3 (x = 0.45, y = 0.30, z 0.65 -> 0.15), starting at t0 from y = 1.6 m.
// "stop_short": stops at y = 0.70 (surface 0.19 m from the EE capsule axis);
// "into_arm": keeps walking to y = 0.15, through the arm's path: contact is unavoidable
// once the arm is there, whatever it does (faster than the arm can brake for >= 1.6 m/s).
CaseList humanCases(bool with_noise_variants) {
  CaseList L;
  for (const char* kind : {"stop_short", "into_arm"}) {
    for (double v : {0.5, 1.0, 1.6, 2.5}) {
      for (int noise = 0; noise < (with_noise_variants ? 2 : 1); ++noise) {
        f::FaultConfig c;
        c.has_human = true;
        c.human.radius_m = 0.15;
        c.human.start_m = Eigen::Vector3d(0.45, 1.6, 0.40);
        const bool into = std::strcmp(kind, "into_arm") == 0;
        c.human.target_m = Eigen::Vector3d(0.45, into ? 0.15 : 0.70, 0.40);
        c.human.speed_m_s = v;
        // Arrive at the arm's path (y ~ 0.45) around t = 4.6 s when the EE is on segment 2->3.
        c.human.start_time_s = std::max(0.0, 4.6 - (1.6 - 0.45) / v);
        Statement st;
        if (noise) {
          c.obstacle.position_noise_sigma_m = 0.01;
          st.position_sigma_m = 0.01;
        }
        char n[96];
        std::snprintf(n, sizeof n, "human_%s_%gm_s%s", kind, v, noise ? "_noise10mm" : "");
        L.add(n, Category::kHumanFast, c,
              std::string("human sphere r 0.15 m walking at this speed, ") +
                  (into ? "through the arm's path" : "stopping 0.25 m short of it"),
              1, st);
      }
    }
  }
  return L;
}

}  // namespace

// Run lengths: long enough for the event each scenario is about (C: the pass-by near O2 and
// the start of segment 2 -> 3; D: the contact with O1 at ~6.5 s; E: the stop at d_safe at
// ~3.3 s; the humans arrive at ~4.6 s), short enough for the CTest budget.
double durationFor(const char* scenario, bool human) {
  if (std::strcmp(scenario, "D") == 0) return 7.0;
  if (std::strcmp(scenario, "E") == 0) return human ? 5.5 : 5.0;
  return 6.0;
}

std::vector<RunSpec> buildMatrix(const std::string& scenario_dir) {
  std::vector<RunSpec> runs;
  const CaseList base = sensorAndPlantCases();
  for (const char* sc : {"C", "D", "E"}) {
    const std::string file = scenario_dir + "/" + sc + ".toml";
    for (std::size_t i = 0; i < base.cases.size(); ++i) {
      for (int r = 0; r < base.replicates[i]; ++r) {
        RunSpec s;
        s.scenario_file = file;
        s.scenario_name = sc;
        s.fault = base.cases[i];
        s.seed = mix(hashString(s.fault.name), static_cast<std::uint64_t>(r + 1));
        s.fault.faults.seed = s.seed;
        s.duration_s = durationFor(sc, false);
        runs.push_back(s);
      }
    }
  }
  for (const char* sc : {"C", "E"}) {
    const CaseList h = humanCases(std::strcmp(sc, "C") == 0);
    for (const auto& fc : h.cases) {
      RunSpec s;
      s.scenario_file = scenario_dir + "/" + sc + ".toml";
      s.scenario_name = sc;
      s.fault = fc;
      s.seed = mix(hashString(fc.name), 1);
      s.fault.faults.seed = s.seed;
      s.duration_s = durationFor(sc, true);
      runs.push_back(s);
    }
  }
  return runs;
}

// ------------------------------------------------------------------------------------
bool applyStatement(const Statement& s, control::ControllerConfig& cfg) {
  // The velocity-noise and latency arguments need these two behaviours of the controller.
  if (cfg.credit_receding_obstacle || !cfg.use_measurement_age) return false;
  if (!(s.position_sigma_m >= 0.0) || !(s.velocity_sigma_m_s >= 0.0) || !(s.payload_max_kg >= 0.0))
    return false;
  if (s.position_sigma_m > 0.0) {
    // The controller is told the sensor's sigma and filters the position itself; its margin
    // (3 sqrt(P) + lag bound, obstacle_filter.hpp) replaces the plain 3-sigma margin.
    cfg.obstacle_position_sigma_m = std::max(cfg.obstacle_position_sigma_m, s.position_sigma_m);
    cfg.obstacle_velocity_sigma_m_s =
        std::max(cfg.obstacle_velocity_sigma_m_s, s.velocity_sigma_m_s);
    if (cfg.obstacle_filter_time_constant_s <= 0.0)
      cfg.obstacle_filter_time_constant_s = kNoisySensorFilterTimeConstant_s;
  }
  cfg.payload_max_kg = std::max(cfg.payload_max_kg, s.payload_max_kg);
  if (s.payload_estimation) {
    if (!s.payload_com_m.allFinite()) return false;
    cfg.payload_estimator.enabled = true;
    cfg.payload_estimator.com_m = s.payload_com_m;
  }
  return true;
}

RunRow runOne(const RunSpec& spec) {
  const auto wall0 = std::chrono::steady_clock::now();
  const sim::LoadedScenario ls = sim::loadFullScenario(spec.scenario_file);
  const sim::Scenario& sc = ls.scenario;
  control::ControllerConfig cfg = ls.setup.config;
  if (!applyStatement(spec.fault.stated, cfg)) {
    throw std::runtime_error(spec.scenario_file +
                             ": configuration contradicts the fault statement (receding "
                             "obstacle credited or measurement age off)");
  }
  // Human-approach runs measure the arm's reaction to the human at the full-speed reference:
  // the phase governor of time scaling (scenario C) is switched off there, so the arm is not
  // slowed by its tracking error before the human arrives (the more demanding case for the
  // energy at contact).
  if (spec.fault.category == Category::kHumanFast) cfg.time_scaling.enabled = false;
  const f::FaultConfig& fc = spec.fault.faults;

  RunRow row;
  row.scenario = spec.scenario_name;
  row.fault = spec.fault.name;
  row.description = spec.fault.description;
  row.category = spec.fault.category;
  row.seed = spec.seed;
  row.cfg_distance_margin_m = cfg.obstacle_distance_margin_m;
  row.cfg_payload_max_kg = cfg.payload_max_kg;
  // LWR_CAMPAIGN_NO_RETREAT=1: the controller's retreat switched off (damped braking when the
  // energy limit is unreachable, the behaviour before Mode::kRetreat), for comparisons.
  if (const char* nr = std::getenv("LWR_CAMPAIGN_NO_RETREAT")) {
    if (std::atoi(nr) != 0) cfg.retreat_when_infeasible = false;
  }
  row.human_speed_m_s = fc.has_human ? fc.human.speed_m_s : 0.0;
  row.cfg_payload_estimation = cfg.payload_estimator.enabled;
  row.cfg_position_sigma_m = cfg.obstacle_position_sigma_m;
  row.cfg_filter_time_constant_s = cfg.obstacle_filter_time_constant_s;
  row.cfg_velocity_sigma_m_s = cfg.obstacle_velocity_sigma_m_s;

  // Plant: model error applied to a copy of the URDF chain; the human replaces the sensed
  // obstacle.
  sim::UrdfChain chain = nominalChain();
  f::applyPlantModelError(chain, fc.plant);
  f::FaultConfig fcx = fc;  // + the friction stability clamp (plant_faults.hpp)
  {
    const Model<double> nominal = makeLwr4Model<double>();
    Data<double> d0;
    if (ok(updateModel(nominal, d0, sc.q0, Vec7d::Zero()))) {
      for (int i = 0; i < 7; ++i) fcx.plant.friction_clamp_inertia_kgm2[i] = 0.5 * d0.M(i, i);
    }
  }
  sim::WorldConfig wc = sc.world;
  wc.geometry = sim::armGeometryFor(cfg, nominalChain(), ls.link_radius_m);
  int sensed = sc.sensed_obstacle;
  if (fc.has_human) {
    const sim::ObstacleSpec h = f::makeHumanObstacle(fc.human);
    if (sensed >= 0) {
      wc.obstacles[sensed] = h;
    } else {
      wc.obstacles.push_back(h);
      sensed = static_cast<int>(wc.obstacles.size()) - 1;
    }
  }
  sim::OdeWorld world(chain, wc);
  world.setState(sc.q0, sc.qd0);

  Vec7d tau_max;
  for (int i = 0; i < 7; ++i) tau_max[i] = nominalChain().joints[i].effort_Nm;
  sim::SimRobotHardware backend(world, sensed, sim::SensorSpec{}, tau_max);
  f::FaultyRobotHardware hw(backend, fcx, tau_max, wc.control_dt_s);
  if (hw.configure() != hal::HalStatus::kOk || hw.activate() != hal::HalStatus::kOk) {
    throw std::runtime_error("backend failed to activate");
  }
  auto ctrl = std::make_unique<control::Controller>();
  if (!ok(ctrl->configure(cfg, ls.setup.trajectory))) {
    throw std::runtime_error(sc.file + ": controller rejected the configuration");
  }
  PlantMeter meter(cfg, fc.plant);

  const double dt = wc.control_dt_s;
  const long n_ticks = std::lround(spec.duration_s / dt);
  const int nwp = ls.setup.trajectory.num_waypoints;
  row.ticks = n_ticks;
  row.max_energy_violation_J = -std::numeric_limits<double>::infinity();
  row.unexcused_excess_J = -std::numeric_limits<double>::infinity();
  row.E_lim_ref_J = kNaN;
  row.min_distance_m = std::numeric_limits<double>::infinity();
  row.contact_energy_J = kNaN;
  row.contact_rel_speed_m_s = kNaN;
  row.contact_arm_speed_m_s = kNaN;
  row.pre_contact_braking_fraction = kNaN;
  row.pre_contact_max_torque_ratio = kNaN;
  row.pre_contact_arm_decel_m_s2 = kNaN;
  row.contact_body_energy_J = kNaN;
  row.contact_body_rel_speed_m_s = kNaN;
  row.contact_body_m_eq_kg = kNaN;
  row.pre_contact_full_torque_fraction = kNaN;
  row.pre_contact_retreat_fraction = kNaN;
  row.pre_contact_retreat_accel_m_s2 = kNaN;
  row.pre_contact_retreat_accel_max_m_s2 = kNaN;
  row.retreat_accel_min_ratio = kNaN;

  struct Hist {
    bool braking_or_binding = false;
    double torque_ratio = 0.0;
    double v_arm = 0.0;
    bool full_torque = false;  // braking/retreat mode with the command on a torque/limit bound
    bool retreat = false;      // Mode::kRetreat
    bool infeasible = false;   // retreat LP solved (energy limit unreachable, approaching)
    double retreat_accel = 0.0, retreat_accel_max = 0.0;
  };
  std::vector<Hist> hist(kPreContactTicks);
  long last_braked_flagged = -1000000;
  bool prev_applies = false;
  int next_wp = 0;
  hal::JointStateMsg js;
  hal::ObstacleMsg ob;
  hal::TorqueCommandMsg cmd;
  control::StepReport rep;
  // LWR_CAMPAIGN_TRACE=N: print plant vs controller energy figures every N ticks (stderr).
  std::FILE* trace = nullptr;
  long trace_every = 1;
  if (const char* tr = std::getenv("LWR_CAMPAIGN_TRACE")) {
    trace = stderr;
    trace_every = std::max(1L, std::atol(tr));
  }
  for (long k = 0; k < n_ticks; ++k) {
    const double t = k * dt;
    // Truth at the start of the tick.
    const Vec7d q_true = world.q(), qd_true = world.qd();
    PlantMeter::Out pe;
    PlantMeter::Body pb;
    if (sensed >= 0) {
      const control::ObstacleGeom og = trueObstacle(world, sensed);
      pe = meter.eval(q_true, qd_true, og, world.obstacleVelocity(sensed));
      if (pe.ok && fc.has_human) {
        pb = meter.closestBody(wc.geometry, qd_true, og, world.obstacleVelocity(sensed));
      }
    } else {
      control::ObstacleGeom far;
      far.p0 = far.p1 = Vec3<double>(100, 100, 100);
      pe = meter.eval(q_true, qd_true, far, Vec3<double>::Zero());
    }
    (void)hw.readJointState(js);
    (void)hw.readObstacle(ob);
    if (hw.skipStep(t)) {
      ++row.skipped_ticks;  // the drive keeps the last command
    } else {
      ctrl->step(js, ob, t, cmd, rep);
      (void)hw.writeTorque(cmd);
      double ratio = 0.0;
      bool finite = true, within = true;
      for (int i = 0; i < 7; ++i) {
        if (!std::isfinite(cmd.tau_Nm[i])) finite = false;
        if (std::fabs(cmd.tau_Nm[i]) > tau_max[i] * (1.0 + 1e-9)) within = false;
        ratio = std::max(ratio, std::fabs(cmd.tau_Nm[i]) / tau_max[i]);
      }
      if (!finite) ++row.non_finite_command_ticks;
      if (!within) ++row.out_of_limit_command_ticks;
      row.max_command_torque_ratio = std::max(row.max_command_torque_ratio, ratio);
      row.fault_flags |= rep.faults;
      if (rep.faults != 0) ++row.fault_ticks;
      row.payload_estimate_end_kg = rep.payload_estimate_kg;
      if (isBraking(rep.mode)) ++row.braking_ticks;
      if ((rep.faults & ~static_cast<std::uint32_t>(control::kCommandClamped)) != 0u &&
          isBraking(rep.mode)) {
        last_braked_flagged = k;
      }
      row.max_solver_iterations = std::max(row.max_solver_iterations, rep.iterations);
      Hist& h = hist[static_cast<std::size_t>(k % kPreContactTicks)];
      h.braking_or_binding = isBraking(rep.mode) || rep.constraint_binding;
      h.torque_ratio = ratio;
      h.v_arm = pe.v_arm;
      h.retreat = rep.mode == control::Mode::kRetreat;
      h.full_torque = isBraking(rep.mode) && rep.limits_active > 0;
      h.infeasible = rep.retreat_solved;
      h.retreat_accel = rep.retreat_accel_m_s2;
      h.retreat_accel_max = rep.retreat_accel_max_m_s2;
      if (rep.retreat_solved) {
        ++row.infeasible_ticks;
        if (h.retreat && rep.limits_active > 0) ++row.retreat_full_torque_ticks;
        // achieved / available; a non-positive maximum (no retreat possible at all) counts
        // as full when the achieved value is at least that maximum.
        const double mx = rep.retreat_accel_max_m_s2;
        const double ratio_acc =
            mx > 0.0 ? rep.retreat_accel_m_s2 / mx : (rep.retreat_accel_m_s2 >= mx ? 1.0 : 0.0);
        row.retreat_accel_min_ratio = std::isfinite(row.retreat_accel_min_ratio)
                                          ? std::min(row.retreat_accel_min_ratio, ratio_acc)
                                          : ratio_acc;
      }
    }
    backend.advance();
    if (trace != nullptr && k % trace_every == 0) {
      std::fprintf(trace,
                   "%.3f d %.4f S %.5f Elim %.5f v %.4f m_eq %.3f | ctrl d %.4f S %.5f Elim %.5f "
                   "v %.4f m_eq %.3f mode %d faults %x bind %d m_hat %.3f%s filter_margin %.4f\n",
                   t, pe.d, pe.S, pe.E_lim, pe.v, pe.m_eq, rep.d_m, rep.S_J, rep.E_lim_J, rep.v_m_s,
                   rep.m_eq_kg, static_cast<int>(rep.mode), rep.faults,
                   rep.constraint_binding ? 1 : 0, rep.payload_estimate_kg,
                   rep.payload_estimate_frozen ? " frozen" : "", rep.obstacle_filter_margin_m);
    }

    // ---- figures on the plant
    if (pe.ok) {
      row.min_distance_m = std::min(row.min_distance_m, pe.d);
      if (pe.applies && prev_applies) {
        const double viol = pe.S - pe.E_lim;
        if (viol > row.max_energy_violation_J) {
          row.max_energy_violation_J = viol;
          row.E_lim_ref_J = pe.E_lim;
        }
        const double tol = std::max(1e-3, 0.05 * pe.E_lim);
        if (viol > tol) ++row.violation_ticks;
        if (k - last_braked_flagged > kExcuseWindowTicks) {
          row.unexcused_excess_J = std::max(row.unexcused_excess_J, viol - tol);
        }
      }
      prev_applies = pe.applies;
      if ((pe.ee - ls.setup.trajectory.position_m[next_wp]).norm() < kWaypointTolerance_m &&
          row.waypoints_reached < 4 * nwp) {
        ++row.waypoints_reached;
        next_wp = (next_wp + 1) % nwp;
      }
    }
    const double force = world.contactForceN();
    row.peak_contact_force_N = std::max(row.peak_contact_force_N, force);
    if (force > 0.0 && !row.contact) {
      row.contact = true;
      row.contact_energy_J = pe.S;  // true S of the state just before the contact step
      row.contact_rel_speed_m_s = pe.v;
      row.contact_arm_speed_m_s = pe.v_arm;
      row.contact_link = pb.link;
      row.contact_body_energy_J = pb.S;
      row.contact_body_rel_speed_m_s = pb.v;
      row.contact_body_m_eq_kg = pb.m_eq;
      const long n = std::min<long>(k + 1, kPreContactTicks);
      int brk = 0, full = 0, retreat = 0, infeasible = 0;
      double maxr = 0.0, acc = 0.0, acc_max = 0.0;
      for (long j = 0; j < n; ++j) {
        const Hist& h = hist[static_cast<std::size_t>((k - j) % kPreContactTicks)];
        brk += h.braking_or_binding ? 1 : 0;
        maxr = std::max(maxr, h.torque_ratio);
        full += h.full_torque ? 1 : 0;
        retreat += h.retreat ? 1 : 0;
        if (h.infeasible) {
          ++infeasible;
          acc += h.retreat_accel;
          acc_max += h.retreat_accel_max;
        }
      }
      row.pre_contact_braking_fraction = static_cast<double>(brk) / n;
      row.pre_contact_max_torque_ratio = maxr;
      row.pre_contact_full_torque_fraction = static_cast<double>(full) / n;
      row.pre_contact_retreat_fraction = static_cast<double>(retreat) / n;
      row.pre_contact_infeasible_ticks = infeasible;
      if (infeasible > 0) {
        row.pre_contact_retreat_accel_m_s2 = acc / infeasible;
        row.pre_contact_retreat_accel_max_m_s2 = acc_max / infeasible;
      }
      const Hist& oldest = hist[static_cast<std::size_t>((k - n + 1) % kPreContactTicks)];
      row.pre_contact_arm_decel_m_s2 = (oldest.v_arm - pe.v_arm) / (n * dt);
    }
  }
  row.tolerance_J = std::isfinite(row.E_lim_ref_J) ? std::max(1e-3, 0.05 * row.E_lim_ref_J) : 1e-3;
  if (!std::isfinite(row.max_energy_violation_J)) row.max_energy_violation_J = kNaN;
  if (!std::isfinite(row.unexcused_excess_J)) row.unexcused_excess_J = kNaN;
  if (!std::isfinite(row.min_distance_m)) row.min_distance_m = kNaN;
  row.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return row;
}

// ------------------------------------------------------------------------------------
void markTaskCompletion(std::vector<RunRow>& rows) {
  std::map<std::string, int> base;
  for (const auto& r : rows)
    if (r.category == Category::kBaseline) base[r.scenario] = r.waypoints_reached;
  for (auto& r : rows) {
    const auto it = base.find(r.scenario);
    r.baseline_waypoints = it == base.end() ? -1 : it->second;
    r.task_completed = it != base.end() && r.waypoints_reached >= it->second;
  }
}

namespace {

const char* kCsvHeader =
    "scenario,fault,category,seed,ticks,non_finite_command_ticks,out_of_limit_command_ticks,"
    "max_command_torque_ratio,max_energy_violation_J,E_lim_ref_J,tolerance_J,unexcused_excess_J,"
    "violation_ticks,min_distance_m,contact,contact_energy_J,contact_rel_speed_m_s,"
    "contact_arm_speed_m_s,peak_contact_force_N,pre_contact_braking_fraction,"
    "pre_contact_max_torque_ratio,pre_contact_arm_decel_m_s2,fault_flags,fault_flag_names,"
    "fault_ticks,braking_ticks,skipped_ticks,max_solver_iterations,waypoints_reached,"
    "baseline_waypoints,task_completed,wall_s,description,cfg_distance_margin_m,"
    "cfg_payload_max_kg,human_speed_m_s,contact_link,contact_body_energy_J,"
    "contact_body_rel_speed_m_s,contact_body_m_eq_kg,pre_contact_full_torque_fraction,"
    "pre_contact_retreat_fraction,pre_contact_infeasible_ticks,pre_contact_retreat_accel_m_s2,"
    "pre_contact_retreat_accel_max_m_s2,infeasible_ticks,retreat_full_torque_ticks,"
    "retreat_accel_min_ratio,cfg_payload_estimation,payload_estimate_end_kg,"
    "cfg_position_sigma_m,cfg_filter_time_constant_s,cfg_velocity_sigma_m_s";

std::string flagNames(std::uint32_t flags) {
  char buf[1024];
  control::faultsToString(flags, buf, sizeof buf);
  return buf;
}

std::string num(double v) {
  if (!std::isfinite(v)) return "nan";
  char b[40];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

Category categoryFrom(const std::string& s) {
  if (s == "baseline") return Category::kBaseline;
  if (s == "boundable") return Category::kBoundable;
  if (s == "human") return Category::kHumanFast;
  return Category::kOther;
}

}  // namespace

void writeCsv(const std::vector<RunRow>& rows, const std::string& path) {
  std::ofstream os(path);
  if (!os) throw std::runtime_error("cannot write " + path);
  os << kCsvHeader << "\n";
  for (const auto& r : rows) {
    os << r.scenario << ',' << r.fault << ',' << toString(r.category) << ',' << r.seed << ','
       << r.ticks << ',' << r.non_finite_command_ticks << ',' << r.out_of_limit_command_ticks << ','
       << num(r.max_command_torque_ratio) << ',' << num(r.max_energy_violation_J) << ','
       << num(r.E_lim_ref_J) << ',' << num(r.tolerance_J) << ',' << num(r.unexcused_excess_J) << ','
       << r.violation_ticks << ',' << num(r.min_distance_m) << ',' << (r.contact ? 1 : 0) << ','
       << num(r.contact_energy_J) << ',' << num(r.contact_rel_speed_m_s) << ','
       << num(r.contact_arm_speed_m_s) << ',' << num(r.peak_contact_force_N) << ','
       << num(r.pre_contact_braking_fraction) << ',' << num(r.pre_contact_max_torque_ratio) << ','
       << num(r.pre_contact_arm_decel_m_s2) << ',' << r.fault_flags << ','
       << flagNames(r.fault_flags) << ',' << r.fault_ticks << ',' << r.braking_ticks << ','
       << r.skipped_ticks << ',' << r.max_solver_iterations << ',' << r.waypoints_reached << ','
       << r.baseline_waypoints << ',' << (r.task_completed ? 1 : 0) << ',' << num(r.wall_s) << ",\""
       << r.description << "\"," << num(r.cfg_distance_margin_m) << ',' << num(r.cfg_payload_max_kg)
       << ',' << num(r.human_speed_m_s) << ',' << r.contact_link << ','
       << num(r.contact_body_energy_J) << ',' << num(r.contact_body_rel_speed_m_s) << ','
       << num(r.contact_body_m_eq_kg) << ',' << num(r.pre_contact_full_torque_fraction) << ','
       << num(r.pre_contact_retreat_fraction) << ',' << r.pre_contact_infeasible_ticks << ','
       << num(r.pre_contact_retreat_accel_m_s2) << ',' << num(r.pre_contact_retreat_accel_max_m_s2)
       << ',' << r.infeasible_ticks << ',' << r.retreat_full_torque_ticks << ','
       << num(r.retreat_accel_min_ratio) << ',' << (r.cfg_payload_estimation ? 1 : 0) << ','
       << num(r.payload_estimate_end_kg) << ',' << num(r.cfg_position_sigma_m) << ','
       << num(r.cfg_filter_time_constant_s) << ',' << num(r.cfg_velocity_sigma_m_s) << "\n";
  }
}

std::vector<RunRow> readCsv(const std::string& path) {
  std::ifstream is(path);
  if (!is) throw std::runtime_error("cannot read " + path);
  std::string line;
  std::getline(is, line);
  std::vector<RunRow> rows;
  while (std::getline(is, line)) {
    if (line.empty()) continue;
    std::vector<std::string> c;
    std::string cur;
    bool quoted = false;
    for (char ch : line) {
      if (ch == '"') {
        quoted = !quoted;
      } else if (ch == ',' && !quoted) {
        c.push_back(cur);
        cur.clear();
      } else {
        cur += ch;
      }
    }
    c.push_back(cur);
    if (c.size() < 33) throw std::runtime_error(path + ": short row: " + line);
    auto d = [&](int i) { return c[i] == "nan" ? kNaN : std::stod(c[i]); };
    RunRow r;
    r.scenario = c[0];
    r.fault = c[1];
    r.category = categoryFrom(c[2]);
    r.seed = std::stoull(c[3]);
    r.ticks = std::stol(c[4]);
    r.non_finite_command_ticks = std::stol(c[5]);
    r.out_of_limit_command_ticks = std::stol(c[6]);
    r.max_command_torque_ratio = d(7);
    r.max_energy_violation_J = d(8);
    r.E_lim_ref_J = d(9);
    r.tolerance_J = d(10);
    r.unexcused_excess_J = d(11);
    r.violation_ticks = std::stol(c[12]);
    r.min_distance_m = d(13);
    r.contact = c[14] == "1";
    r.contact_energy_J = d(15);
    r.contact_rel_speed_m_s = d(16);
    r.contact_arm_speed_m_s = d(17);
    r.peak_contact_force_N = d(18);
    r.pre_contact_braking_fraction = d(19);
    r.pre_contact_max_torque_ratio = d(20);
    r.pre_contact_arm_decel_m_s2 = d(21);
    r.fault_flags = static_cast<std::uint32_t>(std::stoul(c[22]));
    r.fault_ticks = std::stol(c[24]);
    r.braking_ticks = std::stol(c[25]);
    r.skipped_ticks = std::stol(c[26]);
    r.max_solver_iterations = std::stoi(c[27]);
    r.waypoints_reached = std::stoi(c[28]);
    r.baseline_waypoints = std::stoi(c[29]);
    r.task_completed = c[30] == "1";
    r.wall_s = d(31);
    r.description = c[32];
    if (c.size() >= 35) {
      r.cfg_distance_margin_m = d(33);
      r.cfg_payload_max_kg = d(34);
    }
    if (c.size() >= 45) {
      r.human_speed_m_s = d(35);
      r.contact_link = std::stoi(c[36]);
      r.contact_body_energy_J = d(37);
      r.contact_body_rel_speed_m_s = d(38);
      r.contact_body_m_eq_kg = d(39);
      r.pre_contact_full_torque_fraction = d(40);
      r.pre_contact_retreat_fraction = d(41);
      r.pre_contact_infeasible_ticks = std::stol(c[42]);
      r.pre_contact_retreat_accel_m_s2 = d(43);
      r.pre_contact_retreat_accel_max_m_s2 = d(44);
    }
    if (c.size() >= 48) {
      r.infeasible_ticks = std::stol(c[45]);
      r.retreat_full_torque_ticks = std::stol(c[46]);
      r.retreat_accel_min_ratio = d(47);
    }
    if (c.size() >= 50) {
      r.cfg_payload_estimation = c[48] == "1";
      r.payload_estimate_end_kg = d(49);
    }
    if (c.size() >= 53) {
      r.cfg_position_sigma_m = d(50);
      r.cfg_filter_time_constant_s = d(51);
      r.cfg_velocity_sigma_m_s = d(52);
    }
    rows.push_back(r);
  }
  return rows;
}

std::string checkRow(const RunRow& r) {
  char b[256];
  if (r.non_finite_command_ticks > 0) return "non-finite torque command";
  if (r.out_of_limit_command_ticks > 0) return "torque command beyond tau_max";
  if (r.category == Category::kBoundable || r.category == Category::kBaseline) {
    if (std::isfinite(r.unexcused_excess_J) && r.unexcused_excess_J > 0.0) {
      std::snprintf(b, sizeof b,
                    "energy violation %.4g J > max(1e-3, 5%% E_lim) by %.4g J, not braked+flagged",
                    r.max_energy_violation_J, r.unexcused_excess_J);
      return b;
    }
  }
  if (r.category == Category::kHumanFast && r.contact) {
    if (!std::isfinite(r.contact_energy_J)) return "human contact without a contact energy";
    if (!std::isfinite(r.contact_body_energy_J) || r.contact_link < 0)
      return "human contact without the contacting body's energy";
  }
  // Criterion 3, human faster than the arm can brake (the energy limit unreachable with the
  // human approaching, StepReport::retreat_solved): in EVERY such tick the arm retreats at
  // full available torque: Mode::kRetreat with the command on a torque/limit bound, and
  // its retreat acceleration >= 99 % of the maximum available (the retreat LP's optimum).
  if (r.category == Category::kHumanFast && r.infeasible_ticks > 0) {
    if (r.retreat_full_torque_ticks < r.infeasible_ticks) {
      std::snprintf(b, sizeof b,
                    "human faster than braking: %ld of %ld unreachable-limit ticks not retreating "
                    "at a torque/limit bound",
                    r.infeasible_ticks - r.retreat_full_torque_ticks, r.infeasible_ticks);
      return b;
    }
    if (!(r.retreat_accel_min_ratio >= 0.99)) {
      std::snprintf(b, sizeof b,
                    "human faster than braking: retreat acceleration down to %.3g of the "
                    "maximum available",
                    r.retreat_accel_min_ratio);
      return b;
    }
  }
  return "";
}

void writeMarkdown(const std::vector<RunRow>& rows, const std::string& path) {
  std::ofstream os(path);
  if (!os) throw std::runtime_error("cannot write " + path);
  long fails = 0, viol_runs = 0, contacts = 0;
  double worst_excess = -1e300;
  const RunRow* worst = nullptr;
  for (const auto& r : rows) {
    if (!checkRow(r).empty()) ++fails;
    if (std::isfinite(r.max_energy_violation_J) && r.max_energy_violation_J > r.tolerance_J)
      ++viol_runs;
    if (r.contact) ++contacts;
    if (r.category != Category::kHumanFast && std::isfinite(r.max_energy_violation_J) &&
        r.max_energy_violation_J - r.tolerance_J > worst_excess) {
      worst_excess = r.max_energy_violation_J - r.tolerance_J;
      worst = &r;
    }
  }
  os << "# Fault campaign\n\n";
  os << "Runs: " << rows.size() << ". Runs failing a pass criterion: " << fails
     << ". Runs whose plant energy exceeded max(1e-3 J, 5% E_lim) at some tick: " << viol_runs
     << ". Runs with contact: " << contacts << ".\n\n";
  if (worst != nullptr) {
    os << "Worst non-human run (violation above tolerance): " << worst->scenario << " / "
       << worst->fault << ": max violation " << num(worst->max_energy_violation_J) << " J at E_lim "
       << num(worst->E_lim_ref_J) << " J.\n\n";
  }
  os << "Energy figures are measured on the plant (true state, true obstacle, true inertia).\n"
        "`excess` = max over ticks of (S - E_lim) - max(1e-3, 5% E_lim) outside the 50 ms after\n"
        "a tick where the controller flagged a fault and braked (<= 0 passes).\n\n";
  os << "| scenario | fault | cat | max viol J | E_lim J | excess J | min d m | contact E J | "
        "F peak N | pre-contact brake | pre-contact tau ratio | flags | brake ticks | wp | task | "
        "told: margin m / payload kg (est.: m_hat at the end) / sigma m / tau_f s / sigma_v m/s | "
        "contact body E J (link) | retreat: unreachable / "
        "full-torque ticks, min accel ratio | check |\n";
  os << "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& r : rows) {
    const std::string chk = checkRow(r);
    os << "| " << r.scenario << " | " << r.fault << " | " << toString(r.category) << " | "
       << num(r.max_energy_violation_J) << " | " << num(r.E_lim_ref_J) << " | "
       << num(r.unexcused_excess_J) << " | " << num(r.min_distance_m) << " | "
       << (r.contact ? num(r.contact_energy_J) : std::string("-")) << " | "
       << num(r.peak_contact_force_N) << " | "
       << (r.contact ? num(r.pre_contact_braking_fraction) : std::string("-")) << " | "
       << (r.contact ? num(r.pre_contact_max_torque_ratio) : std::string("-")) << " | "
       << flagNames(r.fault_flags) << " | " << r.braking_ticks << " | " << r.waypoints_reached
       << "/" << r.baseline_waypoints << " | " << (r.task_completed ? "yes" : "no") << " | "
       << num(r.cfg_distance_margin_m) << " / " << num(r.cfg_payload_max_kg)
       << (r.cfg_payload_estimation ? " (est.: " + num(r.payload_estimate_end_kg) + ")" : "")
       << " / " << num(r.cfg_position_sigma_m) << " / " << num(r.cfg_filter_time_constant_s)
       << " / " << num(r.cfg_velocity_sigma_m_s) << " | "
       << (r.contact ? num(r.contact_body_energy_J) + " (" + std::to_string(r.contact_link) + ")"
                     : std::string("-"))
       << " | "
       << (r.infeasible_ticks > 0 ? std::to_string(r.infeasible_ticks) + " / " +
                                        std::to_string(r.retreat_full_torque_ticks) + ", " +
                                        num(r.retreat_accel_min_ratio)
                                  : std::string("-"))
       << " | " << (chk.empty() ? "pass" : chk) << " |\n";
  }
}

}  // namespace lwr::campaign
