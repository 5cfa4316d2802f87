// Task (eq. 10, 11, 16): acceleration vs hand computation, QP objective vs the cost.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <random>

#include "control_test_helpers.hpp"
#include "lwr/control/task.hpp"

using namespace lwr;
using namespace lwr::control;

TEST(Task, OrientationErrorOfAKnownRotation) {
  Pose<double> des, act;
  const double phi = 0.3;
  des.R = test::rotZ(phi);
  const Vec6<double> e = poseError(des, act);
  // Hand computation: r1 x r1* = (0,0,sin phi), r2 x r2* = (0,0,sin phi), r3 x r3* = 0.
  EXPECT_NEAR(e(3), 0.0, 1e-15);
  EXPECT_NEAR(e(4), 0.0, 1e-15);
  EXPECT_NEAR(e(5), std::sin(phi), 1e-15);
  // Small rotation about an arbitrary axis in a rotated frame: e_o ~ rotation vector.
  const Vec3<double> axis = Vec3<double>(1, -2, 0.5).normalized();
  act.R = test::rotX(0.7) * test::rotY(-0.4);
  des.R = Eigen::AngleAxis<double>(1e-4, axis).toRotationMatrix() * act.R;
  const Vec6<double> e2 = poseError(des, act);
  EXPECT_LT((e2.tail<3>() - 1e-4 * axis).norm(), 1e-11);
}

TEST(Task, AccelerationMatchesHandComputation) {
  TrajectorySample ref;
  ref.pose.p = Vec3<double>(0.5, 0.1, 0.4);
  ref.pose.R = test::rotZ(0.2);
  ref.velocity << 0.1, -0.2, 0.3, 0.0, 0.1, -0.1;
  ref.acceleration << 1.0, 0.5, -0.5, 0.2, -0.3, 0.1;
  Pose<double> act;
  act.p = Vec3<double>(0.49, 0.12, 0.4);
  Vec6<double> xdot;
  xdot << 0.05, -0.1, 0.2, 0.01, 0.0, 0.0;
  TaskGains g;
  g.kp << 100, 200, 300, 40, 50, 60;
  g.kd << 20, 30, 40, 5, 6, 7;
  Vec6<double> xdd;
  ASSERT_EQ(taskAcceleration(ref, act, xdot, g, xdd), Status::kOk);
  // By hand: e = (0.01, -0.02, 0, 0, 0, sin 0.2).
  const double s = std::sin(0.2);
  EXPECT_NEAR(xdd(0), 1.0 + 20 * (0.1 - 0.05) + 100 * 0.01, 1e-12);
  EXPECT_NEAR(xdd(1), 0.5 + 30 * (-0.2 + 0.1) + 200 * (-0.02), 1e-12);
  EXPECT_NEAR(xdd(2), -0.5 + 40 * (0.3 - 0.2), 1e-12);
  EXPECT_NEAR(xdd(3), 0.2 + 5 * (0.0 - 0.01), 1e-12);
  EXPECT_NEAR(xdd(4), -0.3 + 6 * 0.1, 1e-12);
  EXPECT_NEAR(xdd(5), 0.1 + 7 * (-0.1) + 60 * s, 1e-12);
}

TEST(Task, QpObjectiveEqualsTheCostOfEq16) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 50; ++trial) {
    const Mat7<double> M = test::randomSpd(rng);
    const Mat7<double> Minv = M.inverse();
    const Mat6x7<double> J = test::randomMatrix<6, 7>(rng);
    const Vec7<double> b = test::randomMatrix<7, 1>(rng, 20.0);
    const Vec6<double> jdqd = test::randomMatrix<6, 1>(rng);
    const Vec6<double> xdd = test::randomMatrix<6, 1>(rng, 5.0);
    const Vec6<double> Qt = test::randomMatrix<6, 1>(rng).cwiseAbs() + Vec6<double>::Constant(0.1);
    const Vec7<double> Qr = test::randomMatrix<7, 1>(rng).cwiseAbs() + Vec7<double>::Constant(0.1);
    const Vec7<double> tref = test::randomMatrix<7, 1>(rng, 10.0);
    const double eps = 1e-3;
    Mat7<double> H;
    Vec7<double> f;
    test::DynamicsStorage dyn;
    dyn.Minv = Minv;
    dyn.J = J;
    dyn.b = b;
    dyn.Jdot_qd = jdqd;
    TaskWeights w;
    w.Qt = Qt;
    w.epsilon = eps;
    w.Qr = Qr;
    ASSERT_EQ(taskCost(dyn.view(), w, xdd, tref, H, f), Status::kOk);
    EXPECT_LT((H - H.transpose()).norm(), 1e-12);
    auto cost = [&](const Vec7<double>& tau) {
      const Vec6<double> g = xdd - (J * M.ldlt().solve(tau - b) + jdqd);  // independent M^-1
      const Vec7<double> r = tau - tref;
      return g.dot(Qt.asDiagonal() * g) + eps * r.dot(Qr.asDiagonal() * r);
    };
    auto quad = [&](const Vec7<double>& tau) { return 0.5 * tau.dot(H * tau) + f.dot(tau); };
    const Vec7<double> t1 = test::randomMatrix<7, 1>(rng, 50.0);
    const Vec7<double> t2 = test::randomMatrix<7, 1>(rng, 50.0);
    const double scale = 1.0 + std::fabs(cost(t1)) + std::fabs(cost(t2));
    EXPECT_NEAR(cost(t1) - cost(t2), quad(t1) - quad(t2), 1e-9 * scale);
  }
}

TEST(Task, UnconstrainedMinimiserAchievesTheTaskAcceleration) {
  std::mt19937 rng(11);
  const Mat7<double> M = test::randomSpd(rng);
  const Mat7<double> Minv = M.inverse();
  const Mat6x7<double> J = test::randomMatrix<6, 7>(rng);
  const Vec7<double> b = test::randomMatrix<7, 1>(rng, 20.0);
  const Vec6<double> jdqd = test::randomMatrix<6, 1>(rng);
  const Vec6<double> xdd = test::randomMatrix<6, 1>(rng, 5.0);
  Mat7<double> H;
  Vec7<double> f;
  test::DynamicsStorage dyn;
  dyn.Minv = Minv;
  dyn.J = J;
  dyn.b = b;
  dyn.Jdot_qd = jdqd;
  TaskWeights w;
  w.Qt = Vec6<double>::Ones();
  w.epsilon = 1e-10;
  w.Qr = Vec7<double>::Ones();
  ASSERT_EQ(taskCost(dyn.view(), w, xdd, Vec7<double>::Zero(), H, f), Status::kOk);
  const Vec7<double> tau = H.ldlt().solve(-f);
  EXPECT_LT(taskResidual(dyn.view(), xdd, tau).norm(), 1e-5);
}
