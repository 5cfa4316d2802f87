// Unit tests of the result extraction (lwr/qp/result.hpp): signed multipliers from the
// working set, the Farkas certificate's normalisation, the best point of an iteration
// limit, and the warm-start state, reached directly.
#include <gtest/gtest.h>

#include <limits>

#include "lwr/qp/result.hpp"

namespace {

constexpr int kN = 3, kM = 2, kNC = 1, kCD = 3;
using P = lwr::qp::Problem<kN, kM, kNC, kCD>;
using W = lwr::qp::Workspace<kN, kM, kNC, kCD>;
using S = lwr::qp::Solution<kN, kM, kNC, kCD>;
using Vec = Eigen::Matrix<double, kN, 1>;
using lwr::qp::SolveStatus;
namespace d = lwr::qp::detail;

P problem() {
  P p;
  p.lb.setConstant(-1.0);
  p.ub.setConstant(1.0);
  p.A.row(0) << 1.0, 1.0, 0.0;
  p.A.row(1) << 0.0, 1.0, 1.0;
  p.lbA.setConstant(-1.0);
  p.ubA.setConstant(1.0);
  return p;
}

void prepare(const P& p, W& ws) {
  for (int r = 0; r < kM; ++r) ws.cons.row_norm(r) = p.A.row(r).norm();
}

TEST(Result, MultipliersAreSignedBySide) {
  const P p = problem();
  W ws;
  prepare(p, ws);
  ws.set.size = 3;
  ws.set.active[0] = 0;                 // lower bound of x0
  ws.set.active[1] = 2 * 2 + 1;         // upper bound of x2
  ws.set.active[2] = 2 * (kN + 1) + 1;  // upper side of row 1
  ws.set.u[0] = 0.5;
  ws.set.u[1] = 0.25;
  ws.set.u[2] = 2.0;
  S sol;
  d::fillMultipliers(p, ws, sol, Vec(Vec::Zero()), false, -1);
  EXPECT_EQ(sol.y_bounds(0), 0.5);
  EXPECT_EQ(sol.y_bounds(1), 0.0);
  EXPECT_EQ(sol.y_bounds(2), -0.25);
  EXPECT_EQ(sol.y_rows(0), 0.0);
  EXPECT_EQ(sol.y_rows(1), -2.0);
}

TEST(Result, CertificateIsTheNormalisedFarkasRay) {
  const P p = problem();
  W ws;
  prepare(p, ws);
  ws.set.size = 2;
  ws.set.active[0] = 0;       // lower bound of x0, r = -4
  ws.set.active[1] = 2 * kN;  // lower side of row 0, r = +1e-20 (rounding: y = 0)
  ws.it.r << -4.0, 1e-20, 0.0;
  S sol;
  d::fillMultipliers(p, ws, sol, Vec(Vec::Zero()), true, 2 * kN + 2 + 1);  // upper side of row 1
  EXPECT_DOUBLE_EQ(sol.y_bounds(0), 1.0);                                  // 4 / max(1, 4)
  EXPECT_EQ(sol.y_rows(0), 0.0);
  EXPECT_DOUBLE_EQ(sol.y_rows(1), -0.25);  // the added constraint, y = 1 / 4, upper side
}

TEST(Result, IterationLimitFallsBackToAFeasibleWarmPoint) {
  const P p = problem();
  W ws;
  prepare(p, ws);
  ws.it.x = Vec(5.0, 0.0, 0.0);  // violates x0 <= 1 and row 0
  ws.warm.valid = true;
  ws.warm.x = Vec(0.1, 0.2, 0.3);
  lwr::qp::Settings st;
  S sol;
  EXPECT_EQ(d::finish(p, ws, sol, SolveStatus::kIterationLimit, 7, 2, st),
            SolveStatus::kIterationLimit);
  EXPECT_EQ(sol.x, ws.warm.x);
  EXPECT_TRUE(sol.primal_feasible);
  EXPECT_EQ(sol.iterations, 7);
  EXPECT_EQ(sol.outer_iterations, 2);
  EXPECT_FALSE(ws.warm.valid);  // only kOptimal is kept for the next warm start
  // No feasible warm point: the last iterate, flagged infeasible with its violation.
  ws.it.x = Vec(5.0, 0.0, 0.0);
  EXPECT_EQ(d::finish(p, ws, sol, SolveStatus::kIterationLimit, 7, 2, st),
            SolveStatus::kIterationLimit);
  EXPECT_EQ(sol.x, ws.it.x);
  EXPECT_FALSE(sol.primal_feasible);
  EXPECT_DOUBLE_EQ(sol.max_violation, 4.0);
}

TEST(Result, OptimalKeepsTheWarmStartState) {
  const P p = problem();
  W ws;
  prepare(p, ws);
  ws.it.x = Vec(1.0, 0.0, 0.0);
  ws.set.size = 1;
  ws.set.active[0] = 1;  // upper bound of x0
  ws.set.u[0] = 3.0;
  lwr::qp::Settings st;
  S sol;
  ASSERT_EQ(d::finish(p, ws, sol, SolveStatus::kOptimal, 1, 1, st), SolveStatus::kOptimal);
  EXPECT_TRUE(ws.warm.valid);
  EXPECT_EQ(ws.warm.count, 1);
  EXPECT_EQ(ws.warm.active[0], 1);
  EXPECT_EQ(ws.warm.x, ws.it.x);
  EXPECT_EQ(sol.y_bounds(0), -3.0);
  EXPECT_DOUBLE_EQ(sol.objective, 0.5);
}

TEST(Result, InvalidAndInfeasiblePointsAreFiniteAndInTheBox) {
  P p = problem();
  p.lb(1) = 0.5;
  W ws;
  prepare(p, ws);
  S sol;
  EXPECT_EQ(d::invalid(p, ws, sol), SolveStatus::kInvalidInput);
  EXPECT_EQ(sol.x, Vec(0.0, 0.5, 0.0));
  ws.it.x = Vec(std::numeric_limits<double>::quiet_NaN(), 9.0, -9.0);
  EXPECT_EQ(d::infeasible(p, ws, sol, -1, 0, 0), SolveStatus::kInfeasible);
  EXPECT_EQ(sol.x, Vec(0.0, 1.0, -1.0));
  EXPECT_FALSE(sol.primal_feasible);
}

}  // namespace
