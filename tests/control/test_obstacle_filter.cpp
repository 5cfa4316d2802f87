// Obstacle position filter (obstacle_filter.hpp): Monte Carlo of the filtered noise against
// the steady-state formula sigma sqrt(alpha / (2 - alpha)), the lag bound L against brute
// force over speeds / directions / sample spacings / velocity errors, reinitialisation, and
// rejection of non-finite input.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "controller_fixture.hpp"
#include "lwr/control/obstacle_filter.hpp"

using namespace lwr;
using namespace lwr::control;

namespace {

// A valid sphere measurement (argument order of these tests: stamp before radius).
hal::ObstacleMsg sphereAt(const Vec3<double>& p, double stamp, double radius = 0.1) {
  return test::sphereObstacle(p, radius, stamp);
}

Vec3<double> randomUnit(std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  Vec3<double> v(g(rng), g(rng), g(rng));
  return v / v.norm();
}

}  // namespace

// Filtered white noise: sample std per axis (after burn-in) vs sigma sqrt(alpha/(2-alpha)),
// and the state's own variance P vs the same formula; the 3 sqrt(P) margin on a random
// projection n . e is exceeded at about the Gaussian one-sided rate 0.135 %.
TEST(ObstacleFilter, FilteredNoiseStdMatchesSteadyStateFormula) {
  for (double tau : {0.005, 0.02, 0.05}) {
    const double h = 1e-3, sigma = 0.01, alpha = h / tau;
    ObstacleFilterParams prm;
    prm.time_constant_s = tau;
    prm.sigma_m = sigma;
    prm.max_speed_m_s = 0.0;  // static obstacle: only the noise part
    ObstacleFilterState s;
    std::mt19937_64 rng(42);
    std::normal_distribution<double> w(0.0, sigma);
    const Vec3<double> truth(0.4, 0.2, 0.5);
    const int burn = 20 * static_cast<int>(tau / h), n = 400000;
    Vec3<double> sum = Vec3<double>::Zero(), sum2 = Vec3<double>::Zero();
    long exceed = 0;
    const Vec3<double> nrm = randomUnit(rng);
    for (int k = 0; k < burn + n; ++k) {
      const Vec3<double> z = truth + Vec3<double>(w(rng), w(rng), w(rng));
      ASSERT_TRUE(ok(updateObstacleFilter(prm, s, sphereAt(z, (k + 1) * h))));
      if (k < burn) continue;
      const Vec3<double> e = s.p0_m - truth;
      sum += e;
      sum2 += e.cwiseProduct(e);
      if (nrm.dot(e) > filterDistanceMargin(s)) ++exceed;
    }
    const double expected = sigma * std::sqrt(alpha / (2.0 - alpha));
    EXPECT_NEAR(steadyStateFilteredSigma(sigma, alpha), expected, 1e-15);
    // P converged to the closed form.
    EXPECT_NEAR(filteredSigma(s), expected, 1e-6 * expected) << tau;
    for (int i = 0; i < 3; ++i) {
      const double mean = sum(i) / n;
      const double sd = std::sqrt(sum2(i) / n - mean * mean);
      // n / (2 tau/h) effective samples: relative std error < 1.2 % for tau = 50 ms.
      EXPECT_NEAR(sd, expected, 0.04 * expected) << "tau " << tau << " axis " << i;
      EXPECT_NEAR(mean, 0.0, 0.1 * expected);
    }
    const double rate = static_cast<double>(exceed) / n;
    EXPECT_LT(rate, 0.004) << tau;  // Gaussian: 0.00135
    EXPECT_GT(rate, 0.0002) << tau;
  }
}

// Filtered position + velocity noise (velocity used in the prediction): sample variance vs
// the closed-form steady state of the P recursion,
// P = ((1 - a)^2 h^2 sigma_v^2 + a^2 sigma^2) / (1 - (1 - a)^2).
TEST(ObstacleFilter, VelocityNoiseVarianceMatchesClosedForm) {
  const double h = 1e-3, tau = 0.05, sigma = 0.005, sigma_v = 0.1, a = h / tau;
  ObstacleFilterParams prm;
  prm.time_constant_s = tau;
  prm.sigma_m = sigma;
  prm.velocity_sigma_m_s = sigma_v;
  prm.max_speed_m_s = 1.6;
  ObstacleFilterState s;
  std::mt19937_64 rng(11);
  std::normal_distribution<double> w(0.0, sigma), wv(0.0, sigma_v);
  const Vec3<double> truth(0.4, 0.2, 0.5);
  const int burn = 2000, n = 400000;
  double sum2 = 0.0;
  for (int k = 0; k < burn + n; ++k) {
    hal::ObstacleMsg m = sphereAt(truth + Vec3<double>(w(rng), w(rng), w(rng)), (k + 1) * h);
    m.has_velocity = true;
    m.velocity_m_s = Vec3<double>(wv(rng), wv(rng), wv(rng));
    ASSERT_TRUE(ok(updateObstacleFilter(prm, s, m)));
    if (k >= burn) sum2 += (s.p0_m - truth).squaredNorm();
  }
  const double closed = ((1 - a) * (1 - a) * h * h * sigma_v * sigma_v + a * a * sigma * sigma) /
                        (1.0 - (1 - a) * (1 - a));
  EXPECT_NEAR(s.variance_m2, closed, 1e-6 * closed);
  const double sd = std::sqrt(sum2 / (3.0 * n));
  EXPECT_NEAR(sd, std::sqrt(closed), 0.04 * std::sqrt(closed));
  // The velocity noise is a visible part of it (else the test would not test it).
  EXPECT_GT(closed, 1.5 * steadyStateFilteredSigma(sigma, a) * steadyStateFilteredSigma(sigma, a));
}

// Lag bound L (no noise), brute force over speeds up to the bound, directions, constant and
// random sample spacings and speed profiles that change (reverse, stop, accelerate):
//  - no velocity in the message: any motion with |v| <= vmax; |e| <= L <= vmax tau;
//  - velocity measured (the velocity at the stamp, exact): any motion with |v| <= vmax and
//    |a| <= a_max; |e| <= L <= (a_max h / 2) tau.
TEST(ObstacleFilter, LagBoundHoldsForMotionUpToMaxSpeed) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const double vmax = 1.6, amax = kObstacleMaxAccel_m_s2;
  double worst_ratio = 0.0;  // max |e| / L (no velocity)
  double worst_ratio_v = 0.0;
  for (double tau : {0.002, 0.01, 0.05}) {
    for (int variant = 0; variant < 4; ++variant) {  // 0 ramp, 1 random v, 2/3 + velocity
      for (int trial = 0; trial < 40; ++trial) {
        ObstacleFilterParams prm;
        prm.time_constant_s = tau;
        prm.max_speed_m_s = vmax;
        prm.reinit_after_s = 1.0;
        ObstacleFilterState s;
        const double speed = trial == 0 ? vmax : vmax * u01(rng);
        const Vec3<double> dir0 = randomUnit(rng);
        Vec3<double> v = speed * dir0;  // true velocity at the previous stamp
        Vec3<double> p(0.3, -0.2, 0.6);
        double t = 0.0;
        const bool random_spacing = trial % 2 == 1;
        const bool with_velocity = variant >= 2;
        for (int k = 0; k < 3000; ++k) {
          const double h = random_spacing ? 1e-3 * (1 + static_cast<int>(u01(rng) * 20)) : 1e-3;
          Vec3<double> v_next = v, mean_v = v;
          if (variant == 1) {  // any profile with |v| <= vmax (piecewise constant, jumps)
            v_next = vmax * u01(rng) * (u01(rng) < 0.01 ? randomUnit(rng) : dir0);
            mean_v = v_next;
          } else if (variant == 3) {  // constant acceleration |a| <= amax over the interval
            Vec3<double> acc = amax * u01(rng) * randomUnit(rng);
            v_next = v + h * acc;
            if (v_next.norm() > vmax) {  // stay within the speed bound: brake instead
              acc = -amax * u01(rng) * v / v.norm();
              v_next = v + h * acc;
            }
            mean_v = 0.5 * (v + v_next);
          } else {
            mean_v = v_next;  // constant velocity (ramp)
          }
          p += h * mean_v;
          t += h;
          hal::ObstacleMsg m = sphereAt(p, t);
          if (with_velocity) {
            m.has_velocity = true;
            m.velocity_m_s = v_next;  // the velocity at the stamp
          }
          ASSERT_TRUE(ok(updateObstacleFilter(prm, s, m)));
          v = v_next;
          const double err = (s.p0_m - p).norm();
          ASSERT_LE(err, s.lag_bound_m * (1.0 + 1e-9) + 1e-12)
              << "tau " << tau << " variant " << variant << " trial " << trial << " k " << k;
          if (with_velocity) {
            ASSERT_LE(s.lag_bound_m, 0.5 * amax * 0.02 * tau * (1.0 + 1e-12));
            if (s.lag_bound_m > 0.0) worst_ratio_v = std::fmax(worst_ratio_v, err / s.lag_bound_m);
          } else {
            ASSERT_LE(s.lag_bound_m, vmax * tau * (1.0 + 1e-12));
            if (s.lag_bound_m > 0.0) worst_ratio = std::fmax(worst_ratio, err / s.lag_bound_m);
          }
        }
        if (variant == 0 && !random_spacing) {
          // steady state of a constant spacing: L = vmax (tau - h); for the ramp at vmax the
          // error reaches it (the bound is tight).
          EXPECT_NEAR(s.lag_bound_m, vmax * (tau - 1e-3), 1e-9 + 1e-6 * vmax * tau);
          if (trial == 0) {
            EXPECT_NEAR((s.p0_m - p).norm(), s.lag_bound_m, 1e-9);
          }
        }
      }
    }
  }
  EXPECT_GT(worst_ratio, 0.999);  // tight (ramp at vmax)
  EXPECT_GT(worst_ratio_v, 0.0);
}

// With the exact velocity the prediction removes the lag of a ramp entirely; the bound is
// then the acceleration allowance only, a_max h / 2 (tau - h) at constant spacing.
TEST(ObstacleFilter, ExactVelocityPredictionTracksARamp) {
  ObstacleFilterParams prm;
  prm.time_constant_s = 0.05;
  prm.max_speed_m_s = 1.6;
  ObstacleFilterState s;
  const Vec3<double> v(0.0, -1.2, 0.3);
  for (int k = 0; k < 2000; ++k) {
    hal::ObstacleMsg m = sphereAt(Vec3<double>(0.4, 1.0, 0.5) + (k * 1e-3) * v, k * 1e-3);
    m.has_velocity = true;
    m.velocity_m_s = v;
    ASSERT_TRUE(ok(updateObstacleFilter(prm, s, m)));
    EXPECT_LT((s.p0_m - m.position_m).norm(), 1e-12);
  }
  EXPECT_NEAR(s.lag_bound_m, 0.5 * kObstacleMaxAccel_m_s2 * 1e-3 * (0.05 - 1e-3), 1e-6);
}

// Direction bound: brute force over random translations e with |e| <= err of a sphere (point
// core) and a box (convex core) against a segment core: |n' - n| <= obstacleNormalBound.
TEST(ObstacleFilter, NormalBoundHoldsForTranslations) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  // Closest-point vector between segment [a, b] and a point p / an axis-aligned box (brute
  // force over the segment: the oracle is independent of the firmware's geometry code).
  auto u_point = [](const Vec3<double>& a, const Vec3<double>& b, const Vec3<double>& p) {
    Vec3<double> best = p - a;
    for (int i = 0; i <= 4000; ++i) {
      const Vec3<double> c = a + (i / 4000.0) * (b - a);
      if ((p - c).norm() < best.norm()) best = p - c;
    }
    return best;
  };
  auto u_box = [](const Vec3<double>& a, const Vec3<double>& b, const Vec3<double>& ctr,
                  const Vec3<double>& half) {
    Vec3<double> best = Vec3<double>::Constant(1e9);
    for (int i = 0; i <= 4000; ++i) {
      const Vec3<double> c = a + (i / 4000.0) * (b - a);
      const Vec3<double> q = c.cwiseMax(ctr - half).cwiseMin(ctr + half);
      if ((q - c).norm() < best.norm()) best = q - c;
    }
    return best;
  };
  int checked = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const Vec3<double> a = 0.1 * randomUnit(rng), b = a + 0.1 * randomUnit(rng);
    const Vec3<double> p = 0.3 * randomUnit(rng) + Vec3<double>(0.2, 0.0, 0.0);
    const bool box = trial % 2 == 1;
    const Vec3<double> half(0.05, 0.08, 0.03);
    const Vec3<double> u0 = box ? u_box(a, b, p, half) : u_point(a, b, p);
    const double rho = u0.norm();
    if (rho < 0.05) continue;
    const double err = 0.3 * rho * u01(rng);
    const double bound = obstacleNormalBound(rho, err);
    for (int k = 0; k < 10; ++k) {
      const Vec3<double> e = err * u01(rng) * randomUnit(rng);
      const Vec3<double> u1 = box ? u_box(a, b, p + e, half) : u_point(a, b, p + e);
      // 1e-3 relative slack for the segment discretisation of the oracle.
      EXPECT_LE((u1 / u1.norm() - u0 / rho).norm(), bound * 1.001 + 1e-4) << trial;
      ++checked;
    }
  }
  EXPECT_GT(checked, 1000);
  EXPECT_EQ(obstacleNormalBound(0.2, 0.0), 0.0);
  EXPECT_EQ(obstacleNormalBound(0.1, 0.1), 2.0);
  EXPECT_EQ(obstacleNormalBound(0.1, std::nan("")), 2.0);
  EXPECT_NEAR(obstacleNormalBound(0.3, 0.1), 0.5, 1e-15);
}

TEST(ObstacleFilter, ReinitialisesOnFirstSampleGapShapeAndSize) {
  ObstacleFilterParams prm;
  prm.time_constant_s = 0.05;
  prm.sigma_m = 0.01;
  prm.max_speed_m_s = 1.6;
  prm.reinit_after_s = 0.1;
  ObstacleFilterState s;
  const Vec3<double> a(0.5, 0.0, 0.5), b(0.6, 0.1, 0.4);
  // First sample: estimate = measurement, full sigma, no lag.
  ASSERT_TRUE(ok(updateObstacleFilter(prm, s, sphereAt(a, 1.0))));
  EXPECT_TRUE(s.reinitialized);
  EXPECT_EQ(s.p0_m, a);
  EXPECT_DOUBLE_EQ(filteredSigma(s), 0.01);
  EXPECT_EQ(s.lag_bound_m, 0.0);
  // Next sample 1 ms later: filtered (alpha = 0.02), not reinitialised.
  ASSERT_TRUE(ok(updateObstacleFilter(prm, s, sphereAt(b, 1.001))));
  EXPECT_FALSE(s.reinitialized);
  EXPECT_NEAR((s.p0_m - (a + 0.02 * (b - a))).norm(), 0.0, 1e-12);
  EXPECT_NEAR(s.variance_m2, 0.98 * 0.98 * 1e-4 + 0.02 * 0.02 * 1e-4, 1e-15);
  EXPECT_NEAR(s.lag_bound_m, 0.98 * 1.6e-3, 1e-12);
  // A gap of 90 ms (< reinit_after_s) is still filtered (alpha = 1 at h >= tau: the estimate
  // is the measurement, but P and L keep their recursion).
  ASSERT_TRUE(ok(updateObstacleFilter(prm, s, sphereAt(a, 1.091))));
  EXPECT_FALSE(s.reinitialized);
  EXPECT_EQ(s.p0_m, a);
  // A gap longer than reinit_after_s: reinitialised.
  ASSERT_TRUE(ok(updateObstacleFilter(prm, s, sphereAt(a, 1.092))));
  ASSERT_TRUE(ok(updateObstacleFilter(prm, s, sphereAt(b, 1.25))));
  EXPECT_TRUE(s.reinitialized);
  EXPECT_EQ(s.p0_m, b);
  EXPECT_EQ(s.lag_bound_m, 0.0);
  // Radius change: reinitialised.
  ASSERT_TRUE(ok(updateObstacleFilter(prm, s, sphereAt(a, 1.251))));
  EXPECT_FALSE(s.reinitialized);
  ASSERT_TRUE(ok(updateObstacleFilter(prm, s, sphereAt(a, 1.252, 0.2))));
  EXPECT_TRUE(s.reinitialized);
  // Shape change (capsule, both ends filtered the same way afterwards): reinitialised.
  hal::ObstacleMsg c = sphereAt(a, 1.253, 0.2);
  c.shape = hal::ObstacleShape::kCapsule;
  c.segment_end_m = b;
  ASSERT_TRUE(ok(updateObstacleFilter(prm, s, c)));
  EXPECT_TRUE(s.reinitialized);
  EXPECT_EQ(s.p0_m, a);
  EXPECT_EQ(s.p1_m, b);
  c.stamp_s = 1.254;
  c.position_m = b;
  c.segment_end_m = a;
  ASSERT_TRUE(ok(updateObstacleFilter(prm, s, c)));
  EXPECT_FALSE(s.reinitialized);
  EXPECT_NEAR((s.p0_m - (a + 0.02 * (b - a))).norm(), 0.0, 1e-12);
  EXPECT_NEAR((s.p1_m - (b + 0.02 * (a - b))).norm(), 0.0, 1e-12);
  // Box half-extent change: reinitialised.
  hal::ObstacleMsg x = sphereAt(a, 1.255);
  x.shape = hal::ObstacleShape::kBox;
  x.half_extents_m = Vec3<double>(0.1, 0.1, 0.1);
  ASSERT_TRUE(ok(updateObstacleFilter(prm, s, x)));
  EXPECT_TRUE(s.reinitialized);
  x.stamp_s = 1.256;
  ASSERT_TRUE(ok(updateObstacleFilter(prm, s, x)));
  EXPECT_FALSE(s.reinitialized);
  x.stamp_s = 1.257;
  x.half_extents_m(2) = 0.2;
  ASSERT_TRUE(ok(updateObstacleFilter(prm, s, x)));
  EXPECT_TRUE(s.reinitialized);
  // Reset: the next sample initialises.
  resetObstacleFilter(s);
  EXPECT_FALSE(s.initialized);
  ASSERT_TRUE(ok(updateObstacleFilter(prm, s, sphereAt(b, 0.5))));
  EXPECT_TRUE(s.reinitialized);
}

// tau = 0: no filtering, the estimate is the measurement, P = sigma^2 (the plain 3-sigma
// margin), no lag.
TEST(ObstacleFilter, ZeroTimeConstantPassesTheMeasurementThrough) {
  ObstacleFilterParams prm;
  prm.sigma_m = 0.02;
  prm.max_speed_m_s = 1.6;
  ObstacleFilterState s;
  std::mt19937_64 rng(3);
  for (int k = 0; k < 100; ++k) {
    const Vec3<double> z = Vec3<double>(0.5, 0.0, 0.5) + 0.05 * randomUnit(rng);
    ASSERT_TRUE(ok(updateObstacleFilter(prm, s, sphereAt(z, k * 1e-3))));
    EXPECT_EQ(s.p0_m, z);
    EXPECT_DOUBLE_EQ(filteredSigma(s), 0.02);
    EXPECT_EQ(s.lag_bound_m, 0.0);
    EXPECT_DOUBLE_EQ(filterDistanceMargin(s), 0.06);
  }
}

TEST(ObstacleFilter, RejectsNonFiniteInputAndKeepsState) {
  ObstacleFilterParams prm;
  prm.time_constant_s = 0.05;
  prm.sigma_m = 0.01;
  prm.max_speed_m_s = 1.6;
  ObstacleFilterState s;
  ASSERT_TRUE(ok(updateObstacleFilter(prm, s, sphereAt(Vec3<double>(0.5, 0, 0.5), 1.0))));
  const ObstacleFilterState before = s;
  const double nan = std::nan(""), inf = INFINITY;
  auto same = [&](const ObstacleFilterState& a) {
    return a.initialized == before.initialized && a.p0_m == before.p0_m && a.p1_m == before.p1_m &&
           a.stamp_s == before.stamp_s && a.variance_m2 == before.variance_m2 &&
           a.lag_bound_m == before.lag_bound_m;
  };
  for (int c = 0; c < 7; ++c) {
    hal::ObstacleMsg m = sphereAt(Vec3<double>(0.5, 0, 0.5), 1.001);
    switch (c) {
      case 0:
        m.position_m(1) = nan;
        break;
      case 1:
        m.position_m(0) = inf;
        break;
      case 2:
        m.stamp_s = nan;
        break;
      case 3:
        m.radius_m = nan;
        break;
      case 4:
        m.has_velocity = true;
        m.velocity_m_s(2) = inf;
        break;
      case 5:
        m.shape = hal::ObstacleShape::kCapsule;
        m.segment_end_m(0) = nan;
        break;
      case 6:
        m.shape = hal::ObstacleShape::kBox;
        m.half_extents_m(1) = -inf * 0.0;
        break;
    }
    EXPECT_EQ(updateObstacleFilter(prm, s, m), Status::kNonFiniteInput) << c;
    EXPECT_TRUE(same(s)) << c;
    EXPECT_TRUE(filterDistanceMargin(s) >= 0.0 && std::isfinite(filterDistanceMargin(s)));
  }
  // Stamp not advancing.
  EXPECT_EQ(updateObstacleFilter(prm, s, sphereAt(Vec3<double>(0.6, 0, 0.5), 1.0)),
            Status::kOutOfRange);
  EXPECT_TRUE(same(s));
  // Invalid parameters.
  for (int c = 0; c < 4; ++c) {
    ObstacleFilterParams bad = prm;
    if (c == 0) bad.time_constant_s = -1.0;
    if (c == 1) bad.sigma_m = nan;
    if (c == 2) bad.max_speed_m_s = -0.1;
    if (c == 3) bad.reinit_after_s = inf;
    EXPECT_EQ(updateObstacleFilter(bad, s, sphereAt(Vec3<double>(0.6, 0, 0.5), 1.01)),
              Status::kInvalidArgument)
        << c;
    EXPECT_TRUE(same(s));
  }
}
