// Trajectory time scaling (time_scaling.hpp, TS-1): the rate filter's continuity and
// bounds, rate 1 reproduces the untimed trajectory, and the scaled reference's
// derivatives agree with finite differences of the scaled pose.
#include <gtest/gtest.h>

#include <cmath>

#include "control_test_helpers.hpp"
#include "lwr/control/time_scaling.hpp"
#include "lwr/control/trajectory.hpp"

using namespace lwr;
using namespace lwr::control;

namespace {
Pose<double> startPose() {
  Pose<double> p;
  p.p = Vec3<double>(0.5, 0.0, 0.4);
  p.R = test::rotX(3.0);
  return p;
}

// The scaled reference at the clock's current phase (TS-1), as the controller forms it.
TrajectorySample scaled(const Trajectory& tr, const PhaseClock& c) {
  TrajectorySample s;
  EXPECT_EQ(tr.sample(c.phase(), s), Status::kOk);
  s.acceleration = c.rate() * c.rate() * s.acceleration + c.rateDot() * s.velocity;
  s.velocity *= c.rate();
  return s;
}
}  // namespace

TEST(TimeScaling, RateTargetIsContinuousAndBounded) {
  TimeScalingParams p;
  p.rate_min = 0.1;
  EXPECT_DOUBLE_EQ(rateTarget(p, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(rateTarget(p, p.error_start_m), 1.0);
  EXPECT_DOUBLE_EQ(rateTarget(p, p.error_stop_m), 0.1);
  EXPECT_DOUBLE_EQ(rateTarget(p, 1.0), 0.1);
  EXPECT_DOUBLE_EQ(rateTarget(p, std::nan("")), 0.1);
  const double mid = 0.5 * (p.error_start_m + p.error_stop_m);
  EXPECT_NEAR(rateTarget(p, mid), 0.55, 1e-12);
  for (double e = 0.0; e < 0.05; e += 1e-5) {  // Lipschitz: no jumps
    EXPECT_LE(std::fabs(rateTarget(p, e + 1e-5) - rateTarget(p, e)),
              1e-5 * (1.0 - p.rate_min) / (p.error_stop_m - p.error_start_m) + 1e-12);
  }
}

TEST(TimeScaling, RateOneReproducesTheUntimedTrajectory) {
  Trajectory tr;
  ASSERT_EQ(tr.configure(test::squareCycle(startPose(), 0.8, 0.2, 0.4)), Status::kOk);
  ASSERT_EQ(tr.setStart(startPose(), 0.0), Status::kOk);
  TimeScalingParams p;
  p.enabled = true;
  PhaseClock c;
  c.reset(0.0);
  const double dt = 1e-3;
  for (int k = 1; k <= 6000; ++k) {
    c.advance(p, 1.0, dt);
    ASSERT_EQ(c.rate(), 1.0);
    ASSERT_EQ(c.rateDot(), 0.0);
    const TrajectorySample a = scaled(tr, c);
    TrajectorySample b;
    ASSERT_EQ(tr.sample(k * dt, b), Status::kOk);
    ASSERT_NEAR(c.phase(), k * dt, 1e-9);
    EXPECT_LT((a.pose.p - b.pose.p).norm(), 1e-9);
    EXPECT_LT((a.pose.R - b.pose.R).norm(), 1e-9);
    EXPECT_LT((a.velocity - b.velocity).norm(), 1e-6);
    EXPECT_LT((a.acceleration - b.acceleration).norm(), 1e-4);
  }
}

TEST(TimeScaling, FilterIsContinuousBoundedAndRecoversAtBoundedRate) {
  TimeScalingParams p;
  p.enabled = true;
  PhaseClock c;
  c.reset(0.0);
  const double dt = 1e-3;
  double prev_r = c.rate(), prev_rd = c.rateDot(), prev_s = c.phase();
  double max_jump_rd = 0.0;
  for (int k = 0; k < 8000; ++k) {
    // Step targets: down to 0.2, to 0 (stop), back to 1, plus a chattering stretch.
    double target = k < 1000 ? 0.2 : (k < 2500 ? 0.0 : (k < 5000 ? 1.0 : (k % 2 ? 0.3 : 0.9)));
    c.advance(p, target, dt);
    EXPECT_GE(c.rate(), 0.0);
    EXPECT_LE(c.rate(), 1.0);
    EXPECT_GE(c.phase(), prev_s);  // monotone phase
    EXPECT_LE(c.rateDot(), p.max_rate_increase_1_s + 1e-12);
    EXPECT_GE(c.rateDot(), -p.max_rate_decrease_1_s - 1e-12);
    // r is C^0 with |dr| <= dt max|rdot|; rdot changes by at most dt * |rddot|, rddot
    // bounded by omega^2 + 2 omega max|rdot| for targets in [0, 1].
    EXPECT_LE(std::fabs(c.rate() - prev_r), dt * p.max_rate_decrease_1_s + 1e-12);
    const double rdd_max = p.omega_1_s * p.omega_1_s + 2.0 * p.omega_1_s * p.max_rate_decrease_1_s;
    max_jump_rd = std::fmax(max_jump_rd, std::fabs(c.rateDot() - prev_rd));
    EXPECT_LE(std::fabs(c.rateDot() - prev_rd), dt * rdd_max + 1e-12) << k;
    if (k == 2499) {
      EXPECT_LT(c.rate(), 1e-3);  // stopped
    }
    prev_r = c.rate();
    prev_rd = c.rateDot();
    prev_s = c.phase();
    if (k == 4999) {
      EXPECT_GT(c.rate(), 0.999);  // recovered within 2.5 s at <= 1 /s
    }
  }
  EXPECT_GT(max_jump_rd, 0.0);
}

// The scaled reference (TS-1) is the time derivative of the scaled pose: finite
// differences along a run with a varying rate agree with xdot* and xddot*.
TEST(TimeScaling, ScaledDerivativesMatchFiniteDifferences) {
  Trajectory tr;
  ASSERT_EQ(tr.configure(test::squareCycle(startPose(), 1.0, 0.0, 0.5)), Status::kOk);
  ASSERT_EQ(tr.setStart(startPose(), 0.0), Status::kOk);
  TimeScalingParams p;
  p.enabled = true;
  PhaseClock c;
  c.reset(0.0);
  const double dt = 1e-4;
  TrajectorySample prev = scaled(tr, c), cur;
  double worst_v = 0.0, worst_a = 0.0, peak_v = 0.0;
  for (int k = 1; k < 40000; ++k) {
    const double target = 0.6 + 0.4 * std::cos(2.0 * k * dt);  // smooth varying rate
    c.advance(p, target, dt);
    cur = scaled(tr, c);
    // Central quantities at the midpoint: (x_k - x_{k-1}) / dt vs mean of velocities.
    const Vec3<double> fd_v = (cur.pose.p - prev.pose.p) / dt;
    const Vec3<double> mid_v = 0.5 * (cur.velocity.head<3>() + prev.velocity.head<3>());
    worst_v = std::fmax(worst_v, (fd_v - mid_v).norm());
    peak_v = std::fmax(peak_v, mid_v.norm());
    const Vec3<double> fd_a = (cur.velocity.head<3>() - prev.velocity.head<3>()) / dt;
    const Vec3<double> mid_a = 0.5 * (cur.acceleration.head<3>() + prev.acceleration.head<3>());
    worst_a = std::fmax(worst_a, (fd_a - mid_a).norm());
    prev = cur;
  }
  EXPECT_GT(peak_v, 0.1);
  // Semi-implicit phase update: errors O(dt) relative to the velocity/acceleration scale.
  EXPECT_LT(worst_v, 1e-3 * peak_v);
  EXPECT_LT(worst_a, 5e-2);
}
