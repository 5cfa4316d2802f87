// The closed-loop driver (lwr/sim/closed_loop.hpp): observers called every tick around the
// plant step, failed HAL calls reported as faults and handed on as invalid messages,
// kNoData not a fault, a gated step holding the last command.
#include <gtest/gtest.h>

#include <memory>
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
    for (int i = 0; i < 7; ++i) tau_max[i] = chain.joints[i].effort_Nm;
    plant = std::make_unique<SimRobotHardware>(*world, ls.scenario.sensed_obstacle,
                                               ls.scenario.sensor, tau_max);
    EXPECT_TRUE(activateHardware(*plant));
    EXPECT_TRUE(ok(controller.configure(ls.setup.config, ls.setup.trajectory)));
  }
};

struct Seen {
  long k = 0;
  double t_s = 0.0, plant_time_before_s = 0.0, plant_time_after_s = 0.0;
  bool stepped = false, joint_valid = false;
  std::uint32_t hal_faults = 0, controller_faults = 0;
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
    s.hal_faults = tick.hal_faults;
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
  bool skipControllerStep(double t_s) override {
    const long k = std::lround(t_s / kDt_s);
    return k == 4 || k == 5;
  }
};

TEST(ClosedLoop, ObserversSeeEveryTickAroundThePlantStep) {
  Rig rig;
  Recorder rec(*rig.world);
  const ClosedLoopResult r =
      runClosedLoop({*rig.plant, *rig.plant, rig.controller}, 20, kDt_s, {&rec});
  EXPECT_EQ(r.ticks, 20);
  EXPECT_EQ(r.skipped_ticks, 0);
  EXPECT_EQ(r.hal_fault_ticks, 0);
  ASSERT_EQ(rec.seen.size(), 20u);
  for (long k = 0; k < 20; ++k) {
    const Seen& s = rec.seen[static_cast<std::size_t>(k)];
    EXPECT_EQ(s.k, k);
    EXPECT_DOUBLE_EQ(s.t_s, static_cast<double>(k) * kDt_s);
    EXPECT_NEAR(s.plant_time_before_s, static_cast<double>(k) * kDt_s, 1e-12);
    EXPECT_NEAR(s.plant_time_after_s, static_cast<double>(k + 1) * kDt_s, 1e-12);
    EXPECT_TRUE(s.stepped);
    EXPECT_EQ(s.hal_faults, kHalFaultNone);
  }
}

TEST(ClosedLoop, FailedHalCallsAreReportedAndReachTheControllerAsInvalid) {
  Rig rig;
  FailingHardware hw(*rig.plant);
  hw.fail_joint_read_at = 3;
  hw.fail_obstacle_read_at = 6;
  hw.fail_write_at = 8;
  hw.no_obstacle_data_at = 10;
  Recorder rec(*rig.world);
  const ClosedLoopResult r = runClosedLoop({hw, *rig.plant, rig.controller}, 12, kDt_s, {&rec});
  ASSERT_EQ(rec.seen.size(), 12u);
  EXPECT_EQ(rec.seen[3].hal_faults, kHalFaultJointRead);
  EXPECT_FALSE(rec.seen[3].joint_valid);
  EXPECT_NE(rec.seen[3].controller_faults & control::kJointStateInvalid, 0u);
  EXPECT_EQ(rec.seen[6].hal_faults, kHalFaultObstacleRead);
  EXPECT_EQ(rec.seen[8].hal_faults, kHalFaultTorqueWrite);
  EXPECT_EQ(rec.seen[10].hal_faults, kHalFaultNone);  // kNoData: nothing new, not a fault
  EXPECT_EQ(r.hal_fault_ticks, 3);
  EXPECT_EQ(r.hal_faults, kHalFaultJointRead | kHalFaultObstacleRead | kHalFaultTorqueWrite);
  for (long k : {0L, 1L, 2L, 4L, 5L, 7L, 9L, 11L}) {
    EXPECT_EQ(rec.seen[static_cast<std::size_t>(k)].hal_faults, kHalFaultNone) << k;
    EXPECT_TRUE(rec.seen[static_cast<std::size_t>(k)].joint_valid) << k;
  }
}

TEST(ClosedLoop, AGatedStepHoldsTheLastCommand) {
  Rig rig;
  SkipTicks gate;
  Recorder rec(*rig.world);
  const ClosedLoopResult r =
      runClosedLoop({*rig.plant, *rig.plant, rig.controller, &gate}, 8, kDt_s, {&rec});
  EXPECT_EQ(r.skipped_ticks, 2);
  ASSERT_EQ(rec.seen.size(), 8u);
  EXPECT_TRUE(rec.seen[3].stepped);
  EXPECT_FALSE(rec.seen[4].stepped);
  EXPECT_FALSE(rec.seen[5].stepped);
  EXPECT_TRUE(rec.seen[6].stepped);
  EXPECT_EQ(rec.seen[4].tau_Nm, rec.seen[3].tau_Nm);
  EXPECT_EQ(rec.seen[5].tau_Nm, rec.seen[3].tau_Nm);
}

}  // namespace
}  // namespace lwr::sim
