// The controller's whole-arm rows (ControllerConfig::whole_arm, docs/controller.md "Whole-arm
// rows") checked against an independent one-tick prediction: on random postures, velocities
// and spheres near a random link, the command the controller writes keeps every link's own
// signed energy (eq. 8) one tick ahead in the paper's prediction (eq. 14: n and m_eq held at
// q_k) below the limit where the link and the person may be after the tick: E_lim (eq. 4-6,
// continued beyond d_max by the lead ramp E_lim(d_max) + m_eq a (d - d_max)) at
// d - dt (max(0, v+) + the person's top speed). Computed here without the controller's code:
//  * the closest points of each link capsule and the sphere (closestPoints),
//  * J_C by central differences of the forward kinematics at the body-fixed point C, and
//    n^T Jdot qd by central differences of J_C along qd,
//  * m_eq from the dense inverse of M (eq. 2),
//  * v+ = J_C qd+ + dt n^T Jdot qd with qd+ = qd + dt M^-1 (tau - b).
// The differences are accurate to ~1e-8 relative, so S+ to ~1e-7 J (kTolerance_J 1e-6 J).
// Also reported, not checked: the same energy with the velocity of C after the tick taken
// from the kinematics at q + dt qd (J_C(q + dt qd) qd+), i.e. how far eq. 14's first-order
// prediction is from the second-order one. The same scenes without the rows must break the
// bound, or the test would not show that the rows do the work.
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>
#include <random>

#include "arm_scene.hpp"
#include "body_point_fd.hpp"
#include "controller_fixture.hpp"
#include "lwr/control/arm_bodies.hpp"
#include "lwr/control/controller.hpp"

namespace lwr::control {
namespace {

using test::bodyPointAt;
using test::projectedJacobianFd;

constexpr double kTolerance_J = 1e-6;
constexpr double kDegenerateMass_kg = 1e4;  // the default max_equivalent_mass_kg

ControllerConfig wholeArmConfig(bool whole_arm) {
  ControllerConfig c;
  c.energy.variant = EnergyVariant::kSignedDirectional;
  c.energy.E_safe_J = 0.01;
  c.energy.k_N = 0.5;
  c.energy.d_safe_m = 0.05;
  c.energy.d_max_m = 0.6;
  c.whole_arm.enabled = whole_arm;
  c.whole_arm.max_equivalent_mass_kg = kDegenerateMass_kg;
  return c;
}

// eq. 4-6 inside d_max; beyond it the lead ramp of a link of mass m_eq.
double limitWithLead(const ControllerConfig& cfg, double d_m, double m_eq_kg) {
  const EnergyParams& e = cfg.energy;
  if (d_m <= e.d_max_m) return energyLimit(d_m, e).E_lim_J;
  const double E_max = e.E_safe_J + e.k_N * (e.d_max_m - e.d_safe_m);
  return E_max + m_eq_kg * cfg.whole_arm.lead_decel_m_s2 * (d_m - e.d_max_m);
}

struct LinkCheck {
  double min_d_m = 1e300;          // smallest surface distance of a moving link
  int pairs = 0;                   // link pairs inside d_max or on the lead ramp, not degenerate
  double worst_excess_J = -1e300;  // max over them of S+ - E_lim (eq. 14)
  double worst_second_order_J = -1e300;  // the same with C's velocity after the tick
  double worst_now_J = -1e300;           // S - E_lim at the state itself (before the tick)
};

// Every moving link's capsule against the sphere after the command tau (second_order: also
// worst_second_order_J, three more differenced Jacobians a link).
LinkCheck checkLinks(const ControllerConfig& cfg, const Model<double>& model, const Vec7<double>& q,
                     const Vec7<double>& qd, const hal::ObstacleMsg& ob, const Vec7<double>& tau,
                     bool second_order = true) {
  Data<double> data;
  EXPECT_TRUE(ok(updateModel(model, data, q, qd)));
  const Mat7<double> Minv = data.M.inverse();
  const Vec7<double> qd_next = qd + cfg.dt_s * (Minv * (tau - data.b));
  ObstacleGeom g;
  g.shape = hal::ObstacleShape::kSphere;
  g.p0 = g.p1 = ob.position_m;
  g.radius_m = ob.radius_m;
  LinkCheck out;
  for (int k = 1; k < kNumArmLinkBodies; ++k) {
    const ArmBody body = linkArmBody(model, k, cfg.whole_arm.link_radius_m);
    ClosestPoints cp;
    EXPECT_TRUE(ok(closestPoints(bodyCapsuleInBase(data, body.link, body.capsule), g,
                                 Vec3<double>::UnitX(), cp)));
    out.min_d_m = std::fmin(out.min_d_m, cp.d_m);
    const double lead_m = cfg.whole_arm.lead_speed_m_s * cfg.whole_arm.lead_speed_m_s /
                          (2.0 * cfg.whole_arm.lead_decel_m_s2);
    if (!(cp.d_m <= cfg.energy.d_max_m + lead_m)) continue;
    const Pose<double>& X = data.body_pose[body.link];
    const Vec3<double> c_body = X.R.transpose() * (cp.c - X.p);
    const Row7<double> J = projectedJacobianFd(model, q, body.link, c_body, cp.n);
    const double m_eq = 1.0 / J.dot(Minv * J.transpose());
    if (!(m_eq <= kDegenerateMass_kg)) continue;
    constexpr double h = 1e-4;  // along qd, for n^T Jdot qd
    const Row7<double> J_plus =
        projectedJacobianFd(model, Vec7<double>(q + h * qd), body.link, c_body, cp.n);
    const Row7<double> J_minus =
        projectedJacobianFd(model, Vec7<double>(q - h * qd), body.link, c_body, cp.n);
    const double jdot_qd_n = (J_plus - J_minus).dot(qd) / (2 * h);
    const double v_next = J.dot(qd_next) + cfg.dt_s * jdot_qd_n;
    const double d_next = cp.d_m - cfg.dt_s * (std::fmax(0.0, v_next) + cfg.max_obstacle_speed_m_s);
    const double E_lim = limitWithLead(cfg, d_next, m_eq);
    ++out.pairs;
    out.worst_now_J = std::fmax(out.worst_now_J,
                                signedEnergy(m_eq, J.dot(qd)) - limitWithLead(cfg, cp.d_m, m_eq));
    out.worst_excess_J = std::fmax(out.worst_excess_J, signedEnergy(m_eq, v_next) - E_lim);
    if (!second_order) continue;
    const Row7<double> J_after =
        projectedJacobianFd(model, Vec7<double>(q + cfg.dt_s * qd), body.link, c_body, cp.n);
    out.worst_second_order_J =
        std::fmax(out.worst_second_order_J, signedEnergy(m_eq, J_after.dot(qd_next)) - E_lim);
  }
  return out;
}

struct SceneResult {
  int tracking_ticks = 0;  // scenes where the QP's point was applied
  int pairs = 0;
  double worst_excess_J = -1e300;
  double worst_second_order_J = -1e300;
};

SceneResult runScenes(bool whole_arm) {
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const ControllerConfig cfg = wholeArmConfig(whole_arm);
  const Model<double> model = makeLwr4Model<double>();
  static Controller ctl;
  SceneResult r;
  for (int trial = 0; trial < 300; ++trial) {
    const Vec7<double> q = test::randomPosture(rng, model);
    Vec7<double> qd = test::randomVelocity(rng, 0.8);
    qd = qd.cwiseMin(0.8 * cfg.limits.qd_max_rad_s).cwiseMax(-0.8 * cfg.limits.qd_max_rad_s);
    Data<double> data;
    EXPECT_TRUE(ok(forwardKinematics(model, data, q)));
    // A sphere 2-30 cm from a random point of link_2..link_6, in a random direction.
    const int link = 2 + static_cast<int>(rng() % 5);
    const ArmBody body = linkArmBody(model, link, cfg.whole_arm.link_radius_m);
    ObstaclePrimitive p =
        test::primitiveNear(rng, data, body, hal::ObstacleShape::kSphere, 0.02 + 0.28 * u(rng));
    const hal::ObstacleMsg ob = test::sphereObstacle(p.position_m, p.radius_m, 0.0);
    EXPECT_EQ(ctl.configure(cfg, test::squareCycle(data.ee_pose)), Status::kOk);
    hal::JointStateMsg js;
    js.stamp_s = 0.0;
    js.q_rad = q;
    js.qd_rad_s = qd;
    js.valid = true;
    hal::TorqueCommandMsg cmd;
    StepReport rep;
    ctl.step(js, ob, 0.0, cmd, rep);
    EXPECT_TRUE(test::withinLimits(cmd.tau_Nm, cfg));
    if (rep.mode != Mode::kTracking && rep.mode != Mode::kTrackingBestPoint) continue;
    if ((rep.faults & kCommandClamped) != 0U) continue;  // not the QP's point
    ++r.tracking_ticks;
    const LinkCheck c = checkLinks(cfg, model, q, qd, ob, cmd.tau_Nm);
    r.pairs += c.pairs;
    r.worst_excess_J = std::fmax(r.worst_excess_J, c.worst_excess_J);
    r.worst_second_order_J = std::fmax(r.worst_second_order_J, c.worst_second_order_J);
  }
  return r;
}

TEST(WholeArmRows, EveryLinkKeepsItsEnergyLimitOneTickAheadUnderTheCommand) {
  const SceneResult on = runScenes(true);
  std::printf(
      "whole-arm rows on: %d tracking scenes, %d link pairs, worst S+ - E_lim %.3g J (eq. 14), "
      "%.3g J with C's velocity after the tick\n",
      on.tracking_ticks, on.pairs, on.worst_excess_J, on.worst_second_order_J);
  EXPECT_GE(on.tracking_ticks, 100);
  EXPECT_GE(on.pairs, 300);
  EXPECT_LE(on.worst_excess_J, kTolerance_J);
}

TEST(WholeArmRows, WithoutTheRowsTheSameScenesBreakTheLinkLimits) {
  const SceneResult off = runScenes(false);
  std::printf("whole-arm rows off: %d tracking scenes, %d link pairs, worst S+ - E_lim %.3g J\n",
              off.tracking_ticks, off.pairs, off.worst_excess_J);
  EXPECT_GT(off.worst_excess_J, 100 * kTolerance_J);
}

// Zone entry in closed loop on the model plant (the lead ramp and E_lim one tick ahead,
// docs/controller.md "Whole-arm rows"): a sphere walks at the stated top speed of a person
// (max_obstacle_speed_m_s, 1.6 m/s) straight at the middle of a link, from beyond d_max, until
// a link is 2 cm from it or it has walked its start distance and 0.2 m more. Fast arm: the joints
// start at 0.9 of their speed limits and the link point moves towards the sphere, which starts as
// near as the state allows (every link within its limit, lead ramp included: an arm cannot be
// faster than that where the rows have held it since). Slow arm: up to 0.3 rad/s, the sphere from
// a random direction 0.6 m beyond d_max. Every tick whose command is the QP's point is
// checked with checkLinks (the independent one-tick prediction); the other ticks (retreat,
// braking) are reported; the ticks where the closest link crosses d_max are counted.
struct EntryResult {
  int episodes = 0, checked_ticks = 0, other_ticks = 0, retreat_ticks = 0, braking_ticks = 0;
  int crossings = 0;
  double worst_excess_J = -1e300;
  double worst_other_excess_J = -1e300;  // the same on the other ticks: reported only
};

// The direction a body-frame point of `link` moves at (q, qd), by a forward difference.
Vec3<double> pointDirection(const Model<double>& model, const Vec7<double>& q,
                            const Vec7<double>& qd, int link, const Vec3<double>& p_body) {
  constexpr double h = 1e-6;
  const Vec3<double> v = test::bodyPointAt(model, Vec7<double>(q + h * qd), link, p_body) -
                         test::bodyPointAt(model, q, link, p_body);
  return v.norm() > 0.0 ? v.normalized() : Vec3<double>::UnitX();
}

// Episodes of each case, with the rows and (the same ones) without. 12 find braking ticks
// above the limit in the slow-arm case (docs/controller.md "Whole-arm rows"); 6 keep the test
// short under the sanitizers.
constexpr int kEntryEpisodes = 6;

EntryResult runEntries(bool whole_arm, bool fast_arm, int wanted_episodes) {
  std::mt19937 rng(fast_arm ? 37 : 31);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const ControllerConfig cfg = wholeArmConfig(whole_arm);
  static Controller ctl;
  EntryResult r;
  int episodes = 0;
  for (int attempt = 0; attempt < 400 && episodes < wanted_episodes; ++attempt) {
    test::Plant plant;
    plant.q = test::randomPosture(rng, plant.model);
    if (fast_arm) {
      for (int i = 0; i < kDof; ++i)
        plant.qd(i) = (u(rng) < 0.5 ? -0.9 : 0.9) * cfg.limits.qd_max_rad_s(i);
    } else {
      plant.qd = test::randomVelocity(rng, 0.3);
    }
    const Pose<double> start = plant.eePose();
    EXPECT_EQ(ctl.configure(cfg, test::squareCycle(start)), Status::kOk);
    // The target: the middle of a random link among link_2..link_6.
    const int link = 2 + static_cast<int>(rng() % 5);
    const ArmBody body = linkArmBody(plant.model, link, cfg.whole_arm.link_radius_m);
    const Vec3<double> mid_body = 0.5 * (body.capsule.a_m + body.capsule.b_m);
    const Vec3<double> mid = test::bodyPointAt(plant.model, plant.q, link, mid_body);
    constexpr double kRadius_m = 0.1;
    const double speed_m_s = cfg.max_obstacle_speed_m_s;
    // From the link point towards the sphere's start.
    const Vec3<double> dir = fast_arm
                                 ? pointDirection(plant.model, plant.q, plant.qd, link, mid_body)
                                 : test::randomMatrix<3, 1>(rng, 1.0).normalized();
    const auto centreAt = [&](double gap_m) {
      return Vec3<double>(mid + (gap_m + kRadius_m + body.capsule.radius_m) * dir);
    };
    double gap_m = cfg.energy.d_max_m + 0.6;
    if (fast_arm) {  // the nearest start (5 cm steps) where every link is within its limit
      for (gap_m = cfg.energy.d_max_m + 0.05; gap_m < cfg.energy.d_max_m + 3.0; gap_m += 0.05) {
        const hal::ObstacleMsg ob = test::sphereObstacle(centreAt(gap_m), kRadius_m, 0.0);
        if (checkLinks(cfg, plant.model, plant.q, plant.qd, ob, Vec7<double>::Zero(), false)
                .worst_now_J <= 0.0)
          break;
      }
    }
    const Vec3<double> centre0 = centreAt(gap_m);
    // An entry: every link starts outside d_max.
    const hal::ObstacleMsg ob0 = test::sphereObstacle(centre0, kRadius_m, 0.0);
    const LinkCheck c0 =
        checkLinks(cfg, plant.model, plant.q, plant.qd, ob0, Vec7<double>::Zero(), false);
    if (!(c0.min_d_m > cfg.energy.d_max_m + 0.01) || !(c0.worst_now_J <= 0.0)) continue;
    ++episodes;
    double last_min_d = 1e300;
    // Long enough for the sphere to walk to the link point.
    const int ticks = static_cast<int>((gap_m + 0.2) / (speed_m_s * cfg.dt_s));
    for (int k = 0; k < ticks; ++k) {
      const double t = plant.t_s;
      hal::ObstacleMsg ob = test::sphereObstacle(centre0 - speed_m_s * t * dir, kRadius_m, t);
      ob.has_velocity = true;
      ob.velocity_m_s = -speed_m_s * dir;
      hal::TorqueCommandMsg cmd;
      StepReport rep;
      ctl.step(plant.measure(), ob, t, cmd, rep);
      EXPECT_TRUE(test::withinLimits(cmd.tau_Nm, cfg));
      const LinkCheck c = checkLinks(cfg, plant.model, plant.q, plant.qd, ob, cmd.tau_Nm, false);
      if (last_min_d > cfg.energy.d_max_m && c.min_d_m <= cfg.energy.d_max_m) ++r.crossings;
      last_min_d = c.min_d_m;
      const bool qp_point = (rep.mode == Mode::kTracking || rep.mode == Mode::kTrackingBestPoint) &&
                            (rep.faults & kCommandClamped) == 0U;
      if (qp_point) {
        ++r.checked_ticks;
        r.worst_excess_J = std::fmax(r.worst_excess_J, c.worst_excess_J);
      } else {
        ++r.other_ticks;
        r.retreat_ticks += rep.mode == Mode::kRetreat ? 1 : 0;
        r.braking_ticks += rep.mode == Mode::kDampedBraking ? 1 : 0;
        r.worst_other_excess_J = std::fmax(r.worst_other_excess_J, c.worst_excess_J);
      }
      if (c.min_d_m < 0.02) break;
      plant.step(cmd.tau_Nm, cfg.dt_s);
    }
  }
  r.episodes = episodes;
  return r;
}

TEST(WholeArmRows, ZoneEntryKeepsEveryLinkLimitForAFastArmAndAPersonAtTopSpeed) {
  for (const bool fast_arm : {true, false}) {
    const EntryResult on = runEntries(true, fast_arm, kEntryEpisodes);
    const EntryResult off = runEntries(false, fast_arm, kEntryEpisodes);
    std::printf(
        "zone entry, person at 1.6 m/s, %s: rows on: %d episodes, %d entries into d_max, "
        "%d ticks of the QP's point: worst S+ - E_lim %.3g J; %d other ticks (%d retreating, "
        "%d braking): worst %.3g J; rows off (%d episodes): worst %.3g J\n",
        fast_arm ? "arm at 0.9 of its speed limits" : "arm at up to 0.3 rad/s", on.episodes,
        on.crossings, on.checked_ticks, on.worst_excess_J, on.other_ticks, on.retreat_ticks,
        on.braking_ticks, on.worst_other_excess_J, off.episodes, off.worst_excess_J);
    EXPECT_EQ(on.episodes, kEntryEpisodes);
    EXPECT_GE(on.crossings, kEntryEpisodes / 2);
    EXPECT_GE(on.checked_ticks, 2000);
    EXPECT_LE(on.worst_excess_J, kTolerance_J);
    EXPECT_GT(off.worst_excess_J, 100 * kTolerance_J);  // the rows do the work
  }
}

TEST(WholeArmRows, ConfigureRefusesADelayedOrHeldCommandAndTheCones) {
  static Controller ctl;
  const Pose<double> start = test::Plant{}.eePose();
  ControllerConfig c = wholeArmConfig(true);
  EXPECT_EQ(ctl.configure(c, test::squareCycle(start)), Status::kOk);
  c.command_timing.delay_ticks = 1;
  EXPECT_EQ(ctl.configure(c, test::squareCycle(start)), Status::kInvalidArgument);
  c.command_timing.delay_ticks = 0;
  c.command_timing.hold_ticks = 1;
  EXPECT_EQ(ctl.configure(c, test::squareCycle(start)), Status::kInvalidArgument);
  c.command_timing.hold_ticks = 0;
  c.whole_arm.max_equivalent_mass_kg = 0.0;
  EXPECT_EQ(ctl.configure(c, test::squareCycle(start)), Status::kInvalidArgument);
  c.whole_arm.max_equivalent_mass_kg = 1e4;
  c.energy.variant = EnergyVariant::kPointKineticCone;
  EXPECT_EQ(ctl.configure(c, test::squareCycle(start)), Status::kInvalidArgument);
  c.energy.variant = EnergyVariant::kArmKineticCone;
  EXPECT_EQ(ctl.configure(c, test::squareCycle(start)), Status::kInvalidArgument);
}

}  // namespace
}  // namespace lwr::control
