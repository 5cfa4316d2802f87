// The application loop (firmware/include/lwr/app/application_loop.hpp) against a scripted
// fake backend: the lifecycle and its misuse, each HalStatus of each call mapped to its
// named flags, the latched word and clearFaults(), consecutive overruns -> safe stop
// (backend deactivated, nothing written), the command written every tick finite and within
// the torque limits, and the loop leaving the controller's output bit for bit unchanged.
// The expected flags are the mapping documented in app_faults.hpp, written out by hand.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>
#include <vector>

#include "controller_setup.hpp"
#include "lwr/app/app_faults.hpp"
#include "lwr/app/application_loop.hpp"

namespace {

namespace app = lwr::app;
namespace hal = lwr::hal;
namespace tgt = lwr::targets;
using lwr::Vec3;
using lwr::Vec7;
constexpr double kDt = 1e-3;

// A backend whose every call returns a scripted status. Reads always fill a VALID message,
// also when they report a failure, so the tests see what the loop hands to the step.
class ScriptedHardware final : public hal::RobotHardware {
 public:
  hal::HalStatus configure() override {
    ++configure_calls;
    if (configure_result == hal::HalStatus::kOk) state_ = hal::LifecycleState::kInactive;
    return configure_result;
  }
  hal::HalStatus activate() override {
    ++activate_calls;
    if (activate_result != hal::HalStatus::kOk) return activate_result;
    if (state_ != hal::LifecycleState::kInactive) return hal::HalStatus::kNotActive;
    state_ = hal::LifecycleState::kActive;
    return hal::HalStatus::kOk;
  }
  hal::HalStatus deactivate() override {
    ++deactivate_calls;
    if (deactivate_result == hal::HalStatus::kOk) state_ = hal::LifecycleState::kInactive;
    return deactivate_result;
  }
  hal::LifecycleState state() const override { return state_; }

  hal::HalStatus readJointState(hal::JointStateMsg& out) override {
    ++joint_reads;
    out = tgt::jointState(plant.q, plant.qd, t_s);
    return joint_result;
  }
  hal::HalStatus readObstacle(hal::ObstacleMsg& out) override {
    ++obstacle_reads;
    out = tgt::sphereObstacle(Vec3<double>(0.3, 0.6, 0.5), 0.1, t_s);
    return obstacle_result;
  }
  hal::HalStatus writeTorque(const hal::TorqueCommandMsg& cmd) override {
    ++write_calls;
    if (state_ != hal::LifecycleState::kActive) return hal::HalStatus::kNotActive;
    if (write_result != hal::HalStatus::kOk) return write_result;
    accepted.push_back(cmd);
    return hal::HalStatus::kOk;
  }

  hal::HalStatus configure_result = hal::HalStatus::kOk;
  hal::HalStatus activate_result = hal::HalStatus::kOk;
  hal::HalStatus deactivate_result = hal::HalStatus::kOk;
  hal::HalStatus joint_result = hal::HalStatus::kOk;
  hal::HalStatus obstacle_result = hal::HalStatus::kOk;
  hal::HalStatus write_result = hal::HalStatus::kOk;
  int configure_calls = 0, activate_calls = 0, deactivate_calls = 0;
  int joint_reads = 0, obstacle_reads = 0, write_calls = 0;
  std::vector<hal::TorqueCommandMsg> accepted;
  tgt::ModelPlant plant;
  double t_s = 0.0;

 private:
  hal::LifecycleState state_ = hal::LifecycleState::kUnconfigured;
};

class ApplicationLoopTest : public ::testing::Test {
 protected:
  ApplicationLoopTest() {
    cfg.energy = tgt::scenarioEnergy('C');
    hw.plant.q = tgt::homePosture();
    traj = tgt::rectangleCycle(hw.plant.eePose());
  }

  void start() {
    ASSERT_EQ(loop.configure(cfg, traj), app::AppStatus::kOk);
    ASSERT_EQ(loop.activate(), app::AppStatus::kOk);
  }

  // One tick at the fake's clock; an accepted command drives the plant for 1 ms.
  app::TickResult tick(std::uint32_t missed_deadlines = 0) {
    const std::size_t before = hw.accepted.size();
    const app::TickResult r = loop.tick(app::TickTiming{hw.t_s, missed_deadlines});
    if (hw.accepted.size() > before) (void)hw.plant.advance(hw.accepted.back().tau_Nm, kDt);
    hw.t_s += kDt;
    return r;
  }

  lwr::control::ControllerConfig cfg;
  lwr::control::TrajectoryParams traj;
  std::unique_ptr<lwr::control::Controller> ctrl = std::make_unique<lwr::control::Controller>();
  ScriptedHardware hw;
  app::ApplicationLoop loop{*ctrl, hw};
};

TEST_F(ApplicationLoopTest, LifecycleConfigureActivateRunDeactivate) {
  EXPECT_EQ(loop.state(), app::AppState::kUnconfigured);
  ASSERT_EQ(loop.configure(cfg, traj), app::AppStatus::kOk);
  EXPECT_EQ(loop.state(), app::AppState::kInactive);
  EXPECT_EQ(hw.state(), hal::LifecycleState::kInactive);
  EXPECT_TRUE(ctrl->configured());
  ASSERT_EQ(loop.activate(), app::AppStatus::kOk);
  EXPECT_EQ(loop.state(), app::AppState::kActive);
  EXPECT_EQ(hw.state(), hal::LifecycleState::kActive);
  for (int k = 0; k < 5; ++k) {
    const app::TickResult r = tick();
    EXPECT_EQ(r.faults, app::kAppFaultNone);
    EXPECT_EQ(r.latched, app::kAppFaultNone);
    EXPECT_TRUE(r.stepped);
    EXPECT_TRUE(r.written);
  }
  // Read once per tick, written once per tick.
  EXPECT_EQ(hw.joint_reads, 5);
  EXPECT_EQ(hw.obstacle_reads, 5);
  EXPECT_EQ(hw.write_calls, 5);
  ASSERT_EQ(loop.deactivate(), app::AppStatus::kOk);
  EXPECT_EQ(loop.state(), app::AppState::kInactive);
  EXPECT_EQ(hw.state(), hal::LifecycleState::kInactive);
  EXPECT_EQ(hw.deactivate_calls, 1);
}

TEST_F(ApplicationLoopTest, TickOutsideActiveTouchesNothingAndIsNamed) {
  app::TickResult r = tick();  // unconfigured
  EXPECT_EQ(r.faults, app::kAppNotActive);
  EXPECT_FALSE(r.stepped);
  EXPECT_FALSE(r.written);
  ASSERT_EQ(loop.configure(cfg, traj), app::AppStatus::kOk);
  r = tick();  // configured, not active
  EXPECT_EQ(r.faults, app::kAppNotActive);
  EXPECT_EQ(hw.joint_reads + hw.obstacle_reads + hw.write_calls, 0);
  EXPECT_EQ(loop.latchedFaults(), app::kAppNotActive);
}

TEST_F(ApplicationLoopTest, LifecycleMisuseIsRefused) {
  EXPECT_EQ(loop.activate(), app::AppStatus::kWrongState);    // before configure
  EXPECT_EQ(loop.deactivate(), app::AppStatus::kWrongState);  // never active
  start();
  EXPECT_EQ(loop.configure(cfg, traj), app::AppStatus::kWrongState);  // while active
  EXPECT_EQ(loop.activate(), app::AppStatus::kWrongState);            // twice
  EXPECT_EQ(loop.state(), app::AppState::kActive);
  ASSERT_EQ(loop.deactivate(), app::AppStatus::kOk);
  EXPECT_EQ(loop.deactivate(), app::AppStatus::kWrongState);  // twice
  // Re-configure from inactive: the backend is already configured, not configured again.
  EXPECT_EQ(loop.configure(cfg, traj), app::AppStatus::kOk);
  EXPECT_EQ(hw.configure_calls, 1);
}

TEST_F(ApplicationLoopTest, RejectedControllerConfigLeavesTheLoopUnconfigured) {
  lwr::control::ControllerConfig bad = cfg;
  bad.limits.tau_max_Nm(2) = -1.0;
  EXPECT_EQ(loop.configure(bad, traj), app::AppStatus::kControllerRejected);
  EXPECT_EQ(loop.state(), app::AppState::kUnconfigured);
  EXPECT_EQ(hw.configure_calls, 0);
  EXPECT_EQ(loop.activate(), app::AppStatus::kWrongState);
}

TEST_F(ApplicationLoopTest, BackendRefusalsAreReported) {
  hw.configure_result = hal::HalStatus::kHardwareFault;
  EXPECT_EQ(loop.configure(cfg, traj), app::AppStatus::kHardwareRefused);
  EXPECT_EQ(loop.state(), app::AppState::kUnconfigured);
  hw.configure_result = hal::HalStatus::kOk;
  ASSERT_EQ(loop.configure(cfg, traj), app::AppStatus::kOk);
  hw.activate_result = hal::HalStatus::kCommunicationError;
  EXPECT_EQ(loop.activate(), app::AppStatus::kHardwareRefused);
  EXPECT_EQ(loop.state(), app::AppState::kInactive);
  hw.activate_result = hal::HalStatus::kOk;
  ASSERT_EQ(loop.activate(), app::AppStatus::kOk);
  hw.deactivate_result = hal::HalStatus::kHardwareFault;
  EXPECT_EQ(loop.deactivate(), app::AppStatus::kHardwareRefused);
  EXPECT_EQ(loop.state(), app::AppState::kActive);
}

enum class Call { kJoint, kObstacle, kWrite };
struct StatusCase {
  Call call;
  hal::HalStatus status;
  std::uint32_t tick_flags;  // expected flags of the tick
  std::uint32_t latched;     // expected latched word after it
};

class HalStatusMapping : public ApplicationLoopTest,
                         public ::testing::WithParamInterface<StatusCase> {};

TEST_P(HalStatusMapping, EachStatusSetsItsNamedFlags) {
  const StatusCase c = GetParam();
  start();
  for (int k = 0; k < 3; ++k) ASSERT_EQ(tick().faults, app::kAppFaultNone);
  hal::HalStatus& scripted = c.call == Call::kJoint      ? hw.joint_result
                             : c.call == Call::kObstacle ? hw.obstacle_result
                                                         : hw.write_result;
  scripted = c.status;
  const std::size_t accepted = hw.accepted.size();
  const app::TickResult r = tick();
  EXPECT_EQ(r.faults, c.tick_flags);
  EXPECT_EQ(r.latched, c.latched);
  EXPECT_EQ(loop.latchedFaults(), c.latched);
  EXPECT_TRUE(r.stepped);  // the controller always runs: it chooses the safe command
  EXPECT_EQ(r.written, c.call != Call::kWrite);
  EXPECT_EQ(hw.accepted.size(), accepted + (c.call != Call::kWrite ? 1U : 0U));
  // A read that did not return kOk is never handed to the step as a valid sample.
  if (c.call == Call::kJoint) {
    EXPECT_FALSE(loop.jointState().valid);
    EXPECT_NE(loop.report().faults & lwr::control::kJointStateInvalid, 0U);
  }
  if (c.call == Call::kObstacle) {
    EXPECT_FALSE(loop.obstacle().valid);
    EXPECT_FALSE(loop.report().obstacle_fresh);
  }
  // Recovery: the next good tick has no flags; the latch remains.
  scripted = hal::HalStatus::kOk;
  const app::TickResult next = tick();
  EXPECT_EQ(next.faults, app::kAppFaultNone);
  EXPECT_EQ(next.latched, c.latched);
}

INSTANTIATE_TEST_SUITE_P(
    AllCallsAllStatuses, HalStatusMapping,
    ::testing::Values(StatusCase{Call::kJoint, hal::HalStatus::kNoData, app::kAppJointNoData, 0U},
                      StatusCase{Call::kJoint, hal::HalStatus::kNotActive,
                                 app::kAppJointReadFailed | app::kAppHalNotActive,
                                 app::kAppJointReadFailed | app::kAppHalNotActive},
                      StatusCase{Call::kJoint, hal::HalStatus::kCommunicationError,
                                 app::kAppJointReadFailed | app::kAppHalCommunicationError,
                                 app::kAppJointReadFailed | app::kAppHalCommunicationError},
                      StatusCase{Call::kJoint, hal::HalStatus::kHardwareFault,
                                 app::kAppJointReadFailed | app::kAppHalHardwareFault,
                                 app::kAppJointReadFailed | app::kAppHalHardwareFault},
                      StatusCase{Call::kObstacle, hal::HalStatus::kNoData, app::kAppObstacleNoData,
                                 0U},
                      StatusCase{Call::kObstacle, hal::HalStatus::kNotActive,
                                 app::kAppObstacleReadFailed | app::kAppHalNotActive,
                                 app::kAppObstacleReadFailed | app::kAppHalNotActive},
                      StatusCase{Call::kObstacle, hal::HalStatus::kCommunicationError,
                                 app::kAppObstacleReadFailed | app::kAppHalCommunicationError,
                                 app::kAppObstacleReadFailed | app::kAppHalCommunicationError},
                      StatusCase{Call::kObstacle, hal::HalStatus::kHardwareFault,
                                 app::kAppObstacleReadFailed | app::kAppHalHardwareFault,
                                 app::kAppObstacleReadFailed | app::kAppHalHardwareFault},
                      StatusCase{Call::kWrite, hal::HalStatus::kNoData, app::kAppWriteFailed,
                                 app::kAppWriteFailed},
                      StatusCase{Call::kWrite, hal::HalStatus::kNotActive,
                                 app::kAppWriteFailed | app::kAppHalNotActive,
                                 app::kAppWriteFailed | app::kAppHalNotActive},
                      StatusCase{Call::kWrite, hal::HalStatus::kCommunicationError,
                                 app::kAppWriteFailed | app::kAppHalCommunicationError,
                                 app::kAppWriteFailed | app::kAppHalCommunicationError},
                      StatusCase{Call::kWrite, hal::HalStatus::kHardwareFault,
                                 app::kAppWriteFailed | app::kAppHalHardwareFault,
                                 app::kAppWriteFailed | app::kAppHalHardwareFault}));

TEST(HalStatusFaults, AStatusOutsideTheEnumIsAFailureOfTheCall) {
  const auto corrupted = static_cast<hal::HalStatus>(200);
  EXPECT_EQ(app::halStatusFaults(corrupted, app::kAppWriteFailed, app::kAppWriteFailed),
            app::kAppWriteFailed | app::kAppHalHardwareFault);
  EXPECT_EQ(app::halStatusFaults(hal::HalStatus::kOk, app::kAppWriteFailed, app::kAppWriteFailed),
            app::kAppFaultNone);
}

TEST_F(ApplicationLoopTest, LatchedWordAccumulatesUntilCleared) {
  start();
  hw.joint_result = hal::HalStatus::kCommunicationError;
  (void)tick();
  hw.joint_result = hal::HalStatus::kOk;
  hw.write_result = hal::HalStatus::kHardwareFault;
  (void)tick();
  hw.write_result = hal::HalStatus::kOk;
  hw.obstacle_result = hal::HalStatus::kNoData;  // a notice: never latched
  const app::TickResult r = tick();
  EXPECT_EQ(r.faults, app::kAppObstacleNoData);
  const std::uint32_t expected = app::kAppJointReadFailed | app::kAppHalCommunicationError |
                                 app::kAppWriteFailed | app::kAppHalHardwareFault;
  EXPECT_EQ(r.latched, expected);
  hw.obstacle_result = hal::HalStatus::kOk;
  for (int k = 0; k < 10; ++k) EXPECT_EQ(tick().latched, expected);
  loop.clearFaults();
  EXPECT_EQ(loop.latchedFaults(), app::kAppFaultNone);
  EXPECT_EQ(loop.state(), app::AppState::kActive);  // clearing does not change an active loop
  EXPECT_EQ(tick().latched, app::kAppFaultNone);
}

TEST_F(ApplicationLoopTest, ConsecutiveOverrunsTriggerTheSafeStop) {
  start();  // default: 3 consecutive overrunning ticks
  EXPECT_EQ(tick(1).faults, app::kAppDeadlineOverrun);
  EXPECT_EQ(tick(2).faults, app::kAppDeadlineOverrun);
  EXPECT_EQ(loop.consecutiveOverruns(), 2U);
  EXPECT_EQ(tick(0).faults, app::kAppFaultNone);  // an on-time tick resets the count
  EXPECT_EQ(loop.consecutiveOverruns(), 0U);
  EXPECT_EQ(tick(1).faults, app::kAppDeadlineOverrun);
  EXPECT_EQ(tick(1).faults, app::kAppDeadlineOverrun);
  const int writes = hw.write_calls;
  const int reads = hw.joint_reads;
  const app::TickResult stop = tick(1);
  EXPECT_EQ(stop.faults, app::kAppDeadlineOverrun | app::kAppRepeatedOverruns);
  EXPECT_FALSE(stop.stepped);
  EXPECT_FALSE(stop.written);
  EXPECT_EQ(hw.write_calls, writes);  // nothing written in the stopping tick ...
  EXPECT_EQ(hw.joint_reads, reads);
  EXPECT_EQ(loop.state(), app::AppState::kSafeStopped);
  EXPECT_EQ(hw.state(), hal::LifecycleState::kInactive);  // ... the backend brakes / holds
  EXPECT_EQ(hw.deactivate_calls, 1);
  // ... nor after it, until the fault is cleared.
  const app::TickResult after = tick();
  EXPECT_EQ(after.faults, app::kAppNotActive);
  EXPECT_EQ(hw.write_calls, writes);
  EXPECT_EQ(loop.activate(), app::AppStatus::kSafeStopLatched);
  EXPECT_EQ(loop.deactivate(), app::AppStatus::kOk);  // the backend is already inactive
  EXPECT_EQ(hw.deactivate_calls, 1);
  EXPECT_EQ(loop.state(), app::AppState::kSafeStopped);
  loop.clearFaults();
  EXPECT_EQ(loop.state(), app::AppState::kInactive);
  ASSERT_EQ(loop.activate(), app::AppStatus::kOk);
  EXPECT_TRUE(tick().written);
}

TEST_F(ApplicationLoopTest, OverrunLimitIsConfigurableAndZeroNeverStops) {
  app::ApplicationLoopConfig once;
  once.overrun_safe_stop_count = 1;
  app::ApplicationLoop strict(*ctrl, hw, once);
  ASSERT_EQ(strict.configure(cfg, traj), app::AppStatus::kOk);
  ASSERT_EQ(strict.activate(), app::AppStatus::kOk);
  EXPECT_EQ(strict.tick(app::TickTiming{0.0, 1}).faults,
            app::kAppDeadlineOverrun | app::kAppRepeatedOverruns);
  EXPECT_EQ(strict.state(), app::AppState::kSafeStopped);

  app::ApplicationLoopConfig never;
  never.overrun_safe_stop_count = 0;
  ScriptedHardware hw2;
  hw2.plant.q = tgt::homePosture();
  app::ApplicationLoop lax(*ctrl, hw2, never);
  ASSERT_EQ(lax.configure(cfg, traj), app::AppStatus::kOk);
  ASSERT_EQ(lax.activate(), app::AppStatus::kOk);
  for (int k = 0; k < 50; ++k) {
    hw2.t_s = k * kDt;
    EXPECT_EQ(lax.tick(app::TickTiming{hw2.t_s, 3}).faults, app::kAppDeadlineOverrun);
  }
  EXPECT_EQ(lax.state(), app::AppState::kActive);
  EXPECT_EQ(lax.consecutiveOverruns(), 50U);
}

TEST_F(ApplicationLoopTest, FailedSafeStopIsNamed) {
  start();
  hw.deactivate_result = hal::HalStatus::kHardwareFault;
  (void)tick(1);
  (void)tick(1);
  const app::TickResult r = tick(1);
  EXPECT_EQ(r.faults,
            app::kAppDeadlineOverrun | app::kAppRepeatedOverruns | app::kAppSafeStopFailed);
  EXPECT_EQ(loop.state(), app::AppState::kSafeStopped);  // no torque is written either way
  EXPECT_FALSE(tick().written);
}

// Closed loop with reads failing now and then: every command the backend receives is finite
// and within the configured torque limits (checked here, independently of the loop's check).
TEST_F(ApplicationLoopTest, EveryWrittenCommandIsFiniteAndWithinLimits) {
  start();
  int expected_writes = 0;
  for (int k = 0; k < 1500; ++k) {
    hw.joint_result = (k % 37 == 36) ? hal::HalStatus::kCommunicationError : hal::HalStatus::kOk;
    hw.obstacle_result = (k % 11 == 10) ? hal::HalStatus::kNoData : hal::HalStatus::kOk;
    const app::TickResult r = tick();
    EXPECT_TRUE(r.written) << k;
    expected_writes += r.written ? 1 : 0;
  }
  ASSERT_EQ(hw.accepted.size(), static_cast<std::size_t>(expected_writes));
  for (const hal::TorqueCommandMsg& cmd : hw.accepted) {
    for (int i = 0; i < lwr::kDof; ++i) {
      ASSERT_TRUE(std::isfinite(cmd.tau_Nm(i)));
      ASSERT_LE(std::fabs(cmd.tau_Nm(i)), cfg.limits.tau_max_Nm(i));
    }
  }
  EXPECT_EQ(loop.latchedFaults(), app::kAppJointReadFailed | app::kAppHalCommunicationError);
}

TEST(CommandWithinLimits, RejectsNonFiniteAndBeyondTheLimit) {
  const Vec7<double> tau_max = Vec7<double>::Constant(10.0);
  hal::TorqueCommandMsg cmd;
  cmd.tau_Nm = Vec7<double>::Constant(10.0);  // exactly at the limit: allowed
  EXPECT_TRUE(app::commandWithinLimits(cmd, tau_max));
  cmd.tau_Nm(3) = -10.000001;
  EXPECT_FALSE(app::commandWithinLimits(cmd, tau_max));
  cmd.tau_Nm(3) = std::nan("");
  EXPECT_FALSE(app::commandWithinLimits(cmd, tau_max));
  cmd.tau_Nm(3) = INFINITY;
  EXPECT_FALSE(app::commandWithinLimits(cmd, tau_max));
}

// The loop hands the controller exactly what a direct call would get: two identical closed
// loops, one calling Controller::step directly, produce the same bits every tick.
TEST_F(ApplicationLoopTest, LoopLeavesTheControllerOutputBitForBit) {
  start();
  auto direct = std::make_unique<lwr::control::Controller>();
  ASSERT_TRUE(lwr::ok(direct->configure(cfg, traj)));
  tgt::ModelPlant plant;
  plant.q = tgt::homePosture();
  hal::TorqueCommandMsg cmd;
  auto report = std::make_unique<lwr::control::StepReport>();
  for (int k = 0; k < 1200; ++k) {
    const double t = hw.t_s;
    const hal::JointStateMsg js = tgt::jointState(plant.q, plant.qd, t);
    const hal::ObstacleMsg ob = tgt::sphereObstacle(Vec3<double>(0.3, 0.6, 0.5), 0.1, t);
    direct->step(js, ob, t, cmd, *report);
    ASSERT_TRUE(plant.advance(cmd.tau_Nm, kDt));
    ASSERT_TRUE(tick().written);
    const hal::TorqueCommandMsg& via_loop = hw.accepted.back();
    ASSERT_EQ(std::memcmp(via_loop.tau_Nm.data(), cmd.tau_Nm.data(), sizeof(double) * 7), 0) << k;
    ASSERT_EQ(via_loop.status_word, cmd.status_word) << k;
    ASSERT_EQ(via_loop.fault_flags, cmd.fault_flags) << k;
  }
}

TEST(AppFaultNames, EveryFlagHasItsOwnName) {
  for (int i = 0; i < app::kNumAppFaults; ++i) {
    const char* name = app::appFaultBitName(i);
    EXPECT_STRNE(name, "unknown") << i;
    for (int j = 0; j < i; ++j) EXPECT_STRNE(name, app::appFaultBitName(j)) << i << " " << j;
  }
  EXPECT_STREQ(app::appFaultBitName(app::kNumAppFaults), "unknown");
  EXPECT_STREQ(app::toString(app::kAppRepeatedOverruns), "repeated_overruns");
}

}  // namespace
