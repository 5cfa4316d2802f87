// Bad inputs: NaN/Inf/huge in every input field, timestamps backwards, sensor invalid
// for 1 and 1000 ticks, obstacle inside the robot, q outside the joint limits, bad
// config. Every tick: the command is finite, within the torque limits, and the right
// flag is set.
#include <gtest/gtest.h>

#include <cstring>
#include <functional>
#include <limits>

#include "controller_fixture.hpp"
#include "lwr/qp/instantiations.hpp"

using namespace lwr;
using namespace lwr::control;
using namespace lwr::control::test;

namespace {

constexpr double kDt = 1e-3;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

class ControllerFaults : public ::testing::Test {
 protected:
  void SetUp() override {
    cfg.energy.variant = EnergyVariant::kSignedDirectional;
    const Pose<double> p0 = plant.eePose();
    traj = squareCycle(p0);
    centre = p0.p + Vec3<double>(0.0, 0.45, 0.0);
    ASSERT_EQ(ctrl.configure(cfg, traj), Status::kOk);
    for (int k = 0; k < 700; ++k) tick();  // into the first move, constraint active
    ASSERT_TRUE(rep.constraint_applies);
    ASSERT_EQ(rep.mode, Mode::kTracking);
  }

  hal::ObstacleMsg goodObstacle() const { return sphereObstacle(centre, 0.05, plant.t_s); }

  // One closed-loop tick with optional corruption of the inputs.
  void tick(const std::function<void(hal::JointStateMsg&, hal::ObstacleMsg&, double&)>& corrupt =
                nullptr) {
    hal::JointStateMsg js = plant.measure();
    hal::ObstacleMsg ob = goodObstacle();
    double now = plant.t_s;
    if (corrupt) corrupt(js, ob, now);
    ctrl.step(js, ob, now, cmd, rep);
    ASSERT_TRUE(cmd.tau_Nm.allFinite());
    ASSERT_TRUE(withinLimits(cmd.tau_Nm, cfg)) << cmd.tau_Nm.transpose();
    ASSERT_EQ(cmd.fault_flags, rep.faults);
    plant.step(cmd.tau_Nm, kDt);
  }

  Plant plant;
  Controller ctrl;
  ControllerConfig cfg;
  TrajectoryParams traj;
  Vec3<double> centre;
  hal::TorqueCommandMsg cmd;
  StepReport rep;
};

}  // namespace

TEST_F(ControllerFaults, NonFiniteJointStateInEveryField) {
  for (double bad : {kNaN, kInf, -kInf}) {
    for (int i = 0; i < kDof; ++i) {
      tick([&](hal::JointStateMsg& js, hal::ObstacleMsg&, double&) { js.q_rad(i) = bad; });
      EXPECT_TRUE(rep.faults & kJointStateNonFinite);
      EXPECT_EQ(rep.mode, Mode::kHoldLastValid);
      tick([&](hal::JointStateMsg& js, hal::ObstacleMsg&, double&) { js.qd_rad_s(i) = bad; });
      EXPECT_TRUE(rep.faults & kJointStateNonFinite);
      tick();  // recovers: flags clear
      EXPECT_EQ(rep.faults & (kJointStateNonFinite | kJointStateTimeout), 0u);
      EXPECT_EQ(rep.mode, Mode::kTracking);
    }
    tick([&](hal::JointStateMsg& js, hal::ObstacleMsg&, double&) { js.stamp_s = bad; });
    EXPECT_TRUE(rep.faults & kJointStateNonFinite);
    tick();
  }
}

TEST_F(ControllerFaults, HugeJointStateIsOutOfRange) {
  for (int i = 0; i < kDof; ++i) {
    tick([&](hal::JointStateMsg& js, hal::ObstacleMsg&, double&) { js.q_rad(i) = 1e12; });
    EXPECT_TRUE(rep.faults & kJointStateOutOfRange);
    EXPECT_NE(rep.mode, Mode::kTracking);
    tick([&](hal::JointStateMsg& js, hal::ObstacleMsg&, double&) { js.qd_rad_s(i) = -1e300; });
    EXPECT_TRUE(rep.faults & kJointStateOutOfRange);
    EXPECT_NE(rep.mode, Mode::kTracking);
    tick();
  }
}

TEST_F(ControllerFaults, JointPositionOutsideTheLimits) {
  // Beyond the limit by more than the tolerance: out of range, damped braking at q.
  tick([&](hal::JointStateMsg& js, hal::ObstacleMsg&, double&) {
    js.q_rad(3) = cfg.limits.q_max_rad(3) + 0.2;
  });
  EXPECT_TRUE(rep.faults & kJointStateOutOfRange);
  EXPECT_EQ(rep.mode, Mode::kDampedBraking);
  tick([&](hal::JointStateMsg& js, hal::ObstacleMsg&, double&) {
    js.q_rad(0) = cfg.limits.q_min_rad(0) - 1.0;
  });
  EXPECT_TRUE(rep.faults & kJointStateOutOfRange);
  // Within the tolerance: no fault, the QP runs (braking rows ask to move back).
  tick([&](hal::JointStateMsg& js, hal::ObstacleMsg&, double&) {
    js.q_rad(3) = cfg.limits.q_max_rad(3) + 0.01;
  });
  EXPECT_FALSE(rep.faults & kJointStateOutOfRange);
  EXPECT_TRUE(rep.qp_solved);
}

TEST_F(ControllerFaults, JointStateInvalidOneTickAndThousandTicks) {
  tick([&](hal::JointStateMsg& js, hal::ObstacleMsg&, double&) { js.valid = false; });
  EXPECT_TRUE(rep.faults & kJointStateInvalid);
  EXPECT_FALSE(rep.faults & kJointStateTimeout);
  EXPECT_EQ(rep.mode, Mode::kHoldLastValid);
  tick();
  EXPECT_EQ(rep.mode, Mode::kTracking);
  int timeouts = 0;
  for (int k = 0; k < 1000; ++k) {
    tick([&](hal::JointStateMsg& js, hal::ObstacleMsg&, double&) { js.valid = false; });
    EXPECT_TRUE(rep.faults & kJointStateInvalid);
    if (rep.faults & kJointStateTimeout) ++timeouts;
  }
  // Timeout 10 ms: the first ~10 ticks damp with the last state, then gravity only.
  EXPECT_GE(timeouts, 1000 - 11);
  EXPECT_LE(timeouts, 1000 - 9);
  for (int k = 0; k < 5; ++k) tick();
  EXPECT_EQ(rep.faults & (kJointStateInvalid | kJointStateTimeout), 0u);
}

// A braking tick reports what it did not compute as NaN (zone -1), not as 0: a maximum or
// minimum over the logged values is then taken over computed ones only.
TEST_F(ControllerFaults, BrakingTickReportsUncomputedValuesAsNaN) {
  ASSERT_TRUE(std::isfinite(rep.S_J) && std::isfinite(rep.E_lim_J) && std::isfinite(rep.d_m));
  ASSERT_TRUE(rep.ee_desired.p.allFinite());
  tick([&](hal::JointStateMsg& js, hal::ObstacleMsg&, double&) { js.valid = false; });
  ASSERT_EQ(rep.mode, Mode::kHoldLastValid);
  for (double v : {rep.d_m, rep.d_measured_m, rep.v_m_s, rep.m_eq_kg, rep.S_J, rep.E_lim_J})
    EXPECT_TRUE(std::isnan(v)) << v;
  EXPECT_EQ(rep.energy_zone, -1);
  EXPECT_FALSE(rep.constraint_applies);
  EXPECT_TRUE(rep.ee_desired.p.array().isNaN().all());
  EXPECT_TRUE(rep.tracking_error.array().isNaN().all());
  EXPECT_EQ(rep.trajectory_segment, -1);
  // The next good tick computes them again.
  tick();
  EXPECT_TRUE(std::isfinite(rep.S_J) && std::isfinite(rep.E_lim_J) && std::isfinite(rep.d_m));
  EXPECT_TRUE(rep.ee_desired.p.allFinite());
  EXPECT_GE(rep.energy_zone, 0);
}

TEST_F(ControllerFaults, TimestampsBackwards) {
  tick([&](hal::JointStateMsg& js, hal::ObstacleMsg&, double&) { js.stamp_s -= 0.5; });
  EXPECT_TRUE(rep.faults & kTimestampNotAdvancing);
  EXPECT_EQ(rep.mode, Mode::kHoldLastValid);
  // Equal to the last accepted stamp (one tick older than the rejected one's tick).
  tick([&](hal::JointStateMsg& js, hal::ObstacleMsg&, double&) { js.stamp_s -= 2 * kDt; });
  EXPECT_TRUE(rep.faults & kTimestampNotAdvancing);
  tick();
  EXPECT_FALSE(rep.faults & kTimestampNotAdvancing);
  // Controller clock backwards / non-finite: flagged, a synthetic clock keeps counting.
  tick([&](hal::JointStateMsg&, hal::ObstacleMsg&, double& now) { now -= 1.0; });
  EXPECT_TRUE(rep.faults & kTimestampNotAdvancing);
  tick([&](hal::JointStateMsg&, hal::ObstacleMsg&, double& now) { now = kNaN; });
  EXPECT_TRUE(rep.faults & kTimestampNotAdvancing);
  EXPECT_TRUE(std::isfinite(cmd.stamp_s));
  tick();
  EXPECT_FALSE(rep.faults & kTimestampNotAdvancing);
}

TEST_F(ControllerFaults, HugeControllerTimeStaysSafe) {
  // A clock jump far ahead (the trajectory time jumps with it): all finite, in limits.
  tick([&](hal::JointStateMsg&, hal::ObstacleMsg&, double& now) { now = 1e300; });
  EXPECT_FALSE(rep.faults & kTimestampNotAdvancing);
  // The real clock is now "behind": flagged every tick, still finite and within limits.
  for (int k = 0; k < 5; ++k) {
    tick();
    EXPECT_TRUE(rep.faults & kTimestampNotAdvancing);
  }
}

TEST_F(ControllerFaults, BadObstacleContentInEveryField) {
  const std::function<void(hal::ObstacleMsg&)> corruptions[] = {
      [](hal::ObstacleMsg& o) { o.position_m(0) = kNaN; },
      [](hal::ObstacleMsg& o) { o.position_m(2) = kInf; },
      [](hal::ObstacleMsg& o) { o.position_m(1) = 1e300; },
      [](hal::ObstacleMsg& o) { o.radius_m = kNaN; },
      [](hal::ObstacleMsg& o) { o.radius_m = -0.1; },
      [](hal::ObstacleMsg& o) { o.radius_m = 1e30; },
      [](hal::ObstacleMsg& o) { o.stamp_s = kNaN; },
      [](hal::ObstacleMsg& o) {
        o.has_velocity = true;
        o.velocity_m_s(1) = kNaN;
      },
      [](hal::ObstacleMsg& o) {
        o.has_velocity = true;
        o.velocity_m_s(0) = 1e20;
      },
      [](hal::ObstacleMsg& o) {
        o.shape = hal::ObstacleShape::kBox;
        o.half_extents_m(2) = -1.0;
      },
      [](hal::ObstacleMsg& o) {
        o.shape = hal::ObstacleShape::kCapsule;
        o.segment_end_m(0) = kInf;
      },
      [](hal::ObstacleMsg& o) { o.shape = static_cast<hal::ObstacleShape>(7); },
  };
  for (const auto& c : corruptions) {
    tick([&](hal::JointStateMsg&, hal::ObstacleMsg& o, double&) { c(o); });
    EXPECT_TRUE(rep.faults & kObstacleInvalid);
    EXPECT_TRUE(rep.faults & kObstacleStale);
    EXPECT_TRUE(rep.constraint_applies);  // still constrained, with the worst case
    tick();
    EXPECT_EQ(rep.faults & (kObstacleInvalid | kObstacleStale), 0u);
  }
}

TEST_F(ControllerFaults, ObstacleDropoutOneTickUsesTheWorstCase) {
  tick([&](hal::JointStateMsg&, hal::ObstacleMsg& o, double&) { o.valid = false; });
  EXPECT_TRUE(rep.faults & kObstacleStale);
  EXPECT_FALSE(rep.faults & kObstacleTimeout);
  EXPECT_EQ(rep.mode, Mode::kTracking);
  EXPECT_TRUE(rep.constraint_applies);
  // The obstacle may have come closer by 1.6 m/s * 1 ms since the last measurement.
  EXPECT_NEAR(rep.d_m, rep.d_measured_m - cfg.max_obstacle_speed_m_s * kDt, 1e-12);
  // Repeating an old stamp is not a fresh measurement either.
  tick([&](hal::JointStateMsg&, hal::ObstacleMsg& o, double&) { o.stamp_s -= 2 * kDt; });
  EXPECT_TRUE(rep.faults & kObstacleStale);
  tick();
  EXPECT_FALSE(rep.faults & kObstacleStale);
}

TEST_F(ControllerFaults, LatencyShrinksTheDistanceAndRecedingIsNotCredited) {
  // A fresh measurement taken 50 ms ago: d shrinks by 1.6 m/s * 50 ms.
  // (Stamps older than the last accepted one are stale; after 50 ticks they are new again.)
  for (int k = 0; k < 60; ++k) {
    tick([&](hal::JointStateMsg&, hal::ObstacleMsg& o, double& now) { o.stamp_s = now - 0.05; });
  }
  EXPECT_FALSE(rep.faults & kObstacleStale);
  EXPECT_NEAR(rep.d_m, rep.d_measured_m - cfg.max_obstacle_speed_m_s * 0.05, 1e-9);
  tick();
  // An obstacle reported as moving away does not raise the allowed approach speed:
  // v (eq. 3) equals J_C qd alone; one moving closer adds its speed.
  tick([&](hal::JointStateMsg&, hal::ObstacleMsg& o, double&) {
    o.has_velocity = true;
    o.velocity_m_s = Vec3<double>(0.0, 1.0, 0.0);  // +y: away from the arm
  });
  const double v_away = rep.v_m_s;
  tick([&](hal::JointStateMsg&, hal::ObstacleMsg& o, double&) { o.has_velocity = false; });
  EXPECT_NEAR(v_away, rep.v_m_s, 0.01);  // one tick apart: same J_C qd within 1 cm/s
  tick([&](hal::JointStateMsg&, hal::ObstacleMsg& o, double&) {
    o.has_velocity = true;
    o.velocity_m_s = Vec3<double>(0.0, -1.0, 0.0);  // towards the arm
  });
  EXPECT_GT(rep.v_m_s, v_away + 0.5);
  // Implausible speed: invalid.
  tick([&](hal::JointStateMsg&, hal::ObstacleMsg& o, double&) {
    o.has_velocity = true;
    o.velocity_m_s = Vec3<double>(0.0, -6.0, 0.0);
  });
  EXPECT_TRUE(rep.faults & kObstacleInvalid);
}

TEST_F(ControllerFaults, ObstacleDropoutThousandTicksBrakes) {
  int braking = 0;
  double energy_at_timeout = -1.0, last_energy = 0.0;
  for (int k = 0; k < 1000; ++k) {
    tick([&](hal::JointStateMsg&, hal::ObstacleMsg& o, double&) { o.valid = false; });
    EXPECT_TRUE(rep.faults & kObstacleStale);
    if (rep.faults & kObstacleTimeout) {
      EXPECT_EQ(rep.mode, Mode::kDampedBraking);
      if (energy_at_timeout < 0.0) energy_at_timeout = rep.arm_kinetic_energy_J;
      EXPECT_LE(rep.arm_kinetic_energy_J, last_energy * (1 + 1e-6) + 1e-12);  // only removes
      ++braking;
    }
    last_energy = rep.arm_kinetic_energy_J;
  }
  EXPECT_GE(braking, 1000 - 101);  // after the 0.1 s timeout
  EXPECT_LE(braking, 1000 - 99);
  EXPECT_LT(last_energy, 1e-3 * energy_at_timeout + 1e-9);
  for (int k = 0; k < 3; ++k) tick();
  EXPECT_EQ(rep.faults & (kObstacleStale | kObstacleTimeout), 0u);
  EXPECT_EQ(rep.mode, Mode::kTracking);
}

TEST_F(ControllerFaults, ObstacleInsideTheRobot) {
  for (int k = 0; k < 20; ++k) {
    tick([&](hal::JointStateMsg&, hal::ObstacleMsg& o, double&) {
      o.position_m = ctrl.data().ee_pose.p;  // centred on the flange: degenerate too
      o.radius_m = 0.1;
    });
    EXPECT_TRUE(rep.faults & kObstacleInsideRobot);
    EXPECT_LT(rep.d_m, 0.0);
    EXPECT_TRUE(rep.constraint_applies);
  }
  // A box swallowing the end effector.
  tick([&](hal::JointStateMsg&, hal::ObstacleMsg& o, double&) {
    o.shape = hal::ObstacleShape::kBox;
    o.position_m = ctrl.data().ee_pose.p;
    o.half_extents_m = Vec3<double>(0.3, 0.3, 0.3);
  });
  EXPECT_TRUE(rep.faults & kObstacleInsideRobot);
}

TEST(ControllerConfigFaults, InvalidConfigIsRejectedAndTheStepStaysSafe) {
  Plant plant;
  Controller ctrl;
  const TrajectoryParams traj = squareCycle(plant.eePose());
  ControllerConfig bad;
  bad.dt_s = kNaN;
  EXPECT_NE(ctrl.configure(bad, traj), Status::kOk);
  bad = ControllerConfig{};
  bad.energy.d_max_m = 0.1;  // < d_safe
  EXPECT_NE(ctrl.configure(bad, traj), Status::kOk);
  bad = ControllerConfig{};
  bad.limits.tau_max_Nm(2) = -1.0;
  EXPECT_NE(ctrl.configure(bad, traj), Status::kOk);
  hal::TorqueCommandMsg cmd;
  StepReport rep;
  ctrl.step(plant.measure(), noObstacle(0.0), 0.0, cmd, rep);
  EXPECT_TRUE(rep.faults & kConfigInvalid);
  EXPECT_EQ(rep.mode, Mode::kNotConfigured);
  EXPECT_TRUE(cmd.tau_Nm.allFinite());
  EXPECT_TRUE(withinLimits(cmd.tau_Nm, ControllerConfig{}));
}

TEST(ControllerConfigFaults, NoObstacleEverMeasuredBrakesWhenTheConstraintIsOn) {
  Plant plant;
  Controller ctrl;
  ControllerConfig cfg;
  ASSERT_EQ(ctrl.configure(cfg, squareCycle(plant.eePose())), Status::kOk);
  hal::TorqueCommandMsg cmd;
  StepReport rep;
  ctrl.step(plant.measure(), noObstacle(0.0), 0.0, cmd, rep);
  EXPECT_TRUE(rep.faults & kObstacleTimeout);
  EXPECT_EQ(rep.mode, Mode::kDampedBraking);
  EXPECT_TRUE(withinLimits(cmd.tau_Nm, cfg));
}

TEST(FaultFlagNames, EveryBitHasADistinctName) {
  for (int i = 0; i < kNumFaultFlags; ++i) {
    EXPECT_STRNE(faultBitName(i), "unknown");
    for (int j = 0; j < i; ++j) EXPECT_STRNE(faultBitName(i), faultBitName(j));
  }
  char buf[128];
  faultsToString(kObstacleStale | kQpInfeasible, buf, sizeof buf);
  EXPECT_STREQ(buf, "obstacle_stale|qp_infeasible");
  faultsToString(0, buf, sizeof buf);
  EXPECT_STREQ(buf, "none");
  faultsToString(0xffffffffu, buf, 8);  // truncation, still terminated
  EXPECT_EQ(std::strlen(buf), 7u);
}

// The tick's work budget (docs/targets.md §4 "Tick certificate"): configure() sets it by
// energy variant; a tick that cannot pay for its solve says so and still commands a torque
// that satisfies every hard constraint (the best point) or brakes; the next tick with its
// budget back tracks again.
TEST_F(ControllerFaults, SpentTickBudgetIsFlaggedAndTheCommandStaysSafe) {
  EXPECT_EQ(ctrl.solverSettings().max_work, qp::kControllerTickWork);
  for (const int budget : {0, qp::price::kEvaluation + qp::price::kAssessment - 1}) {
    ctrl.solverSettings().max_work = budget;
    tick();
    EXPECT_TRUE(rep.faults & kTickBudgetExhausted) << budget;
    EXPECT_TRUE(rep.faults & kQpIterationLimit) << budget;
    EXPECT_LE(rep.solver_work, budget);
    EXPECT_TRUE(rep.mode == Mode::kTrackingBestPoint || rep.mode == Mode::kDampedBraking ||
                rep.mode == Mode::kRetreat)
        << toString(rep.mode);
    if (rep.mode == Mode::kTrackingBestPoint) {
      EXPECT_LE(rep.predicted_S_J, rep.E_lim_J + 1e-9);  // the energy row holds (eq. 14)
    }
  }
  ctrl.solverSettings().max_work = qp::kControllerTickWork;
  tick();
  EXPECT_EQ(rep.faults & kTickBudgetExhausted, 0u);
  EXPECT_EQ(rep.mode, Mode::kTracking);
  EXPECT_GT(rep.solver_work, 0);
  EXPECT_LE(rep.solver_work, qp::kControllerTickWork);
}

TEST(ControllerConfigFaults, TickBudgetFollowsTheEnergyVariant) {
  Plant plant;
  const TrajectoryParams traj = squareCycle(plant.eePose());
  for (const EnergyVariant v : {EnergyVariant::kNone, EnergyVariant::kSignedDirectional,
                                EnergyVariant::kPointKineticCone, EnergyVariant::kArmKineticCone}) {
    ControllerConfig cfg;
    cfg.energy.variant = v;
    Controller ctrl;
    ASSERT_EQ(ctrl.configure(cfg, traj), Status::kOk);
    const bool cone = v == EnergyVariant::kPointKineticCone || v == EnergyVariant::kArmKineticCone;
    EXPECT_EQ(ctrl.solverSettings().max_work,
              cone ? qp::kControllerConeTickWork : qp::kControllerTickWork)
        << toString(v);
  }
  // The whole-arm rows (signed row only) have their own, smaller budget.
  ControllerConfig cfg;
  cfg.whole_arm.enabled = true;
  Controller ctrl;
  ASSERT_EQ(ctrl.configure(cfg, traj), Status::kOk);
  EXPECT_EQ(ctrl.solverSettings().max_work, qp::kControllerWholeArmTickWork);
  EXPECT_LT(qp::kControllerWholeArmTickWork, qp::kControllerTickWork);
  // The classes with a retreat reserve leave the tracking solve a positive budget.
  EXPECT_EQ(qp::controllerRetreatReserveWork(false, false), 0);
  EXPECT_LT(qp::controllerRetreatReserveWork(true, false), qp::kControllerConeTickWork);
  EXPECT_LT(qp::controllerRetreatReserveWork(false, true), qp::kControllerWholeArmTickWork);
}
