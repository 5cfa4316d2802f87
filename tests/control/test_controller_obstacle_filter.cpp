// The obstacle filter inside the controller (docs/controller.md "Obstacle position filter"):
// default off = the unfiltered controller bit for bit; with a noisy sensor the distance used
// stays below the TRUE distance (independent closest-point computation on the true sphere)
// at the stated confidence, n no longer jumps with the noise, and with an exact sensor the
// margin is the lag bound.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "controller_fixture.hpp"

using namespace lwr;
using namespace lwr::control;
using namespace lwr::control::test;

namespace {

constexpr double kDt = 1e-3;

struct LoopFigures {
  long ticks = 0, used_above_true = 0;
  double max_dn = 0.0;  // max tick-to-tick |n_k - n_{k-1}| of the controller's n
  double last_margin = 0.0, last_lag = 0.0, last_d = 0.0, last_d_meas = 0.0;
  bool all_tracking = true;
};

// Closed loop on the fixture's plant, obstacle sphere r 0.05 m at `centre`, measured with
// per-axis Gaussian noise sigma (seeded), velocity reported as exactly 0 when with_velocity.
LoopFigures closedLoop(const ControllerConfig& cfg, double sigma, bool with_velocity, int ticks,
                       std::uint64_t seed = 1) {
  LoopFigures r;
  Plant plant;
  Controller ctrl;
  const Pose<double> p0 = plant.eePose();
  const TrajectoryParams traj = squareCycle(p0);
  const Vec3<double> centre = p0.p + Vec3<double>(0.0, 0.45, 0.0);
  EXPECT_EQ(ctrl.configure(cfg, traj), Status::kOk);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> w(0.0, sigma > 0.0 ? sigma : 1.0);
  hal::TorqueCommandMsg cmd;
  StepReport rep;
  Vec3<double> last_n = Vec3<double>::Zero();
  ObstacleGeom truth;
  truth.p0 = truth.p1 = centre;
  truth.radius_m = 0.05;
  for (int k = 0; k < ticks; ++k) {
    hal::ObstacleMsg ob = sphereObstacle(centre, 0.05, plant.t_s);
    if (sigma > 0.0) ob.position_m += Vec3<double>(w(rng), w(rng), w(rng));
    ob.has_velocity = with_velocity;
    ctrl.step(plant.measure(), ob, plant.t_s, cmd, rep);
    EXPECT_TRUE(withinLimits(cmd.tau_Nm, cfg));
    if (rep.constraint_applies) {
      ++r.ticks;
      if (rep.mode != Mode::kTracking) r.all_tracking = false;
      // Independent truth: the EE capsule at the plant's q against the true sphere.
      const Pose<double>& X7 = ctrl.data().body_pose[kDof];
      CapsuleGeom ee;
      ee.a = X7.p + X7.R * cfg.ee_capsule_a_m;
      ee.b = X7.p + X7.R * cfg.ee_capsule_b_m;
      ee.radius_m = cfg.ee_radius_m;
      ClosestPoints cp;
      EXPECT_EQ(closestPoints(ee, truth, Vec3<double>::UnitY(), cp), Status::kOk);
      if (rep.d_m > cp.d_m) ++r.used_above_true;
      if (last_n.squaredNorm() > 0.0) r.max_dn = std::fmax(r.max_dn, (rep.n - last_n).norm());
      last_n = rep.n;
    }
    r.last_margin = rep.obstacle_filter_margin_m;
    r.last_lag = rep.obstacle_lag_bound_m;
    r.last_d = rep.d_m;
    r.last_d_meas = rep.d_measured_m;
    plant.step(cmd.tau_Nm, kDt);
  }
  return r;
}

ControllerConfig baseConfig() {
  ControllerConfig c;
  c.energy.variant = EnergyVariant::kSignedDirectional;
  return c;
}

}  // namespace

// Default (off) and "sigma_v only" (still off: no position sigma, no tau_f) give the same
// torques bit for bit as each other on a noisy sensor: the filter path is not entered.
TEST(ControllerObstacleFilter, OffByDefaultAndBitwiseUnchanged) {
  ControllerConfig a = baseConfig();
  ControllerConfig b = a;
  b.obstacle_velocity_sigma_m_s = 0.1;
  Plant pa, pb;
  Controller ca, cb;
  const TrajectoryParams traj = squareCycle(pa.eePose());
  ASSERT_EQ(ca.configure(a, traj), Status::kOk);
  ASSERT_EQ(cb.configure(b, traj), Status::kOk);
  std::mt19937_64 rng(9);
  std::normal_distribution<double> w(0.0, 0.01);
  const Vec3<double> centre = pa.eePose().p + Vec3<double>(0.0, 0.45, 0.0);
  hal::TorqueCommandMsg ma, mb;
  StepReport ra, rb;
  for (int k = 0; k < 1500; ++k) {
    hal::ObstacleMsg ob = sphereObstacle(centre, 0.05, pa.t_s);
    ob.position_m += Vec3<double>(w(rng), w(rng), w(rng));
    ca.step(pa.measure(), ob, pa.t_s, ma, ra);
    cb.step(pb.measure(), ob, pb.t_s, mb, rb);
    ASSERT_EQ(ma.tau_Nm, mb.tau_Nm) << k;
    ASSERT_EQ(ra.obstacle_filter_margin_m, 0.0);
    ASSERT_EQ(ra.n_error_bound, 0.0);
    pa.step(ma.tau_Nm, kDt);
    pb.step(mb.tau_Nm, kDt);
  }
}

// Exact sensor, filter on, no velocity in the message: the estimate is the measurement (a
// static obstacle), and the margin is the lag bound at the worst-case speed,
// L = 1.6 m/s (tau_f - h) at steady state.
TEST(ControllerObstacleFilter, ExactSensorMarginIsTheLagBound) {
  ControllerConfig c = baseConfig();
  c.obstacle_filter_time_constant_s = 0.05;
  const LoopFigures r = closedLoop(c, 0.0, false, 1200);
  EXPECT_NEAR(r.last_lag, c.max_obstacle_speed_m_s * (0.05 - kDt), 1e-9);
  EXPECT_NEAR(r.last_margin, r.last_lag, 1e-15);
  EXPECT_NEAR(r.last_d, r.last_d_meas - r.last_lag, 1e-12);
  EXPECT_EQ(r.used_above_true, 0);
}

// Noisy sensor (sigma 10 mm), velocity reported (0, exact): the distance used exceeds the
// true distance in well under 1 % of the constrained ticks (3 sigma one-sided: 0.135 % per
// tick), while the unfiltered controller told nothing uses a distance above the truth about
// half the time; the controller's n moves far less tick to tick than with the plain 3-sigma
// margin (tau_f = 0).
TEST(ControllerObstacleFilter, NoisySensorDistanceBelowTruthAndSmoothNormal) {
  ControllerConfig filt = baseConfig();
  filt.obstacle_position_sigma_m = 0.01;
  filt.obstacle_filter_time_constant_s = 0.05;
  ControllerConfig plain = baseConfig();
  plain.obstacle_position_sigma_m = 0.01;  // tau_f = 0: 3 sigma margin, no low-pass
  ControllerConfig none = baseConfig();
  const LoopFigures rf = closedLoop(filt, 0.01, true, 3000);
  const LoopFigures rp = closedLoop(plain, 0.01, true, 3000);
  const LoopFigures rn = closedLoop(none, 0.01, true, 3000);
  std::printf(
      "constrained ticks %ld; d_used > d_true: filter %ld, unfiltered+told %ld of %ld, not told "
      "%ld of %ld; max |dn| per tick: filter %.4g, 3-sigma margin %.4g\n",
      rf.ticks, rf.used_above_true, rp.used_above_true, rp.ticks, rn.used_above_true, rn.ticks,
      rf.max_dn, rp.max_dn);
  ASSERT_GT(rf.ticks, 1000);
  EXPECT_LT(static_cast<double>(rf.used_above_true) / static_cast<double>(rf.ticks), 0.01)
      << rf.used_above_true;
  EXPECT_GT(static_cast<double>(rn.used_above_true) / static_cast<double>(rn.ticks), 0.3);
  EXPECT_LT(rf.max_dn, 0.2 * rp.max_dn) << rf.max_dn << " vs " << rp.max_dn;
  EXPECT_GT(rf.max_dn, 0.0);
}
