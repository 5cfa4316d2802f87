// The closed-loop driver (lwr/sim/closed_loop.hpp): observers called every tick around the
// plant step; through the application loop, failed HAL calls reported as named AppFaults and
// handed on as invalid messages, kNoData only a notice, a gated (missed) step holding the
// last command and reported as an overrun, repeated overruns a safe stop.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <utility>
#include <vector>

#include "lwr/sim/closed_loop.hpp"
#include "lwr/sim/controller_adapter.hpp"

namespace lwr::sim {
namespace {

constexpr double kDt_s = 0.001;

// Scenario C's plant, backend and controller, ready to run.
struct Rig {
  UrdfChain chain;
  LoadedScenario ls = loadFullScenario(LWR_SCENARIO_DIR "/C.toml");
  std::unique_ptr<OdeWorld> world;
  std::unique_ptr<SimRobotHardware> plant;
  control::Controller controller;

  Rig() {
    std::string err;
    EXPECT_TRUE(loadUrdfChain(LWR_URDF_PATH, chain, err)) << err;
    WorldConfig wc = ls.scenario.world;
    wc.geometry = armGeometryFor(ls.setup.config, chain, ls.link_radius_m);
    world = std::make_unique<OdeWorld>(chain, wc);
    world->setState(ls.scenario.q0, ls.scenario.qd0);
    Vec7d tau_max;
    for (int i = 0; i < 7; ++i) tau_max[i] = chain.joints[static_cast<std::size_t>(i)].effort_Nm;
    plant = std::make_unique<SimRobotHardware>(*world, ls.scenario.sensed_obstacle,
                                               ls.scenario.sensor, tau_max);
  }
};

struct Seen {
  long k = 0;
  double t_s = 0.0, plant_time_before_s = 0.0, plant_time_after_s = 0.0;
  bool stepped = false, joint_valid = false;
  std::uint32_t app_faults = 0, controller_faults = 0;
  Vec7d tau_Nm = Vec7d::Zero();
};

class Recorder final : public TickObserver {
 public:
  explicit Recorder(const OdeWorld& w) : world_(w) {}
  void beforeAdvance(const TickView& tick) override {
    Seen s;
    s.k = tick.k;
    s.t_s = tick.t_s;
    s.plant_time_before_s = world_.time();
    s.stepped = tick.stepped;
    s.joint_valid = tick.joint_state.valid;
    s.app_faults = tick.app_faults;
    s.controller_faults = tick.report.faults;
    s.tau_Nm = tick.command.tau_Nm;
    seen.push_back(s);
  }
  void afterAdvance(const TickView& tick) override {
    ASSERT_FALSE(seen.empty());
    EXPECT_EQ(seen.back().k, tick.k);
    seen.back().plant_time_after_s = world_.time();
  }
  std::vector<Seen> seen;

 private:
  const OdeWorld& world_;
};

// The plant backend with chosen calls failing at chosen ticks (counted by joint reads).
class FailingHardware final : public hal::RobotHardware {
 public:
  explicit FailingHardware(SimRobotHardware& inner) : inner_(inner) {}
  hal::HalStatus configure() override { return inner_.configure(); }
  hal::HalStatus activate() override { return inner_.activate(); }
  hal::HalStatus deactivate() override { return inner_.deactivate(); }
  hal::LifecycleState state() const override { return inner_.state(); }
  hal::HalStatus readJointState(hal::JointStateMsg& out) override {
    ++tick_;
    const hal::HalStatus s = inner_.readJointState(out);
    return tick_ == fail_joint_read_at ? hal::HalStatus::kCommunicationError : s;
  }
  hal::HalStatus readObstacle(hal::ObstacleMsg& out) override {
    const hal::HalStatus s = inner_.readObstacle(out);
    if (tick_ == no_obstacle_data_at) return hal::HalStatus::kNoData;
    return tick_ == fail_obstacle_read_at ? hal::HalStatus::kHardwareFault : s;
  }
  hal::HalStatus writeTorque(const hal::TorqueCommandMsg& cmd) override {
    const hal::HalStatus s = inner_.writeTorque(cmd);
    return tick_ == fail_write_at ? hal::HalStatus::kHardwareFault : s;
  }
  long fail_joint_read_at = -1, fail_obstacle_read_at = -1, fail_write_at = -1;
  long no_obstacle_data_at = -1;

 private:
  SimRobotHardware& inner_;
  long tick_ = -1;
};

class SkipTicks final : public StepGate {
 public:
  explicit SkipTicks(std::vector<long> ticks) : ticks_(std::move(ticks)) {}
  bool skipControllerStep(double t_s) override {
    const long k = std::lround(t_s / kDt_s);
    return std::find(ticks_.begin(), ticks_.end(), k) != ticks_.end();
  }

 private:
  std::vector<long> ticks_;
};

ClosedLoopResult runRig(Rig& rig, hal::RobotHardware& hw, StepGate* gate, long n_ticks,
                        Recorder& rec) {
  ClosedLoop loop(rig.controller, hw, *rig.plant, gate);
  EXPECT_EQ(loop.start(rig.ls.setup.config, rig.ls.setup.trajectory), app::AppStatus::kOk);
  return loop.run(n_ticks, kDt_s, {&rec});
}

TEST(ClosedLoop, ObserversSeeEveryTickAroundThePlantStep) {
  Rig rig;
  Recorder rec(*rig.world);
  const ClosedLoopResult r = runRig(rig, *rig.plant, nullptr, 20, rec);
  EXPECT_EQ(r.ticks, 20);
  EXPECT_EQ(r.skipped_ticks, 0);
  EXPECT_EQ(r.fault_ticks, 0);
  EXPECT_EQ(r.final_state, app::AppState::kActive);
  ASSERT_EQ(rec.seen.size(), 20u);
  for (long k = 0; k < 20; ++k) {
    const Seen& s = rec.seen[static_cast<std::size_t>(k)];
    EXPECT_EQ(s.k, k);
    EXPECT_DOUBLE_EQ(s.t_s, static_cast<double>(k) * kDt_s);
    EXPECT_NEAR(s.plant_time_before_s, static_cast<double>(k) * kDt_s, 1e-12);
    EXPECT_NEAR(s.plant_time_after_s, static_cast<double>(k + 1) * kDt_s, 1e-12);
    EXPECT_TRUE(s.stepped);
    EXPECT_EQ(s.app_faults & ~app::kAppNoticeMask, app::kAppFaultNone);
  }
}

TEST(ClosedLoop, FailedHalCallsAreNamedFaultsAndReachTheControllerAsInvalid) {
  Rig rig;
  FailingHardware hw(*rig.plant);
  hw.fail_joint_read_at = 3;
  hw.fail_obstacle_read_at = 6;
  hw.fail_write_at = 8;
  hw.no_obstacle_data_at = 10;
  Recorder rec(*rig.world);
  const ClosedLoopResult r = runRig(rig, hw, nullptr, 12, rec);
  ASSERT_EQ(rec.seen.size(), 12u);
  EXPECT_EQ(rec.seen[3].app_faults, app::kAppJointReadFailed | app::kAppHalCommunicationError);
  EXPECT_FALSE(rec.seen[3].joint_valid);
  EXPECT_NE(rec.seen[3].controller_faults & control::kJointStateInvalid, 0u);
  EXPECT_EQ(rec.seen[6].app_faults, app::kAppObstacleReadFailed | app::kAppHalHardwareFault);
  EXPECT_EQ(rec.seen[8].app_faults, app::kAppWriteFailed | app::kAppHalHardwareFault);
  EXPECT_EQ(rec.seen[10].app_faults, app::kAppObstacleNoData);  // a notice, not a fault
  EXPECT_EQ(r.fault_ticks, 3);
  EXPECT_EQ(r.faults, app::kAppJointReadFailed | app::kAppHalCommunicationError |
                          app::kAppObstacleReadFailed | app::kAppHalHardwareFault |
                          app::kAppWriteFailed);
  for (long k : {0L, 1L, 2L, 4L, 5L, 7L, 9L, 11L}) {
    EXPECT_EQ(rec.seen[static_cast<std::size_t>(k)].app_faults, app::kAppFaultNone) << k;
    EXPECT_TRUE(rec.seen[static_cast<std::size_t>(k)].joint_valid) << k;
  }
}

TEST(ClosedLoop, AMissedStepHoldsTheLastCommandAndIsAnOverrun) {
  Rig rig;
  SkipTicks gate({4, 5});
  Recorder rec(*rig.world);
  const ClosedLoopResult r = runRig(rig, *rig.plant, &gate, 8, rec);
  EXPECT_EQ(r.skipped_ticks, 2);
  ASSERT_EQ(rec.seen.size(), 8u);
  EXPECT_TRUE(rec.seen[3].stepped);
  EXPECT_FALSE(rec.seen[4].stepped);
  EXPECT_FALSE(rec.seen[5].stepped);
  EXPECT_TRUE(rec.seen[6].stepped);
  EXPECT_EQ(rec.seen[4].tau_Nm, rec.seen[3].tau_Nm);
  EXPECT_EQ(rec.seen[5].tau_Nm, rec.seen[3].tau_Nm);
  EXPECT_EQ(rec.seen[6].app_faults, app::kAppDeadlineOverrun);
  EXPECT_EQ(rec.seen[7].app_faults, app::kAppFaultNone);
  EXPECT_EQ(r.final_state, app::AppState::kActive);
}

TEST(ClosedLoop, RepeatedOverrunsSafeStopThePlantBackend) {
  Rig rig;
  SkipTicks gate({1, 3, 5});  // ticks 2, 4, 6 each entered after a missed deadline
  Recorder rec(*rig.world);
  const ClosedLoopResult r = runRig(rig, *rig.plant, &gate, 10, rec);
  ASSERT_EQ(rec.seen.size(), 10u);
  EXPECT_EQ(rec.seen[4].app_faults, app::kAppDeadlineOverrun);
  EXPECT_NE(rec.seen[6].app_faults & app::kAppRepeatedOverruns, 0u);
  EXPECT_FALSE(rec.seen[6].stepped);
  EXPECT_EQ(r.final_state, app::AppState::kSafeStopped);
  EXPECT_EQ(rig.plant->state(), hal::LifecycleState::kInactive);  // brake / hold
  EXPECT_EQ(rig.plant->appliedTorque(), Vec7d::Zero());           // no torque after the stop
}

}  // namespace
}  // namespace lwr::sim
