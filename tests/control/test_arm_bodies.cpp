// The arm's bodies (arm_bodies.hpp) and the geometry of every (body, primitive) pair
// (arm_pairs.hpp): the capsules against the URDF joint origins, the closest points of
// every body against every shape by brute force, and the point Jacobian of C on each body
// by central finite differences of the forward kinematics.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "arm_scene.hpp"
#include "body_point_fd.hpp"
#include "lwr/control/arm_pairs.hpp"
#include "lwr/model/robot_params.hpp"

namespace lwr::control {
namespace {

using test::ArmScene;

TEST(ArmBodies, LinkCapsulesJoinSuccessiveJointOriginsAndTheToolIsTheEndEffectorCapsule) {
  ArmScene s;
  std::mt19937 rng(3);
  ASSERT_TRUE(s.setState(test::randomPosture(rng, s.model), Vec7<double>::Zero()));
  for (int k = 0; k < kNumArmLinkBodies; ++k) {
    const ArmBody& b = s.bodies.body[static_cast<std::size_t>(k)];
    EXPECT_EQ(b.link, k);
    const double* o = robot_params::joints[k].origin_xyz_m;  // the URDF table
    EXPECT_EQ(b.capsule.b_m, Vec3<double>(o[0], o[1], o[2])) << k;
    EXPECT_EQ(b.capsule.a_m, Vec3<double>::Zero()) << k;
    // In the base frame: from link_k's origin to link_{k+1}'s origin.
    const CapsuleGeom c = bodyCapsuleInBase(s.data, b.link, b.capsule);
    EXPECT_LT((c.a - s.data.body_pose[k].p).norm(), 1e-15) << k;
    EXPECT_LT((c.b - s.data.body_pose[k + 1].p).norm(), 1e-12) << k;
  }
  const ArmBody& tool = s.bodies.body[kToolArmBody];
  EXPECT_EQ(tool.link, kDof);
  EXPECT_EQ(tool.capsule.b_m, Vec3<double>(0.0, 0.0, 0.10));
  EXPECT_EQ(tool.capsule.radius_m, 0.06);
  EXPECT_EQ(s.bodies.body[0].capsule.radius_m, 0.05);
  EXPECT_FALSE(armBodyMoves(s.bodies.body[0]));
  for (int k = 1; k < kNumArmBodies; ++k)
    EXPECT_TRUE(armBodyMoves(s.bodies.body[static_cast<std::size_t>(k)]));
}

// Brute force, independent of obstacle_geometry.hpp: the distance between the sampled
// robot core segment and the obstacle (its sampled core for sphere and capsule, whose
// surfaces are their cores swept by the radius; for a box the exact distance of each
// sample to the solid box), minus the radii. Samples lie on the sets, so the result is
// never below the true distance; it exceeds it by at most `resolution_m` (half the
// spacing of each sampling).
struct BruteForce {
  double d_m = 0.0;
  double resolution_m = 0.0;
  bool core_inside_box = false;
};

BruteForce bruteForceDistance(const CapsuleGeom& r, const ObstaclePrimitive& o) {
  constexpr int kSegment = 400;
  BruteForce out;
  double best = 1e300;
  const double seg_step = (r.b - r.a).norm() / kSegment;
  auto segPoint = [&](int i) -> Vec3<double> { return r.a + (double(i) / kSegment) * (r.b - r.a); };
  if (o.shape != hal::ObstacleShape::kBox) {
    const bool cap = o.shape == hal::ObstacleShape::kCapsule;
    const int m = cap ? kSegment : 0;
    for (int i = 0; i <= kSegment; ++i)
      for (int j = 0; j <= m; ++j) {
        const Vec3<double> y =
            cap ? Vec3<double>(o.position_m + (double(j) / m) * (o.segment_end_m - o.position_m))
                : o.position_m;
        best = std::fmin(best, (segPoint(i) - y).norm());
      }
    out.d_m = best - r.radius_m - o.radius_m;
    out.resolution_m =
        0.5 * seg_step + (cap ? 0.5 * (o.segment_end_m - o.position_m).norm() / kSegment : 0.0);
    return out;
  }
  // A box is axis-aligned in the base frame: the exact distance of a point outside it to
  // the solid box is the norm of its excess over the half extents, axis by axis, so only
  // the robot's segment is sampled.
  const Vec3<double>& h = o.half_extents_m;
  for (int i = 0; i <= kSegment; ++i) {
    const Vec3<double> excess = (segPoint(i) - o.position_m).cwiseAbs() - h;
    if (excess.maxCoeff() < 0.0) out.core_inside_box = true;
    best = std::fmin(best, excess.cwiseMax(0.0).norm());
  }
  out.d_m = best - r.radius_m;
  out.resolution_m = 0.5 * seg_step;
  return out;
}

ArmPairParams farReachingParams() {
  ArmPairParams p;
  for (EnergyParams& e : p.energy) {
    e.d_safe_m = 0.1;
    e.d_max_m = 10.0;  // every pair gets its dynamic terms
  }
  p.credit_receding_obstacle = true;
  return p;
}

// One primitive of `shape` near body k, all eight bodies evaluated against it.
struct OnePrimitiveScene {
  ArmScene s;
  ArmPairTerms terms;
  bool make(std::mt19937& rng, int k, hal::ObstacleShape shape) {
    std::uniform_real_distribution<double> u(0.0, 1.0);
    if (!s.setState(test::randomPosture(rng, s.model), test::randomVelocity(rng, 1.0)))
      return false;
    s.obstacles.count = 1;
    s.obstacles.primitive[0] = test::primitiveNear(
        rng, s.data, s.bodies.body[static_cast<std::size_t>(k)], shape, -0.04 + 0.2 * u(rng));
    const TickDynamics view = s.dyn.view();
    return ok(computeArmPairTerms(s.tick(view), farReachingParams(), terms));
  }
};

TEST(ArmPairGeometry, ClosestPointsOfEveryBodyAgainstEveryShapeMatchBruteForce) {
  std::mt19937 rng(11);
  int separated = 0, penetrating = 0;
  static OnePrimitiveScene sc;  // large: static storage
  for (int shape = 0; shape < 3; ++shape)
    for (int k = 0; k < kNumArmBodies; ++k)
      for (int trial = 0; trial < 4; ++trial) {
        ASSERT_TRUE(sc.make(rng, k, test::shapeNumber(shape)));
        for (int body = 0; body < kNumArmBodies; ++body) {
          const ArmPairTerm& t = sc.terms.pair[static_cast<std::size_t>(armPairIndex(body, 0))];
          ASSERT_TRUE(t.evaluated);
          const ArmBody& b = sc.s.bodies.body[static_cast<std::size_t>(body)];
          const CapsuleGeom r = bodyCapsuleInBase(sc.s.data, b.link, b.capsule);
          const BruteForce bf = bruteForceDistance(r, sc.s.obstacles.primitive[0]);
          const double tol = bf.resolution_m + 1e-9;
          if (bf.core_inside_box) {
            ++penetrating;
            EXPECT_LT(t.cp.d_m, -r.radius_m) << shape << " " << body;
          } else if (bf.d_m > tol) {
            ++separated;
            EXPECT_LE(t.cp.d_m, bf.d_m + 1e-9) << shape << " " << body;
            EXPECT_GE(t.cp.d_m, bf.d_m - tol) << shape << " " << body;
            // C on the body's surface, P = C + d n.
            EXPECT_NEAR((t.cp.c - closestOnSegment(r.a, r.b, t.cp.c)).norm(), r.radius_m, 1e-9);
            EXPECT_LT((t.cp.p - t.cp.c - t.cp.d_m * t.cp.n).norm(), 1e-9);
          } else {
            ++penetrating;  // touching or overlapping within the resolution
            EXPECT_LE(t.cp.d_m, bf.d_m + 1e-9) << shape << " " << body;
          }
          EXPECT_NEAR(t.cp.n.norm(), 1.0, 1e-12);
        }
      }
  EXPECT_GT(separated, 100);
  EXPECT_GT(penetrating, 5);
}

TEST(ArmPairGeometry, PointJacobianOfCOnEachBodyMatchesFiniteDifferences) {
  std::mt19937 rng(23);
  static OnePrimitiveScene sc;
  int checked = 0;
  for (int k = 0; k < kNumArmBodies; ++k)
    for (int trial = 0; trial < 6; ++trial) {
      ASSERT_TRUE(sc.make(rng, k, test::shapeNumber(trial % 3)));
      for (int body = 0; body < kNumArmBodies; ++body) {
        const ArmPairTerm& t = sc.terms.pair[static_cast<std::size_t>(armPairIndex(body, 0))];
        const int link = sc.s.bodies.body[static_cast<std::size_t>(body)].link;
        ASSERT_TRUE(t.evaluated);
        // C as a material point of its link: c_body maps back onto C.
        const Pose<double>& X = sc.s.data.body_pose[link];
        EXPECT_LT((X.p + X.R * t.c_body_m - t.cp.c).norm(), 1e-12);
        // Central differences, h = 1e-6 rad: truncation ~h^2 |p'''| ~ 1e-12 m, rounding
        // ~1e-16 / h = 1e-10; 1e-8 covers both.
        const Mat3x7<double> J_fd =
            test::linearJacobianFd(sc.s.model, sc.s.dyn.q, link, t.c_body_m);
        if (link == 0) {
          EXPECT_FALSE(t.dynamic && t.m_eq_ok);
          EXPECT_LT(J_fd.norm(), 1e-12);
          continue;
        }
        const Row7<double> JC_fd = t.cp.n.transpose() * J_fd;
        EXPECT_LT((t.J_C - JC_fd).cwiseAbs().maxCoeff(), 1e-8) << body;
        for (int j = link; j < kDof; ++j) EXPECT_EQ(t.J_C(j), 0.0) << body << " joint " << j;
        ++checked;
      }
    }
  EXPECT_EQ(checked, kNumArmBodies * 6 * (kNumArmBodies - 1));
}

}  // namespace
}  // namespace lwr::control
