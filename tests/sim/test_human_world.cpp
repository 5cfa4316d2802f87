// The person in the ODE world (ode_world.hpp, human_model.hpp): its geoms follow the model
// (the world's read-back of the ODE geoms and bodies against the pure function), a walk into
// the forearm is registered as a contact with a force on the forearm's links, the person is
// not pushed by the contact, the sensor reports the primitive closest to the end effector,
// and in scenario F (scenarios/F.toml) the person meets the forearm.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>
#include <string>

#include "lwr/sim/closed_loop.hpp"
#include "lwr/sim/controller_adapter.hpp"
#include "lwr/sim/fault_plant.hpp"
#include "lwr/sim/sim_hardware.hpp"
#include "lwr4_chain.hpp"

namespace lwr::sim {
namespace {

UrdfChain chain() { return test::lwr4Chain(); }

const Vec7d kQ0 = (Vec7d() << 0.0, -0.6, 0.0, 1.4, 0.0, -1.14, 0.0).finished();

void expectSame(const std::vector<HumanPrimitive>& ode, const std::vector<HumanPrimitive>& model,
                double t) {
  ASSERT_EQ(ode.size(), model.size());
  for (std::size_t k = 0; k < ode.size(); ++k) {
    EXPECT_LT((ode[k].p0_m - model[k].p0_m).norm(), 1e-9) << model[k].name << " t=" << t;
    EXPECT_LT((ode[k].p1_m - model[k].p1_m).norm(), 1e-9) << model[k].name << " t=" << t;
    EXPECT_LT((ode[k].v0_m_s - model[k].v0_m_s).norm(), 1e-9) << model[k].name << " t=" << t;
    EXPECT_LT((ode[k].v1_m_s - model[k].v1_m_s).norm(), 1e-9) << model[k].name << " t=" << t;
    EXPECT_LT((ode[k].omega_rad_s - model[k].omega_rad_s).norm(), 1e-9) << model[k].name;
    EXPECT_EQ(ode[k].radius_m, model[k].radius_m) << model[k].name;
  }
}

TEST(SimHumanWorld, GeomsFollowTheScriptedPerson) {
  HumanSpec h;
  h.path_m = {Eigen::Vector3d(2.0, 1.0, -0.75), Eigen::Vector3d(1.0, 0.2, -0.75)};
  h.heading_rad = -2.4;
  h.reach_hand = HumanHand::kLeft;
  h.reach_target_m = Eigen::Vector3d(0.5, 0.0, 0.4);
  h.reach_start_time_s = 0.6;  // while walking
  WorldConfig cfg;
  cfg.human = h;
  OdeWorld w(chain(), cfg);
  w.setState(kQ0, Vec7d::Zero());
  ASSERT_TRUE(w.hasHuman());
  const HumanModel model(h);
  for (int tick = 0; tick < 3000; ++tick) {
    if (tick % 7 == 0) {
      expectSame(w.humanGeoms(), w.humanPrimitives(), w.time());
      expectSame(w.humanPrimitives(), model.primitivesAt(w.time()), w.time());
    }
    w.step(Vec7d::Zero());
  }
}

TEST(SimHumanWorld, NoPersonMeansNoPrimitives) {
  OdeWorld w(chain(), WorldConfig{});
  EXPECT_FALSE(w.hasHuman());
  EXPECT_TRUE(w.humanPrimitives().empty());
  EXPECT_TRUE(w.humanGeoms().empty());
}

// The arm held at q0 (its state set every tick); the person walks up from -y and stops
// with its torso 1 cm into the forearm at the link_4 / link_5 joint.
TEST(SimHumanWorld, WalkIntoTheForearmIsAContactWithAForce) {
  const UrdfChain c = chain();
  control::ControllerConfig ctrl;
  WorldConfig cfg;
  cfg.geometry = armGeometryFor(ctrl, c, 0.06);
  {
    OdeWorld probe(c, cfg);
    probe.setState(kQ0, Vec7d::Zero());
    const Eigen::Vector3d j4 = probe.linkPose(5).p;  // the joint between link_4 and link_5
    HumanSpec h;
    const HumanBody body;
    const double y_stop = j4.y() - (body.torso_radius_m + 0.06 - 0.01);
    const double floor = j4.z() - 0.5 * (body.torso_bottom_z_m + body.torso_top_z_m);
    h.path_m = {Eigen::Vector3d(j4.x(), y_stop - 1.5, floor),
                Eigen::Vector3d(j4.x(), y_stop, floor)};
    h.heading_rad = M_PI / 2;  // facing +y, the robot
    cfg.human = h;
  }
  OdeWorld w(c, cfg);
  const HumanModel model(*cfg.human);
  double peak_force = 0.0, first_contact_t = -1.0;
  unsigned links = 0;
  const double t_end = model.walkEndTime() + 0.2;
  while (w.time() < t_end) {
    w.setState(kQ0, Vec7d::Zero());
    w.step(Vec7d::Zero());
    if (w.contactForceN() > 0.0 && first_contact_t < 0.0) first_contact_t = w.time();
    peak_force = std::max(peak_force, w.contactForceN());
    links |= w.contactLinks();
    if (w.contactPoints() > 0) {
      // Kinematic: the contact does not push the person off its script.
      expectSame(w.humanGeoms(), model.primitivesAt(w.time()), w.time());
    }
  }
  EXPECT_GT(first_contact_t, 0.5);  // not at the start: the walk brings the person there
  EXPECT_LE(first_contact_t, model.walkEndTime() + 1e-9);
  EXPECT_GT(peak_force, 50.0);  // 1 cm into a 2e4 N/m contact: about 200 N
  EXPECT_NE(links & ((1u << 4) | (1u << 5)), 0u);
  EXPECT_EQ(links & ~((1u << 4) | (1u << 5)), 0u) << "links " << links;
}

TEST(SimHumanWorld, SensorReportsThePrimitiveClosestToTheEndEffector) {
  const UrdfChain c = chain();
  control::ControllerConfig ctrl;
  WorldConfig cfg;
  cfg.geometry = armGeometryFor(ctrl, c, 0.06);
  HumanSpec h;
  h.path_m = {Eigen::Vector3d(0.5, -1.6, -0.75), Eigen::Vector3d(0.5, -0.7, -0.75)};
  h.heading_rad = M_PI / 2;
  h.reach_hand = HumanHand::kRight;
  h.reach_target_m = Eigen::Vector3d(0.6, 0.0, 0.4);
  h.reach_start_time_s = 0.8;
  cfg.human = h;
  OdeWorld w(c, cfg);
  w.setState(kQ0, Vec7d::Zero());
  SimRobotHardware hw(w, -1, SensorSpec{}, Vec7d::Constant(200.0));
  CapsuleSpec ee{7, ctrl.ee_capsule_a_m, ctrl.ee_capsule_b_m, ctrl.ee_radius_m};
  hw.senseHuman(ee);
  ASSERT_TRUE(hw.sensesHuman());
  ASSERT_EQ(hw.configure(), hal::HalStatus::kOk);
  std::set<std::string> reported;
  for (int tick = 0; tick < 2500; ++tick) {
    w.setState(kQ0, Vec7d::Zero());
    hal::ObstacleMsg m;
    ASSERT_EQ(hw.readObstacle(m), hal::HalStatus::kOk);
    const auto prims = w.humanPrimitives();
    const Pose3 l7 = w.linkPose(7);
    const ClosestPrimitive cp =
        closestPrimitive(prims, l7.p + l7.R * ee.p0_m, l7.p + l7.R * ee.p1_m, ee.radius_m);
    const HumanPrimitive& p = prims[cp.index];
    reported.insert(p.name);
    EXPECT_TRUE(m.valid && m.has_velocity);
    EXPECT_EQ(m.shape, p.shape == HumanShape::kSphere ? hal::ObstacleShape::kSphere
                                                      : hal::ObstacleShape::kCapsule);
    EXPECT_EQ(m.position_m, p.p0_m);
    if (m.shape == hal::ObstacleShape::kCapsule) {
      EXPECT_EQ(m.segment_end_m, p.p1_m);
    }
    EXPECT_EQ(m.radius_m, p.radius_m);
    EXPECT_LT((m.velocity_m_s - (p.v0_m_s + cp.u * (p.v1_m_s - p.v0_m_s))).norm(), 1e-12);
    (void)hw.advance();
  }
  // Walking up, the torso or the arm is nearest; reaching toward the tool, the hand.
  EXPECT_EQ(reported.count("right_hand"), 1u);
  EXPECT_GE(reported.size(), 2u);
}

// Scenario F: C's pick-and-place while the person walks into the forearm. Only the end
// effector is constrained, so the contact is on the forearm's links (link_4, link_5).
class ContactLinks final : public TickObserver {
 public:
  explicit ContactLinks(const OdeWorld& w) : world_(w) {}
  void afterAdvance(const TickView& tick) override {
    if (world_.contactForceN() > 0.0 && first_t < 0.0) {
      first_t = tick.t_s;
      first_links = world_.contactLinks();
    }
    links |= world_.contactLinks();
    peak_force = std::max(peak_force, world_.contactForceN());
  }
  double first_t = -1.0, peak_force = 0.0;
  unsigned first_links = 0, links = 0;

 private:
  const OdeWorld& world_;
};

// F closed loop with the controller as configured (whole_arm: the file's, or off).
ContactLinks runScenarioF(bool whole_arm_rows, bool& shipped_with_rows) {
  LoadedScenario ls = loadFullScenario(LWR_SCENARIO_DIR "/F.toml");
  EXPECT_TRUE(ls.scenario.human_sensed);
  shipped_with_rows = ls.setup.config.whole_arm.enabled;
  ls.setup.config.whole_arm.enabled = whole_arm_rows;
  RunPlant plant(ls, chain());
  EXPECT_TRUE(plant.backend().sensesHuman());
  control::Controller ctrl;
  ClosedLoop loop(ctrl, plant.hardware(), plant.backend(), plant.gate());
  EXPECT_EQ(loop.start(ls.setup.config, ls.setup.trajectory), app::AppStatus::kOk);
  ContactLinks seen(plant.world());
  const double dt = plant.worldConfig().control_dt_s;
  (void)loop.run(std::lround(ls.scenario.duration_s / dt), dt, {&seen}, nullptr);
  return seen;
}

// The paper's controller (the tool's row only): the person meets the forearm.
TEST(SimHumanWorld, ScenarioFWithoutWholeArmRowsThePersonMeetsTheForearm) {
  bool shipped_with_rows = false;
  const ContactLinks seen = runScenarioF(false, shipped_with_rows);
  const unsigned forearm = (1u << 4) | (1u << 5);
  ASSERT_GT(seen.first_t, 0.0);
  EXPECT_GT(seen.peak_force, 0.0);
  EXPECT_NE(seen.first_links & forearm, 0u) << "first contact on links " << seen.first_links;
  EXPECT_EQ(seen.links & ~forearm, 0u) << "contacts on links " << seen.links;
  std::printf(
      "F without whole-arm rows: first contact %.3f s on links 0x%x (all 0x%x), peak "
      "force %.1f N\n",
      seen.first_t, seen.first_links, seen.links, seen.peak_force);
}

// F as shipped (whole_arm_rows = true): the links' rows keep the arm off the person.
TEST(SimHumanWorld, ScenarioFWithWholeArmRowsNoLinkTouchesThePerson) {
  bool shipped_with_rows = false;
  const ContactLinks seen = runScenarioF(true, shipped_with_rows);
  EXPECT_TRUE(shipped_with_rows);
  EXPECT_LT(seen.first_t, 0.0) << "contact at " << seen.first_t << " s on links "
                               << seen.first_links << ", peak " << seen.peak_force << " N";
  EXPECT_EQ(seen.links, 0u);
}

}  // namespace
}  // namespace lwr::sim
