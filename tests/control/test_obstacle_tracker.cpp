// The obstacle tracker (obstacle_tracker.hpp) on its own, and inside the controller: every
// obstacle message is read before the joint state decides anything, so a sample that
// arrives while the joint state is unusable is taken (the next usable tick measures the
// distance from it and counts its age from its arrival).
#include <gtest/gtest.h>

#include <cmath>

#include "controller_fixture.hpp"
#include "lwr/control/obstacle_tracker.hpp"

using namespace lwr;
using namespace lwr::control;
using namespace lwr::control::test;

namespace {

constexpr double kDt = 1e-3;

TEST(ObstacleTracker, TakesPlausibleAdvancingSamplesOnly) {
  ObstacleTracker tr;
  tr.configure(ObstacleTrackerParams{});
  EXPECT_FALSE(tr.known());
  ObstacleReading r = tr.read(noObstacle(0.0), 0.0);
  EXPECT_FALSE(r.fresh);
  EXPECT_EQ(r.faults, 0U);
  EXPECT_FALSE(tr.known());

  r = tr.read(sphereObstacle(Vec3<double>(0.5, 0.1, 0.3), 0.05, 1.0), 2.0);
  EXPECT_TRUE(r.fresh);
  EXPECT_TRUE(tr.known());
  EXPECT_EQ(tr.stampS(), 1.0);
  EXPECT_EQ(tr.freshAtS(), 2.0);
  EXPECT_EQ(tr.geometry().p0, Vec3<double>(0.5, 0.1, 0.3));
  EXPECT_EQ(tr.geometry().radius_m, 0.05);

  // Same stamp: not fresh, geometry kept.
  r = tr.read(sphereObstacle(Vec3<double>(0.9, 0.1, 0.3), 0.05, 1.0), 2.001);
  EXPECT_FALSE(r.fresh);
  EXPECT_EQ(tr.geometry().p0, Vec3<double>(0.5, 0.1, 0.3));
  EXPECT_EQ(tr.freshAtS(), 2.0);

  // Implausible speed: flagged, not taken.
  hal::ObstacleMsg fast = sphereObstacle(Vec3<double>(0.6, 0.1, 0.3), 0.05, 1.1);
  fast.has_velocity = true;
  fast.velocity_m_s = Vec3<double>(10.0, 0.0, 0.0);
  r = tr.read(fast, 2.002);
  EXPECT_FALSE(r.fresh);
  EXPECT_EQ(r.faults, kObstacleInvalid);
  EXPECT_EQ(tr.geometry().p0, Vec3<double>(0.5, 0.1, 0.3));

  // Advancing stamp: taken with its velocity.
  hal::ObstacleMsg moving = sphereObstacle(Vec3<double>(0.6, 0.1, 0.3), 0.05, 1.2);
  moving.has_velocity = true;
  moving.velocity_m_s = Vec3<double>(-0.5, 0.0, 0.0);
  r = tr.read(moving, 2.003);
  EXPECT_TRUE(r.fresh);
  EXPECT_EQ(tr.velocityMS(), Vec3<double>(-0.5, 0.0, 0.0));

  // After reset the next plausible sample is taken whatever its stamp.
  tr.reset();
  EXPECT_FALSE(tr.known());
  r = tr.read(sphereObstacle(Vec3<double>(0.4, 0.0, 0.3), 0.05, 0.5), 3.0);
  EXPECT_TRUE(r.fresh);
  EXPECT_EQ(tr.geometry().p0, Vec3<double>(0.4, 0.0, 0.3));
  EXPECT_EQ(tr.velocityMS(), Vec3<double>::Zero());
}

TEST(ObstacleTracker, NonFiniteAndOutOfWorkspaceContentIsInvalid) {
  ObstacleTracker tr;
  tr.configure(ObstacleTrackerParams{});
  hal::ObstacleMsg m = sphereObstacle(Vec3<double>(std::nan(""), 0.0, 0.0), 0.05, 1.0);
  EXPECT_EQ(tr.read(m, 1.0).faults, kObstacleInvalid);
  m = sphereObstacle(Vec3<double>(200.0, 0.0, 0.0), 0.05, 1.0);
  EXPECT_EQ(tr.read(m, 1.0).faults, kObstacleInvalid);
  m = sphereObstacle(Vec3<double>(0.5, 0.0, 0.0), -0.1, 1.0);
  EXPECT_EQ(tr.read(m, 1.0).faults, kObstacleInvalid);
  EXPECT_FALSE(tr.known());
}

TEST(ObstacleTracker, FilteredGeometryIsTheFilterEstimate) {
  ObstacleTrackerParams p;
  p.filter_on = true;
  p.filter.time_constant_s = 0.02;
  p.filter.sigma_m = 0.01;
  p.filter.max_speed_m_s = 1.6;
  ObstacleTracker tr;
  tr.configure(p);
  ASSERT_TRUE(tr.read(sphereObstacle(Vec3<double>(0.5, 0.0, 0.3), 0.05, 0.0), 0.0).fresh);
  ASSERT_TRUE(tr.read(sphereObstacle(Vec3<double>(0.6, 0.0, 0.3), 0.05, 0.01), 0.01).fresh);
  // alpha = h / tau_f = 0.5: halfway between the estimate and the new measurement.
  EXPECT_NEAR(tr.geometry().p0.x(), 0.55, 1e-12);
  EXPECT_EQ(tr.geometry().p0, tr.filter().p0_m);
  EXPECT_GT(tr.filter().lag_bound_m, 0.0);
}

// The distance the controller measures at its current state to a sphere (independent
// closest-point computation on the tool capsule).
double toolDistance(const Controller& ctrl, const Vec3<double>& centre, double radius) {
  const ControllerConfig& cfg = ctrl.config();
  const Pose<double>& X7 = ctrl.data().body_pose[kDof];
  CapsuleGeom ee;
  ee.a = X7.p + X7.R * cfg.ee_capsule_a_m;
  ee.b = X7.p + X7.R * cfg.ee_capsule_b_m;
  ee.radius_m = cfg.ee_radius_m;
  ObstacleGeom o;
  o.p0 = o.p1 = centre;
  o.radius_m = radius;
  ClosestPoints cp;
  EXPECT_EQ(closestPoints(ee, o, Vec3<double>::UnitX(), cp), Status::kOk);
  return cp.d_m;
}

hal::JointStateMsg unusable(const Plant& plant) {
  hal::JointStateMsg m = plant.measure();
  m.valid = false;
  return m;
}

// A first sample that arrives in a tick with an unusable joint state is the obstacle of
// the next usable tick: no "never measured" timeout, its age counted from its arrival.
TEST(ControllerObstacleTracker, SampleDuringUnusableJointStateIsTaken) {
  Plant plant;
  Controller ctrl;
  const Pose<double> p0 = plant.eePose();
  ASSERT_EQ(ctrl.configure(ControllerConfig{}, squareCycle(p0)), Status::kOk);
  const Vec3<double> centre = p0.p + Vec3<double>(0.0, 0.6, 0.0);
  hal::TorqueCommandMsg cmd;
  StepReport rep;
  ctrl.step(unusable(plant), sphereObstacle(centre, 0.05, plant.t_s), plant.t_s, cmd, rep);
  EXPECT_EQ(rep.mode, Mode::kHoldLastValid);
  plant.step(cmd.tau_Nm, kDt);
  ctrl.step(plant.measure(), noObstacle(plant.t_s), plant.t_s, cmd, rep);
  EXPECT_TRUE(rep.obstacle_known);
  EXPECT_FALSE(rep.obstacle_fresh);
  EXPECT_EQ(rep.faults & kObstacleTimeout, 0U);
  EXPECT_NE(rep.faults & kObstacleStale, 0U);
  EXPECT_NEAR(rep.obstacle_age_s, kDt, 1e-12);
  EXPECT_EQ(rep.mode, Mode::kTracking);
  EXPECT_NEAR(rep.d_measured_m, toolDistance(ctrl, centre, 0.05), 1e-9);
}

// A new sample during an unusable tick replaces the older one: the next usable tick
// measures from the new position.
TEST(ControllerObstacleTracker, NewerSampleDuringUnusableJointStateReplacesTheOlder) {
  Plant plant;
  Controller ctrl;
  const Pose<double> p0 = plant.eePose();
  ASSERT_EQ(ctrl.configure(ControllerConfig{}, squareCycle(p0)), Status::kOk);
  const Vec3<double> first = p0.p + Vec3<double>(0.0, 0.8, 0.0);
  const Vec3<double> second = p0.p + Vec3<double>(0.0, 0.6, 0.2);
  hal::TorqueCommandMsg cmd;
  StepReport rep;
  ctrl.step(plant.measure(), sphereObstacle(first, 0.05, plant.t_s), plant.t_s, cmd, rep);
  ASSERT_EQ(rep.mode, Mode::kTracking);
  plant.step(cmd.tau_Nm, kDt);
  ctrl.step(unusable(plant), sphereObstacle(second, 0.05, plant.t_s), plant.t_s, cmd, rep);
  EXPECT_EQ(rep.mode, Mode::kHoldLastValid);
  plant.step(cmd.tau_Nm, kDt);
  // No message this tick: the geometry is the second sample's.
  ctrl.step(plant.measure(), noObstacle(plant.t_s), plant.t_s, cmd, rep);
  EXPECT_TRUE(rep.obstacle_known);
  EXPECT_FALSE(rep.obstacle_fresh);
  EXPECT_NEAR(rep.obstacle_age_s, kDt, 1e-12);
  const double d_second = toolDistance(ctrl, second, 0.05);
  const double d_first = toolDistance(ctrl, first, 0.05);
  ASSERT_GT(std::fabs(d_second - d_first), 0.05);  // the two samples are told apart
  EXPECT_NEAR(rep.d_measured_m, d_second, 1e-9);
}

}  // namespace
