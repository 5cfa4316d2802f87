// Consistency tests of the LWR4 model without an external oracle: finite differences,
// algorithm-vs-algorithm (CRBA vs RNEA, composite gravity vs potential energy,
// spatial vs classical bias acceleration), energy balance along a simulated motion,
// Cholesky/solve/equivalent mass against dense Eigen, and the failure statuses.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <cmath>
#include <cstdio>
#include <limits>

#include "model_test_utils.hpp"

namespace lwr {
namespace {

using test::relErr;
using test::StateSampler;
using M7 = Mat7<double>;
using V7 = Vec7<double>;
using V3 = Vec3<double>;
using V6 = Vec6<double>;
using J6 = Mat6x7<double>;

const Model<double> kModel = makeLwr4Model<double>();

// Point p_body on `body` in the base frame (from FK).
V3 pointWorld(const Data<double>& d, int body, const V3& p_body) {
  return d.body_pose[body].p + d.body_pose[body].R * p_body;
}

TEST(ModelKinematics, ZeroConfigurationIsTheStackOfJointOffsets) {
  Data<double> d;
  ASSERT_EQ(forwardKinematics(kModel, d, V7::Zero()), Status::kOk);
  double z = 0.0;
  for (int j = 0; j < kDof; ++j) {
    z += robot_params::joints[j].origin_xyz_m[2];
    EXPECT_NEAR(d.body_pose[j + 1].p.z(), z, 1e-15);
    EXPECT_NEAR(d.body_pose[j + 1].p.head<2>().norm(), 0.0, 1e-15);
    EXPECT_TRUE(d.body_pose[j + 1].R.isApprox(Mat3<double>::Identity(), 1e-15));
  }
  EXPECT_NEAR(d.ee_pose.p.z(), 1.1785, 1e-12);  // 0.102+0.2085+0.1915+0.2085+0.1915+0.1985+0.078
}

TEST(ModelKinematics, RotationsStayOrthonormal) {
  StateSampler s(1);
  Data<double> d;
  for (int n = 0; n < 200; ++n) {
    ASSERT_EQ(forwardKinematics(kModel, d, s.q(kModel)), Status::kOk);
    for (int k = 0; k < kNumBodies; ++k) {
      const Mat3<double>& R = d.body_pose[k].R;
      EXPECT_LT((R.transpose() * R - Mat3<double>::Identity()).norm(), 1e-14);
      EXPECT_NEAR(R.determinant(), 1.0, 1e-14);
    }
  }
}

// Jacobian of points on every body vs central differences of the FK (position and
// rotation: w = vee(dR/dq R^T)).
TEST(ModelKinematics, PointJacobianMatchesFiniteDifferences) {
  StateSampler s(2);
  Data<double> d, dp, dm;
  const double h = 1e-6;
  double worst = 0.0;
  for (int n = 0; n < 200; ++n) {
    const V7 q = s.q(kModel);
    const int body = n % kNumBodies;
    const V3 p_body(s.uniform(-0.1, 0.1), s.uniform(-0.1, 0.1), s.uniform(-0.1, 0.2));
    ASSERT_EQ(forwardKinematics(kModel, d, q), Status::kOk);
    J6 J;
    ASSERT_EQ(pointJacobian(kModel, d, body, p_body, J), Status::kOk);
    J6 Jfd;
    for (int j = 0; j < kDof; ++j) {
      V7 qp = q, qm = q;
      qp(j) += h;
      qm(j) -= h;
      ASSERT_EQ(forwardKinematics(kModel, dp, qp), Status::kOk);
      ASSERT_EQ(forwardKinematics(kModel, dm, qm), Status::kOk);
      Jfd.block<3, 1>(0, j) =
          (pointWorld(dp, body, p_body) - pointWorld(dm, body, p_body)) / (2 * h);
      const Mat3<double> W =
          (dp.body_pose[body].R - dm.body_pose[body].R) / (2 * h) * d.body_pose[body].R.transpose();
      Jfd.block<3, 1>(3, j) = V3(W(2, 1), W(0, 2), W(1, 0));
    }
    worst = std::max(worst, relErr(J, Jfd));
  }
  std::printf("max |J - J_fd| rel = %.3g\n", worst);
  EXPECT_LT(worst, 1e-8);
}

// pointLinearJacobian is the linear rows of pointJacobian with the same operations (the
// whole-arm replays rely on the same bits), writing every column of an output full of NaN.
TEST(ModelKinematics, LinearPointJacobianIsTheLinearRowsOfThePointJacobian) {
  StateSampler s(5);
  Data<double> d;
  for (int n = 0; n < 200; ++n) {
    const V7 q = s.q(kModel);
    const int body = n % kNumBodies;
    const V3 p_body(s.uniform(-0.1, 0.1), s.uniform(-0.1, 0.1), s.uniform(-0.1, 0.2));
    ASSERT_EQ(forwardKinematics(kModel, d, q), Status::kOk);
    J6 J;
    ASSERT_EQ(pointJacobian(kModel, d, body, p_body, J), Status::kOk);
    Mat3x7<double> J_v = Mat3x7<double>::Constant(std::nan(""));
    ASSERT_EQ(pointLinearJacobian(kModel, d, body, p_body, J_v), Status::kOk);
    const Mat3x7<double> expected = J.topRows<3>();
    EXPECT_EQ(J_v, expected) << "body " << body;
  }
  Mat3x7<double> J_v;
  EXPECT_EQ(pointLinearJacobian(kModel, d, -1, V3::Zero(), J_v), Status::kInvalidArgument);
  EXPECT_EQ(pointLinearJacobian(kModel, d, 8, V3::Zero(), J_v), Status::kInvalidArgument);
  EXPECT_EQ(pointLinearJacobian(kModel, d, 3, V3(std::nan(""), 0, 0), J_v),
            Status::kNonFiniteInput);
}

// J̇q̇ at a point = d/dt (J(q + t q̇) q̇) at t = 0 (q̈ = 0), central differences; checked for
// the classical recursion (pointJdotQdot, every body) and the spatial one (updateModel).
TEST(ModelKinematics, JdotQdotMatchesFiniteDifferenceOfJqdAlongQd) {
  StateSampler s(3);
  Data<double> d, dp, dm;
  const double h = 1e-6;
  double worst_point = 0.0, worst_update = 0.0, worst_cross = 0.0;
  for (int n = 0; n < 300; ++n) {
    const V7 q = s.q(kModel);
    const V7 qd = s.qd(kModel);
    const int body = 1 + n % kDof;
    const V3 p_body(s.uniform(-0.1, 0.1), s.uniform(-0.1, 0.1), s.uniform(-0.1, 0.2));
    ASSERT_EQ(forwardKinematics(kModel, d, q), Status::kOk);
    V6 jd;
    ASSERT_EQ(pointJdotQdot(kModel, d, body, p_body, qd, jd), Status::kOk);
    ASSERT_EQ(forwardKinematics(kModel, dp, V7(q + h * qd)), Status::kOk);
    ASSERT_EQ(forwardKinematics(kModel, dm, V7(q - h * qd)), Status::kOk);
    J6 Jp, Jm;
    ASSERT_EQ(pointJacobian(kModel, dp, body, p_body, Jp), Status::kOk);
    ASSERT_EQ(pointJacobian(kModel, dm, body, p_body, Jm), Status::kOk);
    const V6 fd = (Jp * qd - Jm * qd) / (2 * h);
    worst_point = std::max(worst_point, relErr(jd, fd));

    // Tool offset exercised on the end-effector path.
    Model<double> mt = kModel;
    mt.tool_offset_m = p_body;
    Data<double> du;
    ASSERT_EQ(updateModel(mt, du, q, qd), Status::kOk);
    ASSERT_EQ(pointJacobian(mt, dp, kDof, p_body, Jp), Status::kOk);
    ASSERT_EQ(pointJacobian(mt, dm, kDof, p_body, Jm), Status::kOk);
    const V6 fd_ee = (Jp * qd - Jm * qd) / (2 * h);
    worst_update = std::max(worst_update, relErr(du.Jdot_qd_ee, fd_ee));
    V6 jd_ee;
    ASSERT_EQ(pointJdotQdot(mt, du, kDof, p_body, qd, jd_ee), Status::kOk);
    worst_cross = std::max(worst_cross, relErr(du.Jdot_qd_ee, jd_ee));
  }
  std::printf(
      "max rel err: pointJdotQdot vs FD %.3g, updateModel vs FD %.3g, spatial vs classical %.3g\n",
      worst_point, worst_update, worst_cross);
  EXPECT_LT(worst_point, 1e-7);
  EXPECT_LT(worst_update, 1e-7);
  EXPECT_LT(worst_cross, 1e-12);
}

TEST(ModelKinematics, EndEffectorJacobianWithToolOffsetIsThePointJacobian) {
  StateSampler s(4);
  Model<double> mt = kModel;
  mt.tool_offset_m = V3(0.01, -0.02, 0.15);
  Data<double> d;
  for (int n = 0; n < 100; ++n) {
    ASSERT_EQ(updateModel(mt, d, s.q(mt), s.qd(mt)), Status::kOk);
    J6 J;
    ASSERT_EQ(pointJacobian(mt, d, kDof, mt.tool_offset_m, J), Status::kOk);
    EXPECT_LT(relErr(d.J_ee, J), 1e-15);
    EXPECT_LT((d.ee_pose.p - pointWorld(d, kDof, mt.tool_offset_m)).norm(), 1e-15);
  }
}

TEST(ModelDynamics, MassMatrixIsSymmetricPositiveDefinite) {
  StateSampler s(5);
  Data<double> d;
  double min_eig = 1e9;
  for (int n = 0; n < 500; ++n) {
    ASSERT_EQ(computeMassMatrix(kModel, d, s.q(kModel)), Status::kOk);
    EXPECT_EQ((d.M - d.M.transpose()).cwiseAbs().maxCoeff(), 0.0);
    Eigen::SelfAdjointEigenSolver<M7> es(d.M);
    min_eig = std::min(min_eig, es.eigenvalues().minCoeff());
    EXPECT_GT(es.eigenvalues().minCoeff(), 0.0);
  }
  std::printf("min eigenvalue of M over samples: %.4g kg m^2\n", min_eig);
}

// CRBA (composites) vs RNEA (recursion of accelerations): M e_i = rnea(q, 0, e_i) - g;
// composite gravity vs RNEA(q, 0, 0); b vs RNEA(q, qd, 0). Two different algorithms.
TEST(ModelDynamics, CrbaAndCompositeGravityAgreeWithRnea) {
  StateSampler s(6);
  Data<double> d, dr;
  double w_m = 0, w_g = 0, w_b = 0, w_tau = 0;
  for (int n = 0; n < 500; ++n) {
    const V7 q = s.q(kModel), qd = s.qd(kModel), qdd = s.qdd(10.0);
    ASSERT_EQ(updateModel(kModel, d, q, qd), Status::kOk);
    V7 g_rnea;
    ASSERT_EQ(rnea(kModel, dr, q, V7::Zero(), V7::Zero(), g_rnea), Status::kOk);
    w_g = std::max(w_g, relErr(d.g, g_rnea));
    M7 M_rnea;
    for (int i = 0; i < kDof; ++i) {
      V7 tau;
      ASSERT_EQ(rnea(kModel, dr, q, V7::Zero(), V7(V7::Unit(i)), tau), Status::kOk);
      M_rnea.col(i) = tau - g_rnea;
    }
    w_m = std::max(w_m, relErr(d.M, M_rnea));
    ASSERT_EQ(nonLinearEffects(kModel, dr, q, qd), Status::kOk);
    w_b = std::max(w_b, relErr(d.b, dr.b));
    V7 tau;
    ASSERT_EQ(rnea(kModel, dr, q, qd, qdd, tau), Status::kOk);
    w_tau = std::max(w_tau, relErr(tau, V7(d.M * qdd + d.b)));
    // The separate entry points give the same numbers as the one-pass update.
    ASSERT_EQ(computeMassMatrix(kModel, dr, q), Status::kOk);
    EXPECT_LT(relErr(dr.M, d.M), 1e-14);
    ASSERT_EQ(computeGravity(kModel, dr, q), Status::kOk);
    EXPECT_LT(relErr(dr.g, d.g), 1e-14);
  }
  std::printf("CRBA vs RNEA: M %.3g, g %.3g, b %.3g, tau %.3g\n", w_m, w_g, w_b, w_tau);
  EXPECT_LT(w_m, 1e-12);
  EXPECT_LT(w_g, 1e-12);
  EXPECT_LT(w_b, 1e-12);
  EXPECT_LT(w_tau, 1e-12);
}

// g = dV/dq with V = -sum_k m_k gravity . c_k (c_k from FK and the COMs), central differences.
TEST(ModelDynamics, GravityIsTheGradientOfThePotential) {
  auto potential = [](const V7& q) {
    Data<double> d;
    EXPECT_EQ(forwardKinematics(kModel, d, q), Status::kOk);
    double V = 0.0;
    for (int j = 0; j < kDof; ++j) {
      const V3 c = pointWorld(d, j + 1, kModel.com_m[j]);
      V -= kModel.mass_kg[j] * kModel.gravity_m_s2.dot(c);
    }
    return V;
  };
  StateSampler s(7);
  Data<double> d;
  double worst = 0.0;
  const double h = 1e-6;
  for (int n = 0; n < 200; ++n) {
    const V7 q = s.q(kModel);
    ASSERT_EQ(computeGravity(kModel, d, q), Status::kOk);
    V7 fd;
    for (int j = 0; j < kDof; ++j) {
      V7 qp = q, qm = q;
      qp(j) += h;
      qm(j) -= h;
      fd(j) = (potential(qp) - potential(qm)) / (2 * h);
    }
    worst = std::max(worst, relErr(d.g, fd));
  }
  std::printf("max |g - dV/dq| rel = %.3g\n", worst);
  EXPECT_LT(worst, 1e-7);
}

// Power balance d/dt(1/2 q̇'Mq̇) = q̇'(tau - g) along a simulated motion: forward dynamics
// q̈ = M^{-1}(tau - b) by RK4 (small step), the work integral W = ∫ q̇'(tau - g) dt integrated
// with the state. T(t1) - T(t0) = W(t1) only if q̇'(Ṁ/2 - C)q̇ = 0 and M^{-1}, g are right.
// tau = 0.7 g(q) - D q̇ + sinusoids keeps the motion lively but bounded (the distal links are
// very light, free fall would spin them up without limit).
TEST(ModelDynamics, PowerBalanceAlongSimulatedMotion) {
  struct St {
    V7 q, qd;
    double W;
  };
  const V7 tau_amp = (V7() << 6, 6, 2, 2, 0.5, 0.2, 0.02).finished();
  const V7 damping = (V7() << 1, 1, 0.3, 0.3, 0.05, 0.02, 0.002).finished();
  Data<double> d;
  auto deriv = [&](double t, const St& x, St& dx) {
    EXPECT_EQ(updateModel(kModel, d, x.q, x.qd), Status::kOk);
    V7 tau = 0.7 * d.g - damping.cwiseProduct(x.qd);
    for (int j = 0; j < kDof; ++j) tau(j) += tau_amp(j) * std::sin(3.0 * t + j);
    V7 qdd;
    solveMassMatrix(d, V7(tau - d.b), qdd);
    dx.q = x.qd;
    dx.qd = qdd;
    dx.W = x.qd.dot(tau - d.g);
  };
  auto kinetic = [&](const St& x) {
    EXPECT_EQ(computeMassMatrix(kModel, d, x.q), Status::kOk);
    return 0.5 * x.qd.dot(d.M * x.qd);
  };
  StateSampler s(8);
  for (int trial = 0; trial < 3; ++trial) {
    St x{s.q(kModel) * 0.5, s.qd(kModel) * 0.3, 0.0};
    const double T0 = kinetic(x);
    const double dt = 1e-4;
    double work_abs = 0.0, qd_max = 0.0;
    for (int k = 0; k < 5000; ++k) {  // 0.5 s
      const double t = k * dt;
      St k1, k2, k3, k4, y;
      deriv(t, x, k1);
      y = {x.q + 0.5 * dt * k1.q, x.qd + 0.5 * dt * k1.qd, x.W + 0.5 * dt * k1.W};
      deriv(t + 0.5 * dt, y, k2);
      y = {x.q + 0.5 * dt * k2.q, x.qd + 0.5 * dt * k2.qd, x.W + 0.5 * dt * k2.W};
      deriv(t + 0.5 * dt, y, k3);
      y = {x.q + dt * k3.q, x.qd + dt * k3.qd, x.W + dt * k3.W};
      deriv(t + dt, y, k4);
      x.q += dt / 6 * (k1.q + 2 * k2.q + 2 * k3.q + k4.q);
      x.qd += dt / 6 * (k1.qd + 2 * k2.qd + 2 * k3.qd + k4.qd);
      x.W += dt / 6 * (k1.W + 2 * k2.W + 2 * k3.W + k4.W);
      work_abs += std::abs(k1.W) * dt;
      qd_max = std::max(qd_max, x.qd.cwiseAbs().maxCoeff());
    }
    const double dT = kinetic(x) - T0;
    const double err = std::abs(dT - x.W) / std::max(1.0, work_abs);
    std::printf(
        "trial %d: dT = %.6f J, W = %.6f J, int|P| = %.3f J, max|qd| = %.2f rad/s, "
        "|dT - W|/max(1, int|P|) = %.3g\n",
        trial, dT, x.W, work_abs, qd_max, err);
    EXPECT_GT(work_abs, 1.0);  // the check is not vacuous
    EXPECT_LT(err, 1e-8);
  }
}

TEST(ModelDynamics, CholeskySolveAndEquivalentMassMatchDenseEigen) {
  StateSampler s(9);
  Data<double> d;
  double w_l = 0, w_s = 0, w_m = 0;
  for (int n = 0; n < 500; ++n) {
    ASSERT_EQ(updateModel(kModel, d, s.q(kModel), s.qd(kModel)), Status::kOk);
    ASSERT_TRUE(d.cholesky_ok);
    EXPECT_EQ(d.L.triangularView<Eigen::StrictlyUpper>().toDenseMatrix().cwiseAbs().maxCoeff(),
              0.0);
    w_l = std::max(w_l, relErr(M7(d.L * d.L.transpose()), d.M));
    const V7 rhs = s.qdd(50.0);
    V7 x;
    solveMassMatrix(d, rhs, x);
    const M7 Minv = d.M.inverse();  // dense LU, independent of L
    w_s = std::max(w_s, relErr(x, V7(Minv * rhs)));
    const V3 nrm = V3(s.uniform(-1, 1), s.uniform(-1, 1), s.uniform(-1, 1)).normalized();
    const Row7<double> Jc = nrm.transpose() * d.J_ee.topRows<3>();
    double m_eq = -1;
    ASSERT_EQ(equivalentMass(d, Jc, m_eq), Status::kOk);
    const double ref = 1.0 / (Jc * Minv * Jc.transpose())(0, 0);
    w_m = std::max(w_m, std::abs(m_eq - ref) / ref);
  }
  std::printf("LL'-M %.3g, solve %.3g, m_eq %.3g\n", w_l, w_s, w_m);
  EXPECT_LT(w_l, 1e-14);
  EXPECT_LT(w_s, 1e-10);
  EXPECT_LT(w_m, 1e-10);
}

TEST(ModelDynamics, CholeskyRejectsNonPositiveDefiniteAndNonFiniteMatrices) {
  Data<double> d;
  ASSERT_EQ(updateModel(kModel, d, V7::Constant(0.3), V7::Zero()), Status::kOk);
  const M7 L_good = d.L;
  const M7 M_good = d.M;
  auto expect_rejected = [&](const M7& M) {
    d.M = M;
    d.L = L_good;
    d.cholesky_ok = true;
    EXPECT_EQ(choleskyFactor(d), Status::kNotPositiveDefinite);
    EXPECT_FALSE(d.cholesky_ok);
    EXPECT_EQ(d.L, L_good);  // untouched
    double m_eq = 42.0;
    EXPECT_EQ(equivalentMass(d, Row7<double>::Ones(), m_eq), Status::kNotPositiveDefinite);
    EXPECT_EQ(m_eq, 42.0);
    V7 x = V7::Constant(7.0);
    solveMassMatrix(d, V7::Ones(), x);
    EXPECT_EQ(x, V7::Zero());
  };
  M7 M = M_good;
  M(3, 3) = -1.0;  // negative pivot
  expect_rejected(M);
  M = -M7::Identity();
  expect_rejected(M);
  M = M7::Zero();  // zero pivot
  expect_rejected(M);
  M = M7::Ones();  // PSD, rank 1: second pivot is 0
  expect_rejected(M);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  for (int i = 0; i < kDof; ++i) {
    for (int j = 0; j <= i; ++j) {
      M = M_good;
      M(i, j) = nan;
      M(j, i) = nan;
      expect_rejected(M);
      M(i, j) = inf;
      M(j, i) = inf;
      expect_rejected(M);
    }
  }
  d.M = M_good;
  EXPECT_EQ(choleskyFactor(d), Status::kOk);
  EXPECT_TRUE(d.cholesky_ok);
}

TEST(ModelDynamics, EquivalentMassStatuses) {
  Data<double> d;
  ASSERT_EQ(updateModel(kModel, d, V7::Constant(0.2), V7::Zero()), Status::kOk);
  double m_eq = 3.0;
  EXPECT_EQ(equivalentMass(d, Row7<double>::Zero(), m_eq), Status::kOutOfRange);
  EXPECT_EQ(m_eq, 3.0);
  Row7<double> Jc = Row7<double>::Ones();
  Jc(2) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(equivalentMass(d, Jc, m_eq), Status::kNonFiniteInput);
  EXPECT_EQ(m_eq, 3.0);
}

void expectDataEqual(const Data<double>& a, const Data<double>& b) {
  for (int k = 0; k < kNumBodies; ++k) {
    EXPECT_EQ(a.body_pose[k].R, b.body_pose[k].R);
    EXPECT_EQ(a.body_pose[k].p, b.body_pose[k].p);
  }
  EXPECT_EQ(a.M, b.M);
  EXPECT_EQ(a.L, b.L);
  EXPECT_EQ(a.b, b.b);
  EXPECT_EQ(a.g, b.g);
  EXPECT_EQ(a.ee_pose.R, b.ee_pose.R);
  EXPECT_EQ(a.ee_pose.p, b.ee_pose.p);
  EXPECT_EQ(a.J_ee, b.J_ee);
  EXPECT_EQ(a.Jdot_qd_ee, b.Jdot_qd_ee);
  EXPECT_EQ(a.cholesky_ok, b.cholesky_ok);
}

TEST(ModelStatus, NonFiniteAndOutOfRangeInputsAreRejectedAndDataIsUntouched) {
  Data<double> d;
  const V7 q0 = V7::Constant(0.1), qd0 = V7::Constant(0.2);
  ASSERT_EQ(updateModel(kModel, d, q0, qd0), Status::kOk);
  const Data<double> ref = d;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  V7 tau = V7::Constant(5.0);
  for (int j = 0; j < kDof; ++j) {
    for (double bad : {nan, inf, -inf}) {
      V7 q = q0, qd = qd0;
      q(j) = bad;
      qd(j) = bad;
      EXPECT_EQ(updateModel(kModel, d, q, qd0), Status::kNonFiniteInput);
      EXPECT_EQ(updateModel(kModel, d, q0, qd), Status::kNonFiniteInput);
      EXPECT_EQ(forwardKinematics(kModel, d, q), Status::kNonFiniteInput);
      EXPECT_EQ(computeMassMatrix(kModel, d, q), Status::kNonFiniteInput);
      EXPECT_EQ(computeGravity(kModel, d, q), Status::kNonFiniteInput);
      EXPECT_EQ(nonLinearEffects(kModel, d, q, qd0), Status::kNonFiniteInput);
      EXPECT_EQ(nonLinearEffects(kModel, d, q0, qd), Status::kNonFiniteInput);
      EXPECT_EQ(rnea(kModel, d, q0, qd0, qd, tau), Status::kNonFiniteInput);
      EXPECT_EQ(rnea(kModel, d, q, qd0, qd0, tau), Status::kNonFiniteInput);
      V6 out = V6::Constant(1.0);
      EXPECT_EQ(pointJdotQdot(kModel, d, 7, V3::Zero(), qd, out), Status::kNonFiniteInput);
      EXPECT_EQ(out, V6::Constant(1.0));
      J6 J = J6::Constant(1.0);
      EXPECT_EQ(pointJacobian(kModel, d, 7, V3(bad, 0, 0), J), Status::kNonFiniteInput);
      EXPECT_EQ(J, J6::Constant(1.0));
      // Finite but absurd values: kOutOfRange (keeps every output finite).
      q = q0;
      qd = qd0;
      q(j) = 1e6;
      qd(j) = 1e200;
      EXPECT_EQ(updateModel(kModel, d, q, qd0), Status::kOutOfRange);
      EXPECT_EQ(updateModel(kModel, d, q0, qd), Status::kOutOfRange);
    }
  }
  EXPECT_EQ(tau, V7::Constant(5.0));
  expectDataEqual(d, ref);
  J6 J;
  EXPECT_EQ(pointJacobian(kModel, d, -1, V3::Zero(), J), Status::kInvalidArgument);
  EXPECT_EQ(pointJacobian(kModel, d, 8, V3::Zero(), J), Status::kInvalidArgument);
  V6 out;
  EXPECT_EQ(pointJdotQdot(kModel, d, 8, V3::Zero(), qd0, out), Status::kInvalidArgument);
  Model<double> bad_model = kModel;
  bad_model.ee_body = 9;
  EXPECT_EQ(updateModel(bad_model, d, q0, qd0), Status::kInvalidArgument);
  expectDataEqual(d, ref);
  // Every output of a successful update is finite at the velocity limits.
  ASSERT_EQ(updateModel(kModel, d, kModel.q_max_rad, kModel.qd_max_rad_s), Status::kOk);
  EXPECT_TRUE(d.M.allFinite() && d.L.allFinite() && d.b.allFinite() && d.J_ee.allFinite() &&
              d.Jdot_qd_ee.allFinite());
}

TEST(ModelStatus, Body0IsFixed) {
  Data<double> d;
  ASSERT_EQ(forwardKinematics(kModel, d, V7::Constant(0.4)), Status::kOk);
  J6 J;
  ASSERT_EQ(pointJacobian(kModel, d, 0, V3(0.1, 0, 0), J), Status::kOk);
  EXPECT_EQ(J, J6::Zero());
  V6 a;
  ASSERT_EQ(pointJdotQdot(kModel, d, 0, V3(0.1, 0, 0), V7::Ones(), a), Status::kOk);
  EXPECT_EQ(a, V6::Zero());
}

}  // namespace
}  // namespace lwr
