// Trajectory: C^2 continuity, derivatives vs finite differences, way-points reached.
#include <gtest/gtest.h>

#include "control_test_helpers.hpp"
#include "lwr/control/trajectory.hpp"

using namespace lwr;
using namespace lwr::control;

namespace {

Pose<double> startPose() {
  Pose<double> s;
  s.p = Vec3<double>(0.5, -0.1, 0.6);
  s.R = test::rotY(2.5) * test::rotZ(0.4);
  return s;
}

Trajectory makeTrajectory() {
  Trajectory t;
  Pose<double> far = startPose();
  far.p += Vec3<double>(0.05, 0.02, -0.03);
  far.R = far.R * test::rotX(0.1);
  EXPECT_EQ(t.configure(test::squareCycle(startPose())), Status::kOk);
  EXPECT_EQ(t.setStart(far, 1.0), Status::kOk);  // approach segment is non-trivial
  return t;
}

TrajectorySample at(const Trajectory& t, double s) {
  TrajectorySample r;
  EXPECT_EQ(t.sample(s, r), Status::kOk);
  return r;
}

// Rotation vector of Rb Ra^T (base frame).
Vec3<double> rotDiff(const Mat3<double>& Rb, const Mat3<double>& Ra) {
  double a;
  Vec3<double> ax;
  rotationLog(Rb * Ra.transpose(), a, ax);
  return a * ax;
}

}  // namespace

TEST(Trajectory, MinimumJerkScalingBoundaryValues) {
  const double T = 2.0;
  const TimeScaling a = minimumJerk(0.0, T), b = minimumJerk(T, T), m = minimumJerk(1.0, T);
  EXPECT_DOUBLE_EQ(a.s, 0.0);
  EXPECT_DOUBLE_EQ(a.sd, 0.0);
  EXPECT_DOUBLE_EQ(a.sdd, 0.0);
  EXPECT_NEAR(b.s, 1.0, 1e-15);
  EXPECT_NEAR(b.sd, 0.0, 1e-15);
  EXPECT_NEAR(b.sdd, 0.0, 1e-14);
  EXPECT_NEAR(m.s, 0.5, 1e-15);
  EXPECT_NEAR(m.sd, 1.875 / T, 1e-15);  // 30/16 / T: peak velocity of minimum jerk
}

TEST(Trajectory, DerivativesMatchFiniteDifferences) {
  const Trajectory t = makeTrajectory();
  const double h = 1e-5;
  for (double s = 0.9; s < 1.0 + 0.5 + 2 * t.cyclePeriod(); s += 0.0137) {
    const TrajectorySample a = at(t, s - h), b = at(t, s + h), c = at(t, s);
    const Vec3<double> v_fd = (b.pose.p - a.pose.p) / (2 * h);
    const Vec3<double> w_fd = rotDiff(b.pose.R, a.pose.R) / (2 * h);
    const Vec6<double> acc_fd = (b.velocity - a.velocity) / (2 * h);
    EXPECT_LT((v_fd - c.velocity.head<3>()).norm(), 1e-6) << "t=" << s;
    EXPECT_LT((w_fd - c.velocity.tail<3>()).norm(), 1e-6) << "t=" << s;
    EXPECT_LT((acc_fd - c.acceleration).norm(), 1e-4) << "t=" << s;
  }
}

TEST(Trajectory, ContinuousUpToAccelerationAcrossSegmentBoundaries) {
  const Trajectory t = makeTrajectory();
  const TrajectoryParams& p = t.params();
  // All boundaries: end of approach, each dwell end, each move end, over two cycles.
  double b = 1.0 + p.approach_duration_s;
  const double h = 1e-7;
  for (int c = 0; c < 2; ++c) {
    for (int i = 0; i < 4; ++i) {
      const double bounds[2] = {b, b + p.dwell_s};
      for (double tb : bounds) {
        const TrajectorySample l = at(t, tb - h), r = at(t, tb + h);
        EXPECT_LT((l.pose.p - r.pose.p).norm(), 1e-8);
        EXPECT_LT(rotDiff(l.pose.R, r.pose.R).norm(), 1e-8);
        EXPECT_LT((l.velocity - r.velocity).norm(), 1e-6);
        EXPECT_LT((l.acceleration - r.acceleration).norm(), 1e-4);
      }
      b += p.dwell_s + p.segment_duration_s[i];
    }
  }
}

TEST(Trajectory, RestsAtWayPointsAndRepeats) {
  const Trajectory t = makeTrajectory();
  const TrajectoryParams& p = t.params();
  double s = 1.0 + p.approach_duration_s + 0.5 * p.dwell_s;
  for (int c = 0; c < 3; ++c) {
    for (int i = 0; i < 4; ++i) {
      const TrajectorySample r = at(t, s);
      EXPECT_LT((r.pose.p - p.position_m[i]).norm(), 1e-12);
      EXPECT_LT((r.pose.R - p.rotation[i]).norm(), 1e-12);
      EXPECT_EQ(r.velocity.norm(), 0.0);
      EXPECT_EQ(r.segment, 1 + 2 * i);
      s += p.dwell_s + p.segment_duration_s[i];
    }
  }
  // Before the start: hold the start pose.
  const TrajectorySample r = at(t, 0.0);
  EXPECT_EQ(r.segment, -1);
  EXPECT_EQ(r.velocity.norm(), 0.0);
}

TEST(Trajectory, RejectsBadParameters) {
  Trajectory t;
  TrajectoryParams p = test::squareCycle(startPose());
  p.segment_duration_s[2] = 0.0;
  EXPECT_NE(t.configure(p), Status::kOk);
  p = test::squareCycle(startPose());
  p.rotation[1](0, 0) = 2.0;  // not a rotation
  EXPECT_NE(t.configure(p), Status::kOk);
  p = test::squareCycle(startPose());
  p.position_m[3](1) = std::nan("");
  EXPECT_NE(t.configure(p), Status::kOk);
  p = test::squareCycle(startPose());
  p.num_waypoints = 1;
  EXPECT_NE(t.configure(p), Status::kOk);
  TrajectorySample s;
  EXPECT_NE(t.sample(0.0, s), Status::kOk);  // not configured
  ASSERT_EQ(t.configure(test::squareCycle(startPose())), Status::kOk);
  ASSERT_EQ(t.setStart(startPose(), 0.0), Status::kOk);
  EXPECT_EQ(t.sample(std::nan(""), s), Status::kNonFiniteInput);
}
