// Energy indicator and constraints (eq. 2-9, 14, 15) vs brute-force evaluation.
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cstdio>
#include <random>

#include "control_test_helpers.hpp"
#include "lwr/control/energy_constraint.hpp"
#include "lwr/model/algorithms.hpp"
#include "lwr/model/model.hpp"

using namespace lwr;
using namespace lwr::control;

namespace {
struct EnergySetup {
  Mat7<double> M, Minv, L;
  Mat3x7<double> Jv;
  Vec3<double> n;
  Row7<double> JC;
  Vec7<double> qd, b;
  double m_eq;
};
EnergySetup randomSetup(std::mt19937& rng) {
  EnergySetup s;
  s.M = test::randomSpd(rng, 0.05, 3.0);
  s.Minv = s.M.inverse();
  s.L = s.M.llt().matrixL();
  s.Jv = test::randomMatrix<3, 7>(rng, 0.5);
  s.n = test::randomMatrix<3, 1>(rng).normalized();
  s.JC = s.n.transpose() * s.Jv;
  s.qd = test::randomMatrix<7, 1>(rng, 1.0);
  s.b = test::randomMatrix<7, 1>(rng, 20.0);
  s.m_eq = 1.0 / (s.JC * s.Minv * s.JC.transpose())(0, 0);  // eq. 2, independent of L
  return s;
}
// The setup as the building blocks take it: the tick's dynamics and the contact terms.
test::DynamicsStorage dynamicsOf(const EnergySetup& s, double dt) {
  test::DynamicsStorage d;
  d.qd = s.qd;
  d.M = s.M;
  d.L = s.L;
  d.Minv = s.Minv;
  d.b = s.b;
  d.dt_s = dt;
  return d;
}
EnergyContact contactOf(const EnergySetup& s, double v_obs_n,
                        const Vec3<double>& p_O_dot = Vec3<double>::Zero()) {
  EnergyContact c;
  c.J_C = s.JC;
  c.J_v = s.Jv;
  c.m_eq_kg = s.m_eq;
  c.obstacle_velocity_n_m_s = v_obs_n;
  c.obstacle_velocity_m_s = p_O_dot;
  return c;
}
}  // namespace

TEST(EnergyConstraint, LimitInEachZone) {
  EnergyParams p;  // E_safe 0.01 J, k 0.44 N, d_safe 0.8 m, d_max 1.5 m
  EnergyLimit e = energyLimit(2.0, p);
  EXPECT_FALSE(e.applies);
  EXPECT_EQ(e.zone, 0);
  e = energyLimit(1.5, p);  // boundary belongs to the transition zone
  EXPECT_TRUE(e.applies);
  EXPECT_NEAR(e.E_lim_J, 0.01 + 0.44 * 0.7, 1e-15);
  e = energyLimit(1.0, p);
  EXPECT_EQ(e.zone, 1);
  EXPECT_NEAR(e.E_lim_J, 0.01 + 0.44 * 0.2, 1e-15);
  e = energyLimit(0.8, p);
  EXPECT_NEAR(e.E_lim_J, 0.01, 1e-15);
  e = energyLimit(0.3, p);
  EXPECT_EQ(e.zone, 2);
  EXPECT_DOUBLE_EQ(e.E_lim_J, 0.01);
  e = energyLimit(-0.1, p);  // penetration
  EXPECT_DOUBLE_EQ(e.E_lim_J, 0.01);
  e = energyLimit(std::nan(""), p);  // unknown distance: worst case
  EXPECT_TRUE(e.applies);
  EXPECT_DOUBLE_EQ(e.E_lim_J, 0.01);
  p.variant = EnergyVariant::kNone;
  EXPECT_FALSE(energyLimit(0.1, p).applies);
}

TEST(EnergyConstraint, SignedEnergyAndMaxVelocity) {
  EXPECT_DOUBLE_EQ(signedEnergy(2.0, 0.5), 0.25);
  EXPECT_DOUBLE_EQ(signedEnergy(2.0, -0.5), -0.25);
  EXPECT_DOUBLE_EQ(maxApproachVelocity(0.25, 2.0), 0.5);
  EXPECT_DOUBLE_EQ(maxApproachVelocity(-0.25, 2.0), -0.5);
  EXPECT_DOUBLE_EQ(maxApproachVelocity(0.0, 2.0), 0.0);
}

// Row satisfied <=> S+ = 1/2 sign(v+) m_eq v+^2 <= E_lim evaluated by brute force.
TEST(EnergyConstraint, SignedRowEqualsBruteForceEnergyOfThePrediction) {
  std::mt19937 rng(23);
  const double dt = 1e-3;
  int allowed = 0, refused = 0, away = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const EnergySetup s = randomSetup(rng);
    const double v_obs = 0.3 * (trial % 3 - 1);  // n^T pdot_O
    const double E = trial % 5 == 0 ? 0.0 : 0.05 * (trial % 7);
    Row7<double> a = Row7<double>::Zero();
    double ub = 0.0;
    ASSERT_EQ(signedEnergyRow(dynamicsOf(s, dt).view(), contactOf(s, v_obs), E, a, ub),
              Status::kOk);
    for (int k = 0; k < 30; ++k) {
      const Vec7<double> tau = test::randomMatrix<7, 1>(rng, 60.0);
      const Vec7<double> qd_next = s.qd + dt * s.M.lu().solve(tau - s.b);  // eq. 13
      const double v_next = s.n.dot(s.Jv * qd_next) - v_obs;               // eq. 14
      const double S_next = signedEnergy(s.m_eq, v_next);                  // eq. 8
      const bool row_ok = a.dot(tau) <= ub;
      if (std::fabs(S_next - E) > 1e-9) {
        EXPECT_EQ(row_ok, S_next <= E);
      }
      (row_ok ? allowed : refused)++;
      if (row_ok && v_next < -1.0) ++away;
    }
  }
  EXPECT_GT(allowed, 500);
  EXPECT_GT(refused, 500);
  EXPECT_GT(away, 100);
}

TEST(EnergyConstraint, MovingAwayIsNeverLimitedAndApproachIsCappedExactly) {
  std::mt19937 rng(29);
  const double dt = 1e-3, E = 0.02;
  const EnergySetup s = randomSetup(rng);
  Row7<double> a = Row7<double>::Zero();
  double ub = 0.0;
  const test::DynamicsStorage dyn = dynamicsOf(s, dt);
  const EnergyContact contact = contactOf(s, 0.0);
  ASSERT_EQ(signedEnergyRow(dyn.view(), contact, E, a, ub), Status::kOk);
  // Torque direction that changes v+ fastest: tau = tau0 + alpha * a^T.
  const Vec7<double> dir = a.transpose().normalized();
  auto vnext = [&](const Vec7<double>& tau) {
    return predictedApproachVelocity(dyn.view(), contact, tau);
  };
  // Boundary torque: a tau = ub exactly -> v+ = sqrt(2 E / m_eq).
  const Vec7<double> tau_b = dir * (ub / a.dot(dir));
  EXPECT_NEAR(vnext(tau_b), std::sqrt(2 * E / s.m_eq), 1e-9);
  EXPECT_NEAR(signedEnergy(s.m_eq, vnext(tau_b)), E, 1e-9);
  // Moving away at any speed is allowed.
  for (double speed : {0.1, 1.0, 10.0, 100.0}) {
    const double alpha = (-speed - vnext(Vec7<double>::Zero())) / (dt * s.JC.dot(s.Minv * dir));
    const Vec7<double> tau = alpha * dir;
    EXPECT_NEAR(vnext(tau), -speed, 1e-6 * speed);
    EXPECT_LE(a.dot(tau), ub);
  }
  // E_lim < 0 forces a retreat at sqrt(-2E/m_eq).
  ASSERT_EQ(signedEnergyRow(dyn.view(), contact, -E, a, ub), Status::kOk);
  const Vec7<double> tau_n = dir * (ub / a.dot(dir));
  EXPECT_NEAR(vnext(tau_n), -std::sqrt(2 * E / s.m_eq), 1e-9);
}

TEST(EnergyConstraint, PointConeEqualsKineticEnergyOfThePoint) {
  std::mt19937 rng(31);
  const double dt = 1e-3;
  for (int trial = 0; trial < 100; ++trial) {
    const EnergySetup s = randomSetup(rng);
    const Vec3<double> pO = test::randomMatrix<3, 1>(rng, 0.5);
    EnergyCone<7> cone;
    ASSERT_EQ(pointKineticCone(dynamicsOf(s, dt).view(), contactOf(s, 0.0, pO), 0.3, cone),
              Status::kOk);
    EXPECT_NEAR(cone.d, std::sqrt(0.6), 1e-15);
    const Mat3<double> Lambda = (s.Jv * s.Minv * s.Jv.transpose()).inverse();
    for (int k = 0; k < 10; ++k) {
      const Vec7<double> tau = test::randomMatrix<7, 1>(rng, 60.0);
      const Vec3<double> w = s.Jv * (s.qd + dt * s.M.lu().solve(tau - s.b)) - pO;
      const double E_brute = 0.5 * w.dot(Lambda * w);
      const double r = (cone.F * tau + cone.g).norm();
      EXPECT_NEAR(0.5 * r * r, E_brute, 1e-9 * (1 + E_brute));
    }
    EXPECT_EQ(cone.F.bottomRows<4>().norm(), 0.0);
  }
}

TEST(EnergyConstraint, ArmConeEqualsKineticEnergyOfTheArm) {
  std::mt19937 rng(37);
  const double dt = 1e-3;
  for (int trial = 0; trial < 100; ++trial) {
    const EnergySetup s = randomSetup(rng);
    EnergyCone<7> cone;
    ASSERT_EQ(armKineticCone(dynamicsOf(s, dt).view(), 0.2, cone), Status::kOk);
    for (int k = 0; k < 10; ++k) {
      const Vec7<double> tau = test::randomMatrix<7, 1>(rng, 60.0);
      const Vec7<double> qdn = s.qd + dt * s.M.lu().solve(tau - s.b);
      const double E_brute = 0.5 * qdn.dot(s.M * qdn);
      const double r = (cone.F * tau + cone.g).norm();
      EXPECT_NEAR(0.5 * r * r, E_brute, 1e-9 * (1 + E_brute));
    }
  }
}

// Fix of eq. 14 (docs/controller.md): C is a point of link_7, so its velocity one tick
// ahead is J(q+) qd+ = J qd + dt (J qdd + Jdot qd) + O(dt^2). Oracle independent of the
// model's Jacobians: the point's position from forward kinematics along the exact
// constant-acceleration path q(t) = q + qd t + 1/2 qdd t^2, differentiated by central
// differences at t = dt. With the Jdot term the prediction error is second order in dt
// (halving dt divides it by ~4); without it, first order (~2).
namespace {
struct PredictionErrors {
  double with_row = 0.0, without_row = 0.0;    // sum over trials |v+ - v_true|, m/s
  double with_cone = 0.0, without_cone = 0.0;  // sum of |2 E_cone - 2 E_true|, J
};
PredictionErrors predictionErrors(double dt) {
  const Model<double> model = makeLwr4Model<double>();
  Data<double> data;
  std::mt19937 rng(41);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double h = 1e-6;
  const Vec3<double> c_body(0.02, -0.01, 0.08);  // a point on the end-effector capsule
  PredictionErrors e;
  for (int trial = 0; trial < 50; ++trial) {
    Vec7<double> q, qd;
    for (int i = 0; i < 7; ++i) {
      q(i) = 0.7 * u(rng) * model.q_max_rad(i);
      qd(i) = 1.5 * u(rng);
    }
    EXPECT_EQ(updateModel(model, data, q, qd), Status::kOk);
    const Mat7<double> Minv = data.M.inverse();
    const Vec7<double> b = data.b;
    Mat6x7<double> J6 = Mat6x7<double>::Zero();
    Vec6<double> jd6 = Vec6<double>::Zero();
    EXPECT_EQ(pointJacobian(model, data, kDof, c_body, J6), Status::kOk);
    EXPECT_EQ(pointJdotQdot(model, data, kDof, c_body, qd, jd6), Status::kOk);
    const Mat3x7<double> Jv = J6.topRows<3>();
    const Vec3<double> jd = jd6.head<3>();
    Vec3<double> n(u(rng), u(rng), u(rng));
    n.normalize();
    const Row7<double> JC = n.transpose() * Jv;
    // A physically sized acceleration (|qdd_i| <= 20 rad/s^2) and its torque.
    Vec7<double> qdd;
    for (int i = 0; i < 7; ++i) qdd(i) = 20.0 * u(rng);
    const Vec7<double> tau = data.M * qdd + b;
    Data<double> fk;
    auto pointAt = [&](double t) {
      const Vec7<double> qt = q + qd * t + 0.5 * qdd * t * t;
      EXPECT_EQ(forwardKinematics(model, fk, qt), Status::kOk);
      return Vec3<double>(fk.body_pose[kDof].p + fk.body_pose[kDof].R * c_body);
    };
    const Vec3<double> w_true = (pointAt(dt + h) - pointAt(dt - h)) / (2.0 * h);
    const double v_true = n.dot(w_true);
    test::DynamicsStorage dyn;
    dyn.qd = qd;
    dyn.Minv = Minv;
    dyn.b = b;
    dyn.dt_s = dt;
    EnergyContact with_jd;  // eq. 14 with the velocity-product term
    with_jd.J_C = JC;
    with_jd.J_v = Jv;
    with_jd.jdot_qd_m_s2 = jd;
    with_jd.jdot_qd_n_m_s2 = n.dot(jd);
    EnergyContact without_jd = with_jd;  // the paper's first-order form
    without_jd.jdot_qd_m_s2.setZero();
    without_jd.jdot_qd_n_m_s2 = 0.0;
    const double v_with = predictedApproachVelocity(dyn.view(), with_jd, tau);
    e.with_row += std::fabs(v_with - v_true);
    e.without_row += std::fabs(predictedApproachVelocity(dyn.view(), without_jd, tau) - v_true);
    // The row a tau <= ub is exactly v+ <= v_max with the same prediction.
    Row7<double> a;
    double ub = 0.0;
    const double m_eq = 1.0 / (JC * Minv * JC.transpose())(0, 0);
    with_jd.m_eq_kg = m_eq;
    EXPECT_EQ(signedEnergyRow(dyn.view(), with_jd, 0.05, a, ub), Status::kOk);
    EXPECT_NEAR(a.dot(tau) - ub, (v_with - maxApproachVelocity(0.05, m_eq)) / dt,
                1e-9 * (1.0 + std::fabs(ub)));
    // The point cone: ||F tau + g||^2 = w+^T G^-1 w+ (twice the kinetic energy of C).
    const Mat3<double> G = Jv * Minv * Jv.transpose();
    const double e_true = w_true.dot(G.inverse() * w_true);
    EnergyCone<7> with, without;
    EXPECT_EQ(pointKineticCone(dyn.view(), with_jd, 0.3, with), Status::kOk);
    EXPECT_EQ(pointKineticCone(dyn.view(), without_jd, 0.3, without), Status::kOk);
    e.with_cone += std::fabs((with.F * tau + with.g).squaredNorm() - e_true);
    e.without_cone += std::fabs((without.F * tau + without.g).squaredNorm() - e_true);
  }
  return e;
}
}  // namespace

TEST(EnergyConstraint, PredictionIncludesJdotQdotAgainstFiniteDifferencedKinematics) {
  const PredictionErrors e1 = predictionErrors(1e-3), e2 = predictionErrors(5e-4);
  std::printf(
      "v+ error (50 states) at 1 ms: with Jdot qd %.3e m/s, without %.3e m/s; "
      "at 0.5 ms: %.3e, %.3e\n",
      e1.with_row, e1.without_row, e2.with_row, e2.without_row);
  // Order of convergence: second order with the term, first order without.
  EXPECT_GT(e1.with_row / e2.with_row, 3.5);
  EXPECT_LT(e1.without_row / e2.without_row, 2.5);
  EXPECT_GT(e1.with_cone / e2.with_cone, 3.5);
  EXPECT_LT(e1.without_cone / e2.without_cone, 2.5);
  // At the control period the term removes most of the prediction error.
  EXPECT_LT(e1.with_row, 0.1 * e1.without_row);
  EXPECT_LT(e1.with_cone, 0.1 * e1.without_cone);
}
