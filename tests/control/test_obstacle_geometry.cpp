// Closest points vs sampled brute force; degenerate and penetrating cases.
#include <gtest/gtest.h>

#include <cstring>
#include <random>

#include "control_test_helpers.hpp"
#include "lwr/control/obstacle_geometry.hpp"

using namespace lwr;
using namespace lwr::control;

namespace {

// Independent distance from a point to each obstacle's solid (0 inside).
double pointToObstacle(const ObstacleGeom& o, const Vec3<double>& x, int samples) {
  if (o.shape == hal::ObstacleShape::kSphere) return std::fmax((x - o.p0).norm() - o.radius_m, 0.0);
  if (o.shape == hal::ObstacleShape::kCapsule) {
    double best = 1e300;
    for (int k = 0; k <= samples; ++k) {
      const Vec3<double> s = o.p0 + (double(k) / samples) * (o.p1 - o.p0);
      best = std::fmin(best, (x - s).norm());
    }
    return std::fmax(best - o.radius_m, 0.0);
  }
  Vec3<double> d;
  for (int i = 0; i < 3; ++i)
    d(i) = std::fmax(std::fabs(x(i) - o.p0(i)) - o.half_extents_m(i), 0.0);
  return d.norm();
}

double bruteForce(const CapsuleGeom& r, const ObstacleGeom& o, int samples) {
  double best = 1e300;
  for (int k = 0; k <= samples; ++k) {
    const Vec3<double> x = r.a + (double(k) / samples) * (r.b - r.a);
    best = std::fmin(best, pointToObstacle(o, x, samples));
  }
  return best - r.radius_m;
}

ObstacleGeom randomObstacle(std::mt19937& rng, int shape) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  ObstacleGeom o;
  o.shape = static_cast<hal::ObstacleShape>(shape);
  o.p0 = test::randomMatrix<3, 1>(rng, 0.5);
  o.p1 = o.p0 + test::randomMatrix<3, 1>(rng, 0.3);
  o.radius_m = 0.1 * u(rng);
  o.half_extents_m = Vec3<double>(0.05 + 0.2 * u(rng), 0.05 + 0.2 * u(rng), 0.05 + 0.2 * u(rng));
  if (o.shape == hal::ObstacleShape::kBox) o.radius_m = 0.0;
  return o;
}

}  // namespace

TEST(ObstacleGeometry, DistanceMatchesSampledBruteForce) {
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const int samples = 1500;
  for (int shape = 0; shape < 3; ++shape) {
    int separated = 0;
    for (int trial = 0; trial < 60; ++trial) {
      CapsuleGeom r;
      r.a = test::randomMatrix<3, 1>(rng, 0.8);
      r.b = r.a + test::randomMatrix<3, 1>(rng, 0.2);
      r.radius_m = 0.05 * u(rng);
      const ObstacleGeom o = randomObstacle(rng, shape);
      ClosestPoints cp;
      ASSERT_EQ(closestPoints(r, o, Vec3<double>::UnitZ(), cp), Status::kOk);
      const double brute = bruteForce(r, o, samples);
      if (brute > 0.0) {
        ++separated;
        // Sampling can only over-estimate the distance; the resolution bounds the excess.
        EXPECT_LE(cp.d_m, brute + 1e-9) << "shape " << shape;
        EXPECT_GE(cp.d_m, brute - 2.0 / samples) << "shape " << shape;
        // C on the robot surface, P on the obstacle surface, n = (P - C)/|P - C|, d = |P - C|.
        EXPECT_NEAR((cp.p - cp.c).norm(), cp.d_m, 1e-9);
        EXPECT_LT((cp.n - (cp.p - cp.c).normalized()).norm(), 1e-6);
        EXPECT_NEAR(pointToObstacle(o, cp.p, 4000), 0.0, 1e-3);
        EXPECT_NEAR((cp.c - closestOnSegment(r.a, r.b, cp.c)).norm(), r.radius_m, 1e-9);
      } else {
        EXPECT_LE(cp.d_m, 2.0 / samples) << "shape " << shape;  // touching or penetrating
      }
      EXPECT_NEAR(cp.n.norm(), 1.0, 1e-12);
    }
    EXPECT_GT(separated, 20);
  }
}

TEST(ObstacleGeometry, SphereCentredOnTheSegmentIsDegenerate) {
  CapsuleGeom r;
  r.a = Vec3<double>(0, 0, 0);
  r.b = Vec3<double>(0, 0, 0.2);
  r.radius_m = 0.05;
  ObstacleGeom o;
  o.shape = hal::ObstacleShape::kSphere;
  o.p0 = Vec3<double>(0, 0, 0.1);
  o.radius_m = 0.1;
  ClosestPoints cp;
  ASSERT_EQ(closestPoints(r, o, Vec3<double>(0, 2, 0), cp), Status::kOk);
  EXPECT_TRUE(cp.degenerate);
  EXPECT_NEAR(cp.d_m, -0.15, 1e-12);
  EXPECT_LT((cp.n - Vec3<double>::UnitY()).norm(), 1e-12);  // the fallback, normalised
  // A zero fallback still gives a unit normal.
  ASSERT_EQ(closestPoints(r, o, Vec3<double>::Zero(), cp), Status::kOk);
  EXPECT_NEAR(cp.n.norm(), 1.0, 1e-12);
}

TEST(ObstacleGeometry, PenetratingABoxPointsIntoTheBox) {
  CapsuleGeom r;
  r.a = Vec3<double>(0.0, 0.0, 0.25);
  r.b = Vec3<double>(0.0, 0.0, 0.45);
  r.radius_m = 0.02;
  ObstacleGeom o;
  o.shape = hal::ObstacleShape::kBox;
  o.p0 = Vec3<double>(0, 0, 0);
  o.half_extents_m = Vec3<double>(0.5, 0.5, 0.3);
  ClosestPoints cp;
  ASSERT_EQ(closestPoints(r, o, Vec3<double>::UnitX(), cp), Status::kOk);
  EXPECT_NEAR(cp.d_m, -0.05 - 0.02, 1e-6);  // deepest point a is 5 cm below the top face
  EXPECT_LT((cp.n - Vec3<double>(0, 0, -1)).norm(), 1e-12);  // moving along -n = +z exits
  EXPECT_LT((cp.core - r.a).norm(), 1e-6);
}

TEST(ObstacleGeometry, RejectsNonFiniteAndNegativeSizes) {
  CapsuleGeom r;
  ObstacleGeom o;
  ClosestPoints cp;
  o.p0(1) = std::nan("");
  EXPECT_EQ(closestPoints(r, o, Vec3<double>::UnitX(), cp), Status::kNonFiniteInput);
  o.p0(1) = 0.0;
  o.radius_m = -1.0;
  EXPECT_EQ(closestPoints(r, o, Vec3<double>::UnitX(), cp), Status::kOutOfRange);
}

// The box search compares boxSignedDistanceValue: it must be boxSignedDistance's value to the
// bit (inside, outside, on faces, edges and corners), or the closest points would change.
TEST(ObstacleGeometry, BoxDistanceValueIsBoxSignedDistanceBitForBit) {
  std::mt19937 rng(23);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int inside = 0, outside = 0;
  for (int i = 0; i < 20000; ++i) {
    const Vec3<double> c(u(rng), u(rng), u(rng));
    const Vec3<double> half(0.5 * std::fabs(u(rng)), 0.5 * std::fabs(u(rng)), 0.0);
    Vec3<double> x = c + Vec3<double>(u(rng), u(rng), u(rng));
    if (i % 4 == 0) x(i % 3) = c(i % 3) + half(i % 3);  // on a face plane
    Vec3<double> surface, outward;
    const double full = boxSignedDistance(c, half, x, surface, outward);
    const double value = boxSignedDistanceValue(c, half, x);
    ASSERT_EQ(std::memcmp(&full, &value, sizeof full), 0) << i << ": " << full << " vs " << value;
    (full > 0.0 ? outside : inside)++;
  }
  EXPECT_GT(inside, 100);
  EXPECT_GT(outside, 100);
}

// closestOnSegmentToBox against a dense sampling of the signed distance along the segment
// (the sampled minimum can only over-estimate; its resolution bounds the excess): segments
// outside, through and inside boxes, parallel to faces (components of b - a exactly zero),
// ending on a face plane, and points (a = b).
TEST(ObstacleGeometry, BoxMinimumAlongTheSegmentMatchesDenseSampling) {
  std::mt19937 rng(29);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  constexpr int kSamples = 20000;
  int outside = 0, penetrating = 0;
  double worst_excess = 0.0;
  for (int trial = 0; trial < 1500; ++trial) {
    const Vec3<double> c(u(rng), u(rng), u(rng));
    const Vec3<double> half(0.02 + 0.3 * std::fabs(u(rng)), 0.02 + 0.3 * std::fabs(u(rng)),
                            0.02 + 0.3 * std::fabs(u(rng)));
    Vec3<double> a = c + 0.4 * Vec3<double>(u(rng), u(rng), u(rng));
    if (trial % 3 == 0) a = c + half.cwiseProduct(Vec3<double>(u(rng), u(rng), u(rng)));  // inside
    Vec3<double> b = a + 0.6 * Vec3<double>(u(rng), u(rng), u(rng));
    if (trial % 5 == 1) b(trial % 3) = a(trial % 3);  // parallel to a pair of faces
    if (trial % 5 == 2) b((trial + 1) % 3) = c((trial + 1) % 3) + half((trial + 1) % 3);
    if (trial % 50 == 3) b = a;
    const double t = closestOnSegmentToBox(a, b, c, half);
    ASSERT_GE(t, 0.0);
    ASSERT_LE(t, 1.0);
    const double got = boxSignedDistanceValue(c, half, Vec3<double>(a + t * (b - a)));
    double sampled = 1e300;
    for (int k = 0; k <= kSamples; ++k) {
      const double s = double(k) / kSamples;
      sampled = std::fmin(sampled, boxSignedDistanceValue(c, half, Vec3<double>(a + s * (b - a))));
    }
    EXPECT_LE(got, sampled + 1e-12) << "trial " << trial;
    // The signed distance is 1-Lipschitz in space: between samples it drops by at most
    // |b - a| / kSamples below the sampled minimum.
    EXPECT_GE(got, sampled - (b - a).norm() / kSamples - 1e-12) << "trial " << trial;
    worst_excess = std::fmax(worst_excess, got - sampled);
    (sampled > 0.0 ? outside : penetrating)++;
  }
  EXPECT_GT(outside, 300);
  EXPECT_GT(penetrating, 300);
  EXPECT_LE(worst_excess, 1e-12);
}
