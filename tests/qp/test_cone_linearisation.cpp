// Unit tests of the cone modules (lwr/qp/cone_rounds.hpp, lwr/qp/cone_multiplier.hpp):
// the supporting half-space, the curvature term of the SQP rounds and the pieces of the
// c = 0 multiplier search, reached directly.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <random>

#include "lwr/qp/cone_multiplier.hpp"
#include "lwr/qp/cone_rounds.hpp"
#include "lwr/qp/solver.hpp"

namespace {

constexpr int kN = 3, kM = 1, kNC = 1, kCD = 3;
using P = lwr::qp::Problem<kN, kM, kNC, kCD>;
using W = lwr::qp::Workspace<kN, kM, kNC, kCD>;
using Vec = Eigen::Matrix<double, kN, 1>;
using Mat = Eigen::Matrix<double, kN, kN>;
namespace d = lwr::qp::detail;

// ||F x + g|| <= c^T x + d with F = diag(1, 2, 0.5), g = (0.1, -0.2, 0.3), c = (0, 0, 1).
P coneProblem() {
  P p;
  auto& cn = p.cones[0];
  cn.enabled = true;
  cn.F.diagonal() << 1.0, 2.0, 0.5;
  cn.g << 0.1, -0.2, 0.3;
  cn.c << 0.0, 0.0, 1.0;
  cn.d = 0.5;
  return p;
}

bool inCone(const P& p, const Vec& x) {
  const auto& cn = p.cones[0];
  return (cn.F * x + cn.g).norm() <= cn.c.dot(x) + cn.d;
}

TEST(ConeLinearisation, HalfSpaceSupportsTheConeAndIsTightOnItsSurface) {
  const P p = coneProblem();
  W ws;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (int t = 0; t < 200; ++t) {
    ws.cone.xk = Vec(u(rng), u(rng), u(rng));
    ws.cons.cut_on[0] = true;
    d::setCut(p, ws, 0);
    ASSERT_TRUE(ws.cons.cut_on[0]);
    EXPECT_NEAR(ws.cons.cut_norm[0], ws.cons.cut_n[0].norm(), 1e-15);
    // The half-space value at x_k is -h(x_k): tight exactly where x_k is on the surface.
    const auto& cn = p.cones[0];
    const double h = (cn.F * ws.cone.xk + cn.g).norm() - cn.c.dot(ws.cone.xk) - cn.d;
    EXPECT_NEAR(ws.cons.cut_n[0].dot(ws.cone.xk) - ws.cons.cut_b[0], -h, 1e-12);
    for (int s = 0; s < 20; ++s) {
      const Vec y(u(rng), u(rng), u(rng));
      if (inCone(p, y)) {
        EXPECT_GE(ws.cons.cut_n[0].dot(y) - ws.cons.cut_b[0], -1e-12);
      }
    }
  }
}

TEST(ConeLinearisation, ViolationIsScaledByTheGradientNorm) {
  const P p = coneProblem();
  const Vec x(1.0, 1.0, 0.0);
  Vec n;
  Eigen::Matrix<double, kCD, 1> dir;
  const double v = d::coneViolation(p, 0, x, &n, &dir);
  const auto& cn = p.cones[0];
  const Eigen::Matrix<double, kCD, 1> w = cn.F * x + cn.g;
  EXPECT_NEAR(dir.norm(), 1.0, 1e-15);
  EXPECT_LE((n - (cn.c - cn.F.transpose() * (w / w.norm()))).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_NEAR(v, (w.norm() - cn.d) / n.norm(), 1e-15);
}

// H_k - H = mu F^T (I - u u^T) F / radius: symmetric PSD, F^{-1} u in its null space, and
// f_k = f - (H_k - H) x_k.
TEST(ConeLinearisation, CurvatureTermIsTheConeHessian) {
  const P p = coneProblem();
  W ws;
  ws.cons.cut_on[0] = true;
  ws.cone.mu[0] = 2.0;
  ws.cone.xk = Vec(1.0, -1.0, 2.0);
  ASSERT_TRUE(d::buildCurvedHessian(p, ws));
  const Mat Hc = ws.cone.Hk - p.H;
  const auto& cn = p.cones[0];
  const Eigen::Matrix<double, kCD, 1> w = cn.F * ws.cone.xk + cn.g;
  const Eigen::Matrix<double, kCD, 1> uu = w / w.norm();
  const double rad = cn.c.dot(ws.cone.xk) + cn.d;  // 2.5 < ||w||: the radius is used
  ASSERT_LT(rad, w.norm());
  const Mat expected =
      2.0 / rad * (cn.F.transpose() * (Eigen::Matrix3d::Identity() - uu * uu.transpose()) * cn.F);
  EXPECT_LE((Hc - expected).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LE((Hc * (cn.F.inverse() * uu)).norm(), 1e-12);
  EXPECT_GE(Eigen::SelfAdjointEigenSolver<Mat>(Hc).eigenvalues().minCoeff(), -1e-12);
  EXPECT_LE((ws.cone.fk - (p.f - Hc * ws.cone.xk)).cwiseAbs().maxCoeff(), 1e-12);
  ws.cone.mu[0] = 0.0;  // no multiplier: no curvature
  EXPECT_FALSE(d::buildCurvedHessian(p, ws));
}

TEST(ConeMultiplier, NuHessianAddsTheSquaredCone) {
  P p = coneProblem();
  p.cones[0].c.setZero();
  W ws;
  d::NuSearch<kN, kNC> search;
  d::startNuSearch(p, ws, false, search);  // keeps F^T F and F^T g for the rounds
  ws.cone.nu[0] = 0.25;
  d::buildNuHessian(p, ws);
  const auto& cn = p.cones[0];
  EXPECT_LE((ws.cone.Hk - (p.H + 0.5 * cn.F.transpose() * cn.F)).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LE((ws.cone.fk - (p.f + 0.5 * cn.F.transpose() * cn.g)).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(ConeMultiplier, SafeguardBisectsAClosedBracketAndGrowsAnOpenOne) {
  d::NuSearch<kN, kNC> s;
  s.hscale = 1.0;
  s.ftf[0] = 1.0;
  s.lo[0] = 1.0;
  s.hi[0] = 3.0;
  EXPECT_EQ((d::safeguardedNu<kN, kNC>(s, 0, 2.0, 2.5, true)), 2.5);  // inside: Newton
  EXPECT_EQ((d::safeguardedNu<kN, kNC>(s, 0, 2.0, 7.0, true)), 2.0);  // outside: bisection
  s.hi[0] = lwr::qp::kInf;
  EXPECT_EQ((d::safeguardedNu<kN, kNC>(s, 0, 2.0, -lwr::qp::kInf, true)), 8.0);  // growth x4
  EXPECT_EQ((d::safeguardedNu<kN, kNC>(s, 0, 0.0, -lwr::qp::kInf, true)), 0.5);  // seed
}

TEST(ConeMultiplier, SmallSolveUsesOnlyTheRowsInPlay) {
  double a[2][2] = {{2.0, 1.0}, {1.0, 3.0}};
  double b[2] = {3.0, 5.0};
  const bool both[2] = {true, true};
  ASSERT_TRUE(d::smallSolve<2>(a, b, both));
  EXPECT_NEAR(b[0], 0.8, 1e-15);
  EXPECT_NEAR(b[1], 1.4, 1e-15);
  double a2[2][2] = {{2.0, 1.0}, {1.0, 3.0}};
  double b2[2] = {3.0, 5.0};
  const bool first[2] = {true, false};
  ASSERT_TRUE(d::smallSolve<2>(a2, b2, first));
  EXPECT_NEAR(b2[0], 1.5, 1e-15);
  EXPECT_EQ(b2[1], 0.0);
}

// The round limit of the multiplier search: a c = 0 cone that needs several evaluations
// stops after max_multiplier_rounds (plus the certificate test) as kIterationLimit, its
// point flagged by primal_feasible / max_violation; without the limit it is optimal.
TEST(ConeMultiplier, RoundLimitEndsAsFlaggedIterationLimit) {
  P p = coneProblem();
  p.cones[0].c.setZero();
  p.f << -4.0, -4.0, -4.0;  // unconstrained optimum far outside the ball of radius d
  W ws;
  lwr::qp::Solution<kN, kM, kNC, kCD> sol;
  lwr::qp::Settings st;
  st.warm_start = false;
  ASSERT_EQ(lwr::qp::solve(p, ws, sol, st), lwr::qp::SolveStatus::kOptimal);
  const int needed = sol.outer_iterations;
  ASSERT_GE(needed, 3);
  st.max_multiplier_rounds = 2;
  EXPECT_EQ(lwr::qp::solve(p, ws, sol, st), lwr::qp::SolveStatus::kIterationLimit);
  EXPECT_EQ(sol.outer_iterations, 2);
  EXPECT_EQ(sol.primal_feasible, sol.max_violation <= st.feasibility_tol);
  EXPECT_TRUE(sol.x.allFinite());
}

}  // namespace
