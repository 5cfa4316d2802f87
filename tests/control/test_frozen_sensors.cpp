// Frozen sensors (frozen_sensor.hpp, docs/controller.md "Frozen sensors"): readings whose
// values stop changing while their stamps advance. Joint state: at rest (exact and
// quantised readings) no alarm; in motion flagged within threshold / speed + detect_s, then
// hold-last-valid braking and the joint-state timeout; missed ticks (stamp jumps) no alarm.
// Obstacle: a repeated position while its reported velocity says it moves is stale from
// the last changing message at once (d shrinks, then the timeout brakes) and flagged after
// detect_s; a still obstacle and a slow sensor re-stamping its held frame do not alarm.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>

#include "controller_fixture.hpp"
#include "lwr/control/braking.hpp"

using namespace lwr;
using namespace lwr::control;
using namespace lwr::control::test;

namespace {

constexpr double kDt = 1e-3;

class FrozenSensors : public ::testing::Test {
 protected:
  // dwell_s: rest at each way-point (the at-rest tests dwell at the start pose).
  void configure(double dwell_s = 0.3) {
    cfg.energy.variant = EnergyVariant::kSignedDirectional;
    cfg.joint_freeze.enabled = true;
    cfg.obstacle_freeze.enabled = true;
    const Pose<double> p0 = plant.eePose();
    traj = squareCycle(p0, 1.5, dwell_s);
    obstacle_at = p0.p + Vec3<double>(0.0, 0.45, 0.0);
    ASSERT_EQ(ctrl.configure(cfg, traj), Status::kOk);
  }

  // The measurement the controller gets this tick (quantised when counts > 0, qd then
  // by the difference of quantised q, as the campaign's encoder family).
  hal::JointStateMsg measure() {
    hal::JointStateMsg m = plant.measure();
    if (counts_per_rev > 0) {
      const double res = 2.0 * M_PI / static_cast<double>(counts_per_rev);
      for (int i = 0; i < kDof; ++i) m.q_rad(i) = res * std::floor(m.q_rad(i) / res + 0.5);
      m.qd_rad_s = have_prev_q ? Vec7<double>((m.q_rad - prev_q) / kDt) : Vec7<double>::Zero();
      prev_q = m.q_rad;
      have_prev_q = true;
    }
    return m;
  }

  hal::ObstacleMsg obstacle() const {
    hal::ObstacleMsg o = sphereObstacle(obstacle_at, 0.05, plant.t_s);
    o.has_velocity = true;
    o.velocity_m_s = obstacle_v;
    return o;
  }

  // One closed-loop tick; `edit` may change the messages (freeze them) before the step.
  void tick(const std::function<void(hal::JointStateMsg&, hal::ObstacleMsg&)>& edit = nullptr) {
    hal::JointStateMsg js = measure();
    hal::ObstacleMsg ob = obstacle();
    if (edit) edit(js, ob);
    ctrl.step(js, ob, plant.t_s, cmd, rep);
    ASSERT_TRUE(withinLimits(cmd.tau_Nm, cfg));
    plant.step(cmd.tau_Nm, kDt);
    obstacle_at += kDt * obstacle_v;
  }

  // The plant advances under the last command without a controller step (a missed tick:
  // the drive holds the command).
  void missTick() {
    (void)measure();
    plant.step(cmd.tau_Nm, kDt);
    obstacle_at += kDt * obstacle_v;
  }

  Plant plant;
  Controller ctrl;
  ControllerConfig cfg;
  TrajectoryParams traj;
  Vec3<double> obstacle_at = Vec3<double>::Zero();
  Vec3<double> obstacle_v = Vec3<double>::Zero();
  long counts_per_rev = 0;
  Vec7<double> prev_q = Vec7<double>::Zero();
  bool have_prev_q = false;
  hal::TorqueCommandMsg cmd;
  StepReport rep;
};

// Stated (docs/controller.md "Frozen sensors"): a freeze with a joint at speed v is flagged
// within threshold / v + detect_s + 2 dt (the first sample past the threshold, and the
// sample at which detect_s has passed).
double statedDetectionTime(const ControllerConfig& c, double speed_rad_s) {
  return c.joint_freeze.threshold_rad / speed_rad_s + c.joint_freeze.detect_s + 2.0 * kDt;
}

// Freeze the joint reading at `held` (values), stamps advancing.
auto holdJoints(const hal::JointStateMsg& held) {
  return [held](hal::JointStateMsg& js, hal::ObstacleMsg&) {
    const double stamp = js.stamp_s;
    js = held;
    js.stamp_s = stamp;
  };
}

}  // namespace

TEST_F(FrozenSensors, DefaultsAreOffAndValid) {
  const ControllerConfig defaults;
  EXPECT_FALSE(defaults.joint_freeze.enabled);
  EXPECT_FALSE(defaults.obstacle_freeze.enabled);
  EXPECT_TRUE(valid(defaults.joint_freeze));
  EXPECT_TRUE(valid(defaults.obstacle_freeze));
  ControllerConfig bad;
  bad.joint_freeze.threshold_rad = 0.0;
  EXPECT_FALSE(valid(bad));
  bad = ControllerConfig{};
  bad.obstacle_freeze.detect_s = -1.0;
  EXPECT_FALSE(valid(bad));
}

TEST_F(FrozenSensors, JointReadingFrozenAtRestDoesNotAlarm) {
  configure(3.0);  // rest at the start pose for 3 s
  for (int k = 0; k < 100; ++k) tick();
  ASSERT_EQ(rep.mode, Mode::kTracking);
  const hal::JointStateMsg held = measure();
  for (int k = 0; k < 2000; ++k) {
    tick(holdJoints(held));
    ASSERT_EQ(rep.faults & kJointStateFrozen, 0u) << "tick " << k;
    ASSERT_EQ(rep.mode, Mode::kTracking);
  }
}

TEST_F(FrozenSensors, QuantisedEncoderAtRestAndInMotionDoesNotAlarm) {
  // 2^14 counts/rev with qd by difference: at rest the reading repeats exactly for long
  // stretches, in slow motion for several ticks between counts.
  counts_per_rev = 1L << 14;
  configure(1.0);
  for (int k = 0; k < 4000; ++k) {
    tick();
    ASSERT_EQ(rep.faults & kJointStateFrozen, 0u) << "t = " << plant.t_s;
  }
}

TEST_F(FrozenSensors, JointReadingFrozenInMotionIsFlaggedWithinTheStatedTime) {
  configure();
  int k = 0;
  for (; k < 1500; ++k) {  // halfway through the first move (0.8 s .. 2.3 s)
    tick();
    ASSERT_EQ(rep.faults & kJointStateFrozen, 0u);
  }
  const hal::JointStateMsg held = measure();
  const double speed = held.qd_rad_s.cwiseAbs().maxCoeff();
  ASSERT_GT(speed, 0.05);
  const double bound_s = statedDetectionTime(cfg, speed);
  const double t_freeze = plant.t_s;
  double t_flag = -1.0;
  for (int j = 0; j < 300 && t_flag < 0.0; ++j) {
    tick(holdJoints(held));
    if (rep.faults & kJointStateFrozen) t_flag = rep.t_s;
  }
  ASSERT_GT(t_flag, 0.0) << "never flagged";
  EXPECT_LE(t_flag - t_freeze, bound_s + 1e-9) << "speed " << speed;
  EXPECT_GE(t_flag - t_freeze, cfg.joint_freeze.detect_s - 1e-9);
  // The stale-data behaviour: hold-last-valid braking at the last valid (= held) reading,
  // computed here from the model at that reading.
  EXPECT_EQ(rep.mode, Mode::kHoldLastValid);
  Data<double> d;
  ASSERT_EQ(updateModel(plant.model, d, held.q_rad, held.qd_rad_s), Status::kOk);
  const Vec7<double> brake =
      dampedBrakingTorque(d.g, d.M, held.qd_rad_s, cfg.limits.tau_max_Nm, cfg.brake_damping_1_s);
  EXPECT_LT((cmd.tau_Nm - brake).cwiseAbs().maxCoeff(), 1e-9);
  // Still frozen: after joint_state_timeout_s gravity only, with the timeout flag.
  for (int j = 0; j < 20; ++j) {
    tick(holdJoints(held));
    EXPECT_TRUE(rep.faults & kJointStateFrozen);
  }
  EXPECT_TRUE(rep.faults & kJointStateTimeout);
  EXPECT_LT((cmd.tau_Nm - d.g).cwiseAbs().maxCoeff(), 1e-9);
  // The sensor comes back: the first changed reading clears the flags.
  tick();
  EXPECT_EQ(rep.faults & (kJointStateFrozen | kJointStateTimeout), 0u);
  EXPECT_NE(rep.mode, Mode::kHoldLastValid);
}

// Dead reckoning (dead_reckoning.hpp, docs/controller.md "Joint state lost"): a reading
// frozen for 1 s in motion. Without it, hold-last-valid brakes for joint_state_timeout_s and
// then holds gravity at the frozen pose while the arm moves on with its kinetic energy; with
// it the damped braking acts on the model's prediction and brings the (model) plant to rest.
// Both flag the freeze; the plant's kinetic energy after the second decides.
TEST_F(FrozenSensors, DeadReckoningBrakesAnArmFrozenInMotion) {
  auto kinetic = [](Plant& p) {
    Data<double> d;
    EXPECT_EQ(updateModel(p.model, d, p.q, p.qd), Status::kOk);
    return 0.5 * p.qd.dot(d.M * p.qd);
  };
  double energy_at_freeze[2] = {0.0, 0.0}, energy_after[2] = {0.0, 0.0};
  for (int on = 0; on <= 1; ++on) {
    plant = Plant{};
    ctrl = Controller{};
    cfg = ControllerConfig{};
    cfg.joint_dead_reckoning.enabled = on == 1;
    configure();
    for (int k = 0; k < 1500; ++k) tick();
    const hal::JointStateMsg held = measure();
    energy_at_freeze[on] = kinetic(plant);
    bool flagged = false;
    for (int j = 0; j < 1000; ++j) {
      tick(holdJoints(held));
      flagged = flagged || (rep.faults & kJointStateFrozen) != 0u;
    }
    EXPECT_TRUE(flagged);
    EXPECT_EQ(rep.mode, Mode::kHoldLastValid);
    energy_after[on] = kinetic(plant);
  }
  EXPECT_EQ(energy_at_freeze[0], energy_at_freeze[1]);  // the same run up to the freeze
  ASSERT_GT(energy_at_freeze[1], 0.05);
  std::printf(
      "kinetic energy: at the freeze %.4g J; 1 s later %.4g J (hold) / %.4g J (dead "
      "reckoning)\n",
      energy_at_freeze[0], energy_after[0], energy_after[1]);
  EXPECT_LT(energy_after[1], 1e-3 * energy_at_freeze[1]);
  EXPECT_GT(energy_after[0], 0.1 * energy_at_freeze[0]);  // what it replaces
}

TEST_F(FrozenSensors, FrozenDuringADelayUsesTheActingTorque) {
  // With a command delay the prediction takes the torque that acts, not the one written.
  cfg.command_timing.delay_ticks = 2;
  configure();
  for (int k = 0; k < 1500; ++k) {
    tick();
    ASSERT_EQ(rep.faults & kJointStateFrozen, 0u);
  }
  const hal::JointStateMsg held = measure();
  const double speed = held.qd_rad_s.cwiseAbs().maxCoeff();
  const double t_freeze = plant.t_s;
  double t_flag = -1.0;
  for (int j = 0; j < 300 && t_flag < 0.0; ++j) {
    tick(holdJoints(held));
    if (rep.faults & kJointStateFrozen) t_flag = rep.t_s;
  }
  ASSERT_GT(t_flag, 0.0) << "never flagged";
  EXPECT_LE(t_flag - t_freeze, statedDetectionTime(cfg, speed) + 1e-9) << "speed " << speed;
}

TEST_F(FrozenSensors, MissedTicksDoNotAlarm) {
  // Stamp jumps of 2..6 ticks (1..5 missed controller steps, the drive holding the
  // command) every 50 ms over two moves and the dwells between them, exact and quantised.
  for (long counts : {0L, 1L << 14}) {
    SCOPED_TRACE(counts);
    plant = Plant{};
    counts_per_rev = counts;
    have_prev_q = false;
    configure();
    int miss = 1;
    for (int k = 0; k < 4000; ++k) {
      if (k % 50 == 49) {
        for (int j = 0; j < miss; ++j) missTick();
        miss = miss % 5 + 1;
      }
      tick();
      ASSERT_EQ(rep.faults & kJointStateFrozen, 0u) << "t = " << plant.t_s;
    }
  }
}

TEST_F(FrozenSensors, ObstacleFrozenWhileItMovesIsStaleFromTheLastChange) {
  configure();
  obstacle_v = Vec3<double>(0.3, 0.0, 0.0);  // across the arm's workspace, not towards it
  for (int k = 0; k < 1000; ++k) {
    tick();
    ASSERT_EQ(rep.faults & kObstacleFrozen, 0u);
  }
  ASSERT_TRUE(rep.constraint_applies);
  const hal::ObstacleMsg held = obstacle();  // the last changing message: this tick's
  const double t_change = plant.t_s;
  auto hold = [&held](hal::JointStateMsg&, hal::ObstacleMsg& o) {
    const double stamp = o.stamp_s;
    o = held;
    o.stamp_s = stamp;
  };
  tick(hold);  // the last changing message itself: fresh
  ASSERT_TRUE(rep.obstacle_fresh);
  double t_flag = -1.0;
  for (int j = 0; j < 200 && t_flag < 0.0; ++j) {
    tick(hold);
    if (rep.faults & kObstacleFrozen) {
      t_flag = rep.t_s;
      break;
    }
    // Before the flag: a repeated position that says it moves is no new measurement, stale
    // from the last change (the person may have walked on at the worst-case speed).
    EXPECT_FALSE(rep.obstacle_fresh);
    EXPECT_TRUE(rep.faults & kObstacleStale);
    EXPECT_NEAR(rep.obstacle_age_s, rep.t_s - t_change, 1e-9);
  }
  ASSERT_GT(t_flag, 0.0);
  // Flagged once detect_s of stamps have passed since the last changing message.
  EXPECT_NEAR(t_flag - t_change, cfg.obstacle_freeze.detect_s, 1.5 * kDt);
  EXPECT_FALSE(rep.obstacle_fresh);
  EXPECT_TRUE(rep.faults & kObstacleStale);
  // Its age counts from the last changing message, and d shrinks at the worst-case speed.
  EXPECT_NEAR(rep.obstacle_age_s, rep.t_s - t_change, 1e-9);
  EXPECT_NEAR(rep.d_m, rep.d_measured_m - cfg.max_obstacle_speed_m_s * rep.obstacle_age_s, 1e-9);
  // Past obstacle_timeout_s since then: damped braking.
  while (rep.t_s - t_change <= cfg.obstacle_timeout_s + kDt) {
    tick(hold);
    EXPECT_TRUE(rep.faults & kObstacleFrozen);
  }
  EXPECT_TRUE(rep.faults & kObstacleTimeout);
  EXPECT_EQ(rep.mode, Mode::kDampedBraking);
  // The sensor comes back: fresh again.
  tick();
  EXPECT_EQ(rep.faults & (kObstacleFrozen | kObstacleStale | kObstacleTimeout), 0u);
  EXPECT_TRUE(rep.obstacle_fresh);
}

TEST_F(FrozenSensors, StillObstacleAndSlowSensorDoNotAlarm) {
  configure();
  // A still obstacle (velocity 0, or none reported) repeats its position exactly: it cannot
  // be told from a frozen sensor, and must not alarm.
  for (int k = 0; k < 2000; ++k) {
    tick([](hal::JointStateMsg&, hal::ObstacleMsg& o) {
      if ((std::lround(o.stamp_s * 1e3) / 500) % 2 == 1) o.has_velocity = false;
    });
    ASSERT_EQ(rep.faults & kObstacleFrozen, 0u);
    ASSERT_TRUE(rep.obstacle_fresh);
  }
  // A moving obstacle seen by a 30 Hz sensor whose driver re-stamps the held frame every
  // tick (33 ms < detect_s): no alarm; the held frames are old data (stale, aged from
  // their frame), each new frame is fresh.
  obstacle_v = Vec3<double>(0.3, 0.0, 0.0);
  tick();
  tick();  // moving
  hal::ObstacleMsg frame = obstacle();
  for (int k = 0; k < 1000; ++k) {
    tick([&](hal::JointStateMsg&, hal::ObstacleMsg& o) {
      if (k % 33 == 0) frame = o;
      const double stamp = o.stamp_s;
      o = frame;
      o.stamp_s = stamp;
    });
    ASSERT_EQ(rep.faults & kObstacleFrozen, 0u) << k;
    ASSERT_EQ(rep.obstacle_fresh, k % 33 == 0) << k;
    ASSERT_NEAR(rep.obstacle_age_s, (k % 33) * kDt, 1e-9) << k;
  }
}
