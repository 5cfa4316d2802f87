// Unit tests of the working-set bookkeeping (lwr/qp/working_set.hpp) and of the dual
// active-set core (lwr/qp/dual_active_set.hpp), reached directly, not through solve().
#include <gtest/gtest.h>

#include "lwr/qp/dual_active_set.hpp"
#include "lwr/qp/working_set.hpp"

namespace {

constexpr int kN = 3, kM = 2, kNC = 1, kCD = 3;
using P = lwr::qp::Problem<kN, kM, kNC, kCD>;
using W = lwr::qp::Workspace<kN, kM, kNC, kCD>;
using Vec = Eigen::Matrix<double, kN, 1>;
namespace d = lwr::qp::detail;

// min 1/2 |x - (1, 2, 3)|^2, x <= 0.5 componentwise, row x0 + x1 >= -10.
P boxProblem() {
  P p;
  p.f = -Vec(1.0, 2.0, 3.0);
  p.ub.setConstant(0.5);
  p.A.row(0) << 1.0, 1.0, 0.0;
  p.lbA(0) = -10.0;
  return p;
}

void prepare(const P& p, W& ws) {
  for (int r = 0; r < kM; ++r) ws.cons.row_norm(r) = p.A.row(r).norm();
  ASSERT_TRUE(d::factorHessian<kN>(p.H, ws.factor));
  d::startUnconstrained(ws, p.f);
}

TEST(ActiveSet, AppendAndDropKeepIdsMultipliersAndFactorInStep) {
  const P p = boxProblem();
  W ws;
  prepare(p, ws);
  Vec n;
  double b = 0.0;
  const int ids[3] = {1, 3, 5};  // the three upper bounds
  for (int k = 0; k < 3; ++k) {
    d::constraintNormal(p, ws.cons, ids[k], n, b);
    ws.it.d = ws.factor.J.transpose() * n;
    d::addColumn<kN>(ws.factor, ws.it.d, ws.set.size);
    d::appendActive<kN>(ws.set, ids[k], 10.0 + k);
  }
  ASSERT_EQ(ws.set.size, 3);
  d::dropActive<kN>(ws.factor, ws.set, 1);
  ASSERT_EQ(ws.set.size, 2);
  EXPECT_EQ(ws.set.active[0], 1);
  EXPECT_EQ(ws.set.active[1], 5);
  EXPECT_EQ(ws.set.u[0], 10.0);
  EXPECT_EQ(ws.set.u[1], 12.0);
  // The factor still matches the ids: J^T n_k = R(:, k), zero below k.
  for (int k = 0; k < ws.set.size; ++k) {
    d::constraintNormal(p, ws.cons, ws.set.active[k], n, b);
    const Vec t = ws.factor.J.transpose() * n;
    for (int i = 0; i < kN; ++i) EXPECT_NEAR(t(i), i <= k ? ws.factor.R(i, k) : 0.0, 1e-12);
  }
  EXPECT_TRUE(d::kindActive<kN>(ws.set, 4));  // lower side of bound 2: same kind as id 5
  EXPECT_FALSE(d::kindActive<kN>(ws.set, 2));
}

// Warm start ids (at most N are read, as a working set has at most N entries): a negative
// multiplier is dropped, the rest is the equality optimum; absent (the infinite lower
// bounds), duplicated and out-of-range ids are skipped.
TEST(ActiveSet, BuildFromWarmIdsSkipsAndDrops) {
  P p = boxProblem();
  p.ub(0) = 5.0;  // bound 0 inactive at the optimum: its multiplier would be negative
  W ws;
  prepare(p, ws);
  const int ids[3] = {1, 3, 5};
  d::buildWorkingSet(p, ws, ids, 3, 1e-11);
  ASSERT_EQ(ws.set.size, 2);
  EXPECT_EQ(ws.set.active[0], 3);
  EXPECT_EQ(ws.set.active[1], 5);
  EXPECT_NEAR(ws.it.x(0), 1.0, 1e-14);
  EXPECT_NEAR(ws.it.x(1), 0.5, 1e-14);
  EXPECT_NEAR(ws.it.x(2), 0.5, 1e-14);
  EXPECT_NEAR(ws.set.u[0], 1.5, 1e-14);  // = 2 - 0.5
  EXPECT_NEAR(ws.set.u[1], 2.5, 1e-14);
  const int skipped[3][3] = {{0, 3, 3}, {99, 3, -1}, {2, 3, 4}};
  for (const auto& list : skipped) {
    W w2;
    prepare(p, w2);
    d::buildWorkingSet(p, w2, list, 3, 1e-11);
    ASSERT_EQ(w2.set.size, 1);
    EXPECT_EQ(w2.set.active[0], 3);
  }
}

TEST(ActiveSet, DependentWarmIdIsSkipped) {
  P p;
  p.A.row(0) << 1.0, 1.0, 0.0;
  p.A.row(1) << 2.0, 2.0, 0.0;  // parallel to row 0
  p.lbA << 1.0, 2.0;
  W ws;
  prepare(p, ws);
  const int ids[2] = {2 * (kN + 0), 2 * (kN + 1)};
  d::buildWorkingSet(p, ws, ids, 2, 1e-11);
  ASSERT_EQ(ws.set.size, 1);
  EXPECT_EQ(ws.set.active[0], ids[0]);
}

TEST(DualActiveSet, MostViolatedIsScaledByRowNorm) {
  P p;
  p.A.row(0) << 10.0, 0.0, 0.0;  // violated by 5 (0.5 as a distance)
  p.lbA(0) = 5.0;
  p.lb(1) = 0.8;  // violated by 0.8
  W ws;
  prepare(p, ws);
  ws.it.x.setZero();
  EXPECT_EQ(d::mostViolated(p, ws.cons, ws.it.x, 1e-9), 2);
  p.lb(1) = 0.3;
  EXPECT_EQ(d::mostViolated(p, ws.cons, ws.it.x, 1e-9), 2 * kN);
  p.lbA(0) = 0.0;
  p.lb(1) = 0.0;
  EXPECT_EQ(d::mostViolated(p, ws.cons, ws.it.x, 1e-9), -1);
}

TEST(DualActiveSet, CoreReachesTheBoxOptimum) {
  const P p = boxProblem();
  W ws;
  prepare(p, ws);
  lwr::qp::Settings st;
  int iter = 0;
  int bad = -1;
  ASSERT_EQ(d::runDualActiveSet(p, ws, st, iter, 100, bad), d::GiResult::kOptimal);
  EXPECT_EQ(iter, 3);
  for (int j = 0; j < kN; ++j) EXPECT_NEAR(ws.it.x(j), 0.5, 1e-14);
  for (int k = 0; k < ws.set.size; ++k) EXPECT_GT(ws.set.u[k], 0.0);
  // Iteration cap: one step allowed, the core stops with kIterationLimit.
  W ws2;
  prepare(p, ws2);
  iter = 0;
  EXPECT_EQ(d::runDualActiveSet(p, ws2, st, iter, 1, bad), d::GiResult::kIterationLimit);
  EXPECT_EQ(iter, 1);
}

TEST(DualActiveSet, ContradictoryRowsAreInfeasible) {
  P p;
  p.A.row(0) << 1.0, 0.0, 0.0;
  p.A.row(1) << -1.0, 0.0, 0.0;
  p.lbA << 1.0, 1.0;  // x0 >= 1 and x0 <= -1
  W ws;
  prepare(p, ws);
  lwr::qp::Settings st;
  int iter = 0;
  int bad = -1;
  EXPECT_EQ(d::runDualActiveSet(p, ws, st, iter, 100, bad), d::GiResult::kInfeasible);
  EXPECT_TRUE(bad == 2 * kN || bad == 2 * (kN + 1));
}

}  // namespace
