// The energy terms of every (body, primitive) pair (arm_pairs.hpp) against independent
// computations: m_eq from the dense inverse of M and the finite-differenced point Jacobian
// (eq. 2), v from the finite-differenced distance along q + qd t and the primitive's motion
// (eq. 3), S from both (eq. 8), the payload bound against the dense inertia with the
// payload; and the row selection on random scenes: every torque vertex of the box is
// tried on every pair left without a row.
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>
#include <random>

#include "arm_scene.hpp"
#include "body_point_fd.hpp"
#include "lwr/control/arm_pairs.hpp"
#include "lwr/control/energy_constraint.hpp"

namespace lwr::control {
namespace {

using test::ArmScene;

// n^T J_v(C) by central differences at the scene's posture.
Row7<double> projectedJacobianFd(const ArmScene& s, int link, const Vec3<double>& c_body,
                                 const Vec3<double>& n) {
  return test::projectedJacobianFd(s.model, s.dyn.q, link, c_body, n);
}

// The surface distance of body k and primitive 0 at time t along q + qd t, the primitive
// moved by its velocity (when it has one) over t.
double distanceAt(const ArmScene& s, const ArmBody& b, double t_s) {
  Data<double> d;
  const Vec7<double> q = s.dyn.q + t_s * s.dyn.qd;
  EXPECT_TRUE(ok(forwardKinematics(s.model, d, q)));
  ObstaclePrimitive p = s.obstacles.primitive[0];
  if (p.has_velocity) {
    p.position_m += t_s * p.velocity_m_s;
    p.segment_end_m += t_s * p.velocity_m_s;
  }
  ClosestPoints cp;
  EXPECT_TRUE(ok(closestPoints(bodyCapsuleInBase(d, b.link, b.capsule), geometryOf(p),
                               Vec3<double>::UnitX(), cp)));
  return cp.d_m;
}

ArmPairParams everywhereParams() {
  ArmPairParams p;
  for (EnergyParams& e : p.energy) {
    e.d_safe_m = 0.1;
    e.d_max_m = 10.0;
  }
  p.credit_receding_obstacle = true;  // v is then exactly -d(distance)/dt
  return p;
}

TEST(ArmPairTerms, EquivalentMassApproachVelocityAndSignedEnergyMatchIndependentComputations) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  static ArmScene s;
  static ArmPairTerms terms;
  int checked = 0;
  for (int trial = 0; trial < 40; ++trial) {
    ASSERT_TRUE(s.setState(test::randomPosture(rng, s.model), test::randomVelocity(rng, 1.2)));
    const int near = 1 + static_cast<int>(rng() % (kNumArmBodies - 1));
    s.obstacles.count = 1;
    s.obstacles.primitive[0] =
        test::primitiveNear(rng, s.data, s.bodies.body[static_cast<std::size_t>(near)],
                            test::shapeNumber(trial % 3), 0.02 + 0.2 * u(rng));
    const TickDynamics view = s.dyn.view();
    ASSERT_EQ(computeArmPairTerms(s.tick(view), everywhereParams(), terms), Status::kOk);
    const Mat7<double> Minv_dense = s.data.M.fullPivLu().inverse();
    for (int k = 1; k < kNumArmBodies; ++k) {
      const ArmPairTerm& t = terms.pair[static_cast<std::size_t>(armPairIndex(k, 0))];
      ASSERT_TRUE(t.dynamic);
      if (t.cp.degenerate || t.cp.d_m < 0.0) continue;
      const ArmBody& b = s.bodies.body[static_cast<std::size_t>(k)];
      const Row7<double> JC = projectedJacobianFd(s, b.link, t.c_body_m, t.cp.n);
      if (JC.norm() < 1e-3) continue;  // C barely moves along n: m_eq ill-conditioned
      // eq. 2 by dense linear algebra. J_C's error 1e-8 over |J_C| >= 1e-3 moves m_eq by
      // at most ~2e-5 relative.
      const double m_dense = 1.0 / (JC * Minv_dense * JC.transpose())(0, 0);
      EXPECT_NEAR(t.m_eq_kg, m_dense, 2e-5 * m_dense) << k;
      // eq. 3: v = -d(distance)/dt along the trajectory, central differences with h = 1e-5 s.
      // Truncation h^2/6 |d'''| <= 1e-10 * 10 m/s^3; the distance's own precision (golden
      // section on a box: ~1e-12 m) over 2h: 5e-8 m/s. 1e-6 m/s covers both.
      constexpr double h = 1e-5;
      const double v_fd = -(distanceAt(s, b, h) - distanceAt(s, b, -h)) / (2.0 * h);
      EXPECT_NEAR(t.v_m_s, v_fd, 1e-6) << k;
      // eq. 8 from the two independent values.
      const double S_indep = (v_fd < 0.0 ? -0.5 : 0.5) * m_dense * v_fd * v_fd;
      EXPECT_NEAR(t.S_J, S_indep, 2e-5 * std::fabs(S_indep) + m_dense * std::fabs(v_fd) * 1e-6);
      ++checked;
    }
  }
  EXPECT_GT(checked, 150);
}

TEST(ArmPairTerms, RecedingPrimitiveIsNotCreditedUnlessAllowed) {
  std::mt19937 rng(8);
  static ArmScene s;
  static ArmPairTerms terms;
  ASSERT_TRUE(s.setState(test::randomPosture(rng, s.model), test::randomVelocity(rng, 1.0)));
  s.obstacles.count = 1;
  ObstaclePrimitive& p = s.obstacles.primitive[0];
  p = test::primitiveNear(rng, s.data, s.bodies.body[kToolArmBody], hal::ObstacleShape::kSphere,
                          0.1);
  ArmPairParams params = everywhereParams();
  const TickDynamics view = s.dyn.view();
  ASSERT_EQ(computeArmPairTerms(s.tick(view), params, terms), Status::kOk);
  const ArmPairTerm& t = terms.pair[armPairIndex(kToolArmBody, 0)];
  p.has_velocity = true;
  p.velocity_m_s = 0.5 * t.cp.n;  // moving away from C
  params.credit_receding_obstacle = false;
  ASSERT_EQ(computeArmPairTerms(s.tick(view), params, terms), Status::kOk);
  const double v_arm = t.J_C.dot(s.dyn.qd);
  EXPECT_EQ(t.obstacle_velocity_n_m_s, 0.0);
  EXPECT_DOUBLE_EQ(t.v_m_s, v_arm);
  params.credit_receding_obstacle = true;
  ASSERT_EQ(computeArmPairTerms(s.tick(view), params, terms), Status::kOk);
  EXPECT_NEAR(t.obstacle_velocity_n_m_s, 0.5, 1e-12);
  EXPECT_NEAR(t.v_m_s, v_arm - 0.5, 1e-12);
  p.has_velocity = false;  // no velocity: nothing credited
  ASSERT_EQ(computeArmPairTerms(s.tick(view), params, terms), Status::kOk);
  EXPECT_EQ(t.obstacle_velocity_n_m_s, 0.0);
}

TEST(ArmPairTerms, PayloadBoundIsAtLeastTheEquivalentMassWithThePayloadInM) {
  std::mt19937 rng(9);
  static ArmScene s;
  static ArmPairTerms terms;
  int checked = 0;
  for (int trial = 0; trial < 30; ++trial) {
    ASSERT_TRUE(s.setState(test::randomPosture(rng, s.model), test::randomVelocity(rng, 1.0)));
    s.obstacles.count = 1;
    s.obstacles.primitive[0] = test::primitiveNear(rng, s.data, s.bodies.body[1 + rng() % 7],
                                                   test::shapeNumber(trial % 3), 0.1);
    const double payload_kg = 0.5 + 2.5 * (trial % 4);
    ArmPairParams params = everywhereParams();
    params.payload_max_kg = payload_kg;
    const TickDynamics view = s.dyn.view();
    ASSERT_EQ(computeArmPairTerms(s.tick(view), params, terms), Status::kOk);
    // M with a point mass at the tool point: M + m J_p^T J_p (dense inverse).
    const Mat3x7<double> J_p = s.data.J_ee.topRows<3>();
    const Mat7<double> M_pay = s.data.M + payload_kg * J_p.transpose() * J_p;
    const Mat7<double> Minv_pay = M_pay.fullPivLu().inverse();
    const Mat7<double> Minv = s.data.M.fullPivLu().inverse();
    for (int k = 1; k < kNumArmBodies; ++k) {
      const ArmPairTerm& t = terms.pair[static_cast<std::size_t>(armPairIndex(k, 0))];
      if (!t.m_eq_ok || t.J_C.norm() < 1e-3) continue;
      const double m_nominal = 1.0 / (t.J_C * Minv * t.J_C.transpose())(0, 0);
      const double m_with_payload = 1.0 / (t.J_C * Minv_pay * t.J_C.transpose())(0, 0);
      EXPECT_GE(t.m_eq_kg, m_with_payload * (1.0 - 1e-9)) << k;  // an upper bound
      EXPECT_GE(m_with_payload, m_nominal * (1.0 - 1e-9)) << k;
      // Not vacuous: the bound stays within the payload's own reach (m_eq + m |J_p qd*|^2).
      EXPECT_LT(t.m_eq_kg - m_with_payload, payload_kg * 1e3) << k;
      ++checked;
    }
  }
  EXPECT_GT(checked, 100);
}

TEST(ArmPairTerms, RegionSelectsTheLimitAndFixedBodiesInvalidAndUnusedPrimitivesAreSkipped) {
  std::mt19937 rng(12);
  static ArmScene s;
  static ArmPairTerms terms;
  ASSERT_TRUE(s.setState(test::randomPosture(rng, s.model), test::randomVelocity(rng, 1.0)));
  s.obstacles.count = 4;
  for (int j = 0; j < kMaxObstaclePrimitives; ++j)
    s.obstacles.primitive[static_cast<std::size_t>(j)] =
        test::primitiveNear(rng, s.data, s.bodies.body[static_cast<std::size_t>(j % 8)],
                            test::shapeNumber(j % 3), 0.05);
  s.obstacles.primitive[1].valid = false;
  s.obstacles.primitive[2].region = static_cast<hal::BodyRegion>(200);  // corrupt: kUnknown
  const ArmPairParams params = test::regionParams();
  const TickDynamics view = s.dyn.view();
  ASSERT_EQ(computeArmPairTerms(s.tick(view), params, terms), Status::kOk);
  for (int k = 0; k < kNumArmBodies; ++k)
    for (int j = 0; j < kMaxObstaclePrimitives; ++j) {
      const ArmPairTerm& t = terms.pair[static_cast<std::size_t>(armPairIndex(k, j))];
      EXPECT_EQ(t.body, k);
      EXPECT_EQ(t.primitive, j);
      EXPECT_EQ(t.evaluated, j == 0 || j == 2 || j == 3) << k << " " << j;
      if (!t.evaluated) continue;
      const hal::BodyRegion want = j == 2
                                       ? hal::BodyRegion::kUnknown
                                       : s.obstacles.primitive[static_cast<std::size_t>(j)].region;
      EXPECT_EQ(t.region, want);
      const EnergyLimit lim =
          energyLimit(t.d_used_m, params.energy[static_cast<std::size_t>(want)]);
      EXPECT_EQ(t.limit.applies, lim.applies);
      EXPECT_EQ(t.limit.E_lim_J, lim.E_lim_J);
      EXPECT_EQ(t.dynamic, lim.applies);
      if (k == 0) {  // link_0 is fixed: no energy of the arm, never a row
        EXPECT_EQ(t.S_J, 0.0);
        EXPECT_FALSE(t.needs_row);
        EXPECT_FALSE(t.m_eq_ok);
      }
    }
}

TEST(ArmPairTerms, DistanceUsedTakesOffTheMarginAndTheAgedWorstCaseTravel) {
  std::mt19937 rng(13);
  static ArmScene s;
  static ArmPairTerms terms;
  ASSERT_TRUE(s.setState(test::randomPosture(rng, s.model), Vec7<double>::Zero()));
  s.obstacles.count = 1;
  s.obstacles.primitive[0] =
      test::primitiveNear(rng, s.data, s.bodies.body[4], hal::ObstacleShape::kCapsule, 0.1);
  s.obstacles.primitive[0].stamp_s = s.now_s - 0.004;
  ArmPairParams params = everywhereParams();
  params.distance_margin_m = 0.01;
  params.max_obstacle_speed_m_s = 2.0;
  const TickDynamics view = s.dyn.view();
  ASSERT_EQ(computeArmPairTerms(s.tick(view), params, terms), Status::kOk);
  const ArmPairTerm& t = terms.pair[armPairIndex(4, 0)];
  EXPECT_NEAR(t.d_used_m, t.cp.d_m - 0.01 - 2.0 * 0.004, 1e-15);
}

TEST(ArmPairTerms, NonFinitePrimitiveIsReportedAndTheOthersAreStillFilled) {
  std::mt19937 rng(14);
  static ArmScene s;
  static ArmPairTerms terms;
  ASSERT_TRUE(s.setState(test::randomPosture(rng, s.model), Vec7<double>::Zero()));
  s.obstacles.count = 2;
  s.obstacles.primitive[0] =
      test::primitiveNear(rng, s.data, s.bodies.body[3], hal::ObstacleShape::kSphere, 0.1);
  s.obstacles.primitive[1] = s.obstacles.primitive[0];
  s.obstacles.primitive[1].position_m(1) = std::nan("");
  const TickDynamics view = s.dyn.view();
  EXPECT_EQ(computeArmPairTerms(s.tick(view), everywhereParams(), terms), Status::kNonFiniteInput);
  for (int k = 0; k < kNumArmBodies; ++k) {
    EXPECT_TRUE(terms.pair[static_cast<std::size_t>(armPairIndex(k, 0))].evaluated);
    EXPECT_FALSE(terms.pair[static_cast<std::size_t>(armPairIndex(k, 1))].evaluated);
  }
  Vec7<double> bad_lo = s.tau_max;  // lo > hi
  const ArmPairTick bad{s.model, s.data, view, s.bodies, s.obstacles, bad_lo, s.tau_min, s.now_s};
  EXPECT_EQ(computeArmPairTerms(bad, everywhereParams(), terms), Status::kOutOfRange);
}

TEST(ArmPairTerms, CoincidentCoresKeepTheSamePairsNormalOfTheLastCall) {
  std::mt19937 rng(15);
  static ArmScene s;
  static ArmPairTerms terms;
  ASSERT_TRUE(s.setState(test::randomPosture(rng, s.model), Vec7<double>::Zero()));
  const ArmBody& body = s.bodies.body[3];
  const Vec3<double> on_core = test::pointOnBody(s.data, body, 0.5);
  s.obstacles.count = 1;
  ObstaclePrimitive& p = s.obstacles.primitive[0];
  p = ObstaclePrimitive{};
  p.valid = true;
  p.radius_m = 0.05;
  p.position_m = on_core + Vec3<double>(0.0, 0.0, 0.3);  // off the core: n defined
  const TickDynamics view = s.dyn.view();
  ASSERT_EQ(computeArmPairTerms(s.tick(view), everywhereParams(), terms), Status::kOk);
  const ArmPairTerm& t = terms.pair[armPairIndex(3, 0)];
  ASSERT_FALSE(t.cp.degenerate);
  const Vec3<double> n_before = t.cp.n;
  p.position_m = on_core;  // the sphere's centre on the segment: n undefined
  ASSERT_EQ(computeArmPairTerms(s.tick(view), everywhereParams(), terms), Status::kOk);
  EXPECT_TRUE(t.cp.degenerate);
  EXPECT_LT((t.cp.n - n_before).norm(), 1e-12);
  EXPECT_NEAR(t.cp.d_m, -body.capsule.radius_m - p.radius_m, 1e-12);
}

// ---- the selection rule ----------------------------------------------------------------

// The largest S of eq. 14's prediction over the 2^7 vertices of the torque box (a linear
// function of tau takes its maximum over a box at a vertex), by energy_constraint.hpp's
// predictedApproachVelocity, the obstacle sped up by accel dt.
double worstVertexEnergy(const ArmScene& s, const TickDynamics& dyn, const ArmPairTerm& t,
                         double accel_m_s2) {
  EnergyContact c;
  c.J_C = t.J_C;
  c.jdot_qd_n_m_s2 = t.jdot_qd_n_m_s2;
  c.obstacle_velocity_n_m_s = t.obstacle_velocity_n_m_s;
  double worst = -1e300;
  for (int mask = 0; mask < (1 << kDof); ++mask) {
    Vec7<double> tau;
    for (int i = 0; i < kDof; ++i) tau(i) = (mask >> i) & 1 ? s.tau_max(i) : s.tau_min(i);
    const double v_plus = predictedApproachVelocity(dyn, c, tau) + accel_m_s2 * dyn.dt_s;
    worst = std::fmax(worst, signedEnergy(t.m_eq_kg, v_plus));
  }
  return worst;
}

// Many primitives near random bodies of a moving arm: many pairs inside d_max.
void randomCrowdedScene(std::mt19937& rng, ArmScene& s, int primitives) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  EXPECT_TRUE(s.setState(test::randomPosture(rng, s.model), test::randomVelocity(rng, 1.5)));
  s.obstacles.count = primitives;
  for (int j = 0; j < primitives; ++j)
    s.obstacles.primitive[static_cast<std::size_t>(j)] =
        test::primitiveNear(rng, s.data, s.bodies.body[rng() % kNumArmBodies],
                            test::shapeNumber(static_cast<int>(rng() % 3)), -0.03 + 0.3 * u(rng));
  s.tau_max = (0.3 + 0.7 * u(rng)) * s.model.tau_max_Nm;  // the QP's box may be tighter
  s.tau_min = -(0.3 + 0.7 * u(rng)) * s.model.tau_max_Nm;
}

TEST(ArmRowSelection, NoPairLeftWithoutARowCanExceedItsLimitInTheNextTick) {
  std::mt19937 rng(31);
  static ArmScene s;
  static ArmPairTerms terms;
  ArmPairParams params = test::regionParams();
  params.max_obstacle_accel_m_s2 = 5.0;
  int overflow_scenes = 0, fitting_scenes = 0, unselected_checked = 0, selected_checked = 0;
  for (int scene = 0; scene < 300; ++scene) {
    randomCrowdedScene(rng, s, 1 + scene % kMaxObstaclePrimitives);
    const TickDynamics view = s.dyn.view();
    ASSERT_EQ(computeArmPairTerms(s.tick(view), params, terms), Status::kOk);
    const EnergyRowSelection& sel = terms.selection;
    std::array<bool, kNumArmPairs> selected{};
    for (int r = 0; r < sel.count; ++r) selected[sel.pair[static_cast<std::size_t>(r)]] = true;
    int needing = 0;
    double worst_selected_margin = -1e300, best_unselected_needing = 1e300;
    for (int i = 0; i < kNumArmPairs; ++i) {
      const ArmPairTerm& t = terms.pair[static_cast<std::size_t>(i)];
      if (!t.dynamic || t.body == 0) continue;  // beyond d_max, unused, or the fixed base
      const double worst = worstVertexEnergy(s, view, t, params.max_obstacle_accel_m_s2);
      // The stated bound is the exact worst case (same arithmetic up to rounding).
      EXPECT_NEAR(t.limit.E_lim_J - worst, t.margin_J, 1e-9 * (1.0 + std::fabs(worst)));
      const bool exceeds = worst > t.limit.E_lim_J + 1e-9 * (1.0 + std::fabs(worst));
      if (exceeds) {
        EXPECT_TRUE(t.needs_row) << i;
      }
      if (t.needs_row) ++needing;
      if (selected[static_cast<std::size_t>(i)]) {
        EXPECT_TRUE(t.needs_row) << i;
        worst_selected_margin = std::fmax(worst_selected_margin, t.margin_J);
        ++selected_checked;
      } else if (t.needs_row) {
        best_unselected_needing = std::fmin(best_unselected_needing, t.margin_J);
      } else {
        EXPECT_FALSE(exceeds) << i;  // without a row it keeps its limit whatever tau
        ++unselected_checked;
      }
    }
    EXPECT_EQ(sel.needing, needing);
    EXPECT_EQ(sel.count, std::min(needing, kMaxEnergyRows));
    EXPECT_EQ(sel.overflow, needing > kMaxEnergyRows);
    if (sel.overflow) {
      EXPECT_LE(worst_selected_margin, best_unselected_needing);
    } else {
      EXPECT_EQ(best_unselected_needing, 1e300);  // every needing pair has a row
    }
    for (int r = 1; r < sel.count; ++r)
      EXPECT_LE(terms.pair[sel.pair[static_cast<std::size_t>(r - 1)]].margin_J,
                terms.pair[sel.pair[static_cast<std::size_t>(r)]].margin_J);
    (sel.overflow ? overflow_scenes : fitting_scenes) += 1;
  }
  EXPECT_GT(overflow_scenes, 10);
  EXPECT_GT(fitting_scenes, 50);
  EXPECT_GT(unselected_checked, 300);
  EXPECT_GT(selected_checked, 300);
}

TEST(ArmRowSelection, RandomTorquesInTheBoxStayBelowTheStatedWorstCase) {
  std::mt19937 rng(37);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  static ArmScene s;
  static ArmPairTerms terms;
  const ArmPairParams params = test::regionParams();
  int checked = 0;
  for (int scene = 0; scene < 50; ++scene) {
    randomCrowdedScene(rng, s, kMaxObstaclePrimitives);
    const TickDynamics view = s.dyn.view();
    ASSERT_EQ(computeArmPairTerms(s.tick(view), params, terms), Status::kOk);
    for (const ArmPairTerm& t : terms.pair) {
      if (!t.dynamic || t.body == 0) continue;
      EnergyContact c;
      c.J_C = t.J_C;
      c.jdot_qd_n_m_s2 = t.jdot_qd_n_m_s2;
      c.obstacle_velocity_n_m_s = t.obstacle_velocity_n_m_s;
      for (int trial = 0; trial < 20; ++trial) {
        Vec7<double> tau;
        for (int i = 0; i < kDof; ++i)
          tau(i) = s.tau_min(i) + u(rng) * (s.tau_max(i) - s.tau_min(i));
        EXPECT_LE(predictedApproachVelocity(view, c, tau), t.v_plus_max_m_s + 1e-12);
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 10000);
}

}  // namespace
}  // namespace lwr::control
