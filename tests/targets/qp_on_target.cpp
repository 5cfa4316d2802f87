// The QP/SOCP solver (firmware/include/lwr/qp) on the target:
//  - a small problem solved by hand (one active bound, one active row: x = (0.5, 0.6, 0.4),
//    multipliers -0.5 and 0.2),
//  - a cone problem solved by hand (projection onto the unit ball),
//  - an infeasible problem,
//  - random problems of the controller's size (7 variables, 8 rows, one 7-D cone) checked
//    by their KKT residuals (stationarity, primal feasibility, dual signs, complementarity)
//    with the sign convention of lwr/qp/problem.hpp.
#include <cmath>

#include "harness/target_test.hpp"
#include "lwr/qp/problem.hpp"
#include "lwr/qp/solver.hpp"
#include "target_fixtures.hpp"

namespace {

namespace qp = lwr::qp;

template <int N, int M, int NC, int CD>
struct Kkt {
  double stationarity = 0.0;  // ||H x + f - (multiplier terms)||_inf / (1 + ||H x + f||_inf)
  double primal = 0.0;        // largest violation of any constraint
  double dual_sign = 0.0;     // largest multiplier with the wrong sign
  double complementarity = 0.0;
};

template <int N, int M, int NC, int CD>
Kkt<N, M, NC, CD> kktResiduals(const qp::Problem<N, M, NC, CD>& p,
                               const qp::Solution<N, M, NC, CD>& s) {
  Kkt<N, M, NC, CD> k;
  using Vec = Eigen::Matrix<double, N, 1>;
  const Vec grad = p.H * s.x + p.f;
  Vec rhs = s.y_bounds + p.A.transpose() * s.y_rows;
  for (int i = 0; i < NC; ++i) {
    if (!p.cones[i].enabled) continue;
    rhs += s.y_cones[i] * p.cones[i].c - p.cones[i].F.transpose() * s.z_cones[i];
  }
  k.stationarity = (grad - rhs).cwiseAbs().maxCoeff() / (1.0 + grad.cwiseAbs().maxCoeff());
  auto worse = [](double& acc, double v) { acc = v > acc ? v : acc; };
  for (int j = 0; j < N; ++j) {
    worse(k.primal, p.lb(j) - s.x(j));
    worse(k.primal, s.x(j) - p.ub(j));
    const double y = s.y_bounds(j);
    // y > 0 only at the lower bound, y < 0 only at the upper bound.
    if (y > 0.0) worse(k.complementarity, y * (s.x(j) - p.lb(j)));
    if (y < 0.0) worse(k.complementarity, -y * (p.ub(j) - s.x(j)));
  }
  const Eigen::Matrix<double, M, 1> Ax = p.A * s.x;
  for (int r = 0; r < M; ++r) {
    worse(k.primal, p.lbA(r) - Ax(r));
    worse(k.primal, Ax(r) - p.ubA(r));
    const double y = s.y_rows(r);
    if (y > 0.0) worse(k.complementarity, y * (Ax(r) - p.lbA(r)));
    if (y < 0.0) worse(k.complementarity, -y * (p.ubA(r) - Ax(r)));
  }
  for (int i = 0; i < NC; ++i) {
    if (!p.cones[i].enabled) continue;
    const auto& c = p.cones[i];
    const double lhs = (c.F * s.x + c.g).norm();
    const double rhs_c = c.c.dot(s.x) + c.d;
    worse(k.primal, lhs - rhs_c);
    worse(k.dual_sign, s.z_cones[i].norm() - s.y_cones[i]);  // y >= ||z||
    worse(k.complementarity, std::fabs(s.y_cones[i] * (rhs_c - lhs)));
  }
  return k;
}

// Static storage (64 KiB RAM target).
qp::Problem<3, 2, 1, 1> g_small;
qp::Workspace<3, 2, 1, 1> g_small_ws;
qp::Solution<3, 2, 1, 1> g_small_sol;
qp::Problem<3, 1, 1, 3> g_ball;
qp::Workspace<3, 1, 1, 3> g_ball_ws;
qp::Solution<3, 1, 1, 3> g_ball_sol;
qp::Problem<7, 8, 1, 7> g_big;
qp::Workspace<7, 8, 1, 7> g_big_ws;
qp::Solution<7, 8, 1, 7> g_big_sol;

}  // namespace

int main() {
  qp::Settings settings;
  settings.warm_start = false;

  // ---- min 1/2 x^T diag(1,2,3) x - 1^T x, x0 <= 0.5, x1 + x2 >= 1 ----
  // By hand: x0 = 0.5 (bound); x1, x2 from 2 x1 - 1 = 3 x2 - 1 = lambda, x1 + x2 = 1:
  // lambda = 0.2, x = (0.5, 0.6, 0.4); y_bound0 = H x + f = -0.5 (upper), y_row0 = 0.2.
  g_small.H.setZero();
  g_small.H.diagonal() << 1.0, 2.0, 3.0;
  g_small.f << -1.0, -1.0, -1.0;
  g_small.ub(0) = 0.5;
  g_small.A.row(0) << 0.0, 1.0, 1.0;
  g_small.lbA(0) = 1.0;
  g_small.A.row(1) << 1.0, -1.0, 0.0;  // inactive row: -10 <= x0 - x1 <= 10
  g_small.lbA(1) = -10.0;
  g_small.ubA(1) = 10.0;
  LWR_TT_CHECK(qp::solve(g_small, g_small_ws, g_small_sol, settings) == qp::SolveStatus::kOptimal);
  LWR_TT_NEAR(g_small_sol.x(0), 0.5, 1e-12);
  LWR_TT_NEAR(g_small_sol.x(1), 0.6, 1e-12);
  LWR_TT_NEAR(g_small_sol.x(2), 0.4, 1e-12);
  LWR_TT_NEAR(g_small_sol.y_bounds(0), -0.5, 1e-12);
  LWR_TT_NEAR(g_small_sol.y_rows(0), 0.2, 1e-12);
  LWR_TT_NEAR(g_small_sol.y_rows(1), 0.0, 1e-12);
  LWR_TT_NEAR(g_small_sol.objective, 0.5 * (0.25 + 2 * 0.36 + 3 * 0.16) - 1.5, 1e-12);

  // ---- projection of (2, 0, 0) onto the unit ball: min 1/2 |x|^2 - 2 x0, ||x|| <= 1 ----
  // x = (1, 0, 0); H x + f = (-1, 0, 0) = -F^T z with F = I -> z = (1, 0, 0), y = |z| = 1.
  g_ball.f << -2.0, 0.0, 0.0;
  g_ball.cones[0].F.setIdentity();
  g_ball.cones[0].d = 1.0;
  g_ball.cones[0].enabled = true;
  LWR_TT_CHECK(qp::solve(g_ball, g_ball_ws, g_ball_sol, settings) == qp::SolveStatus::kOptimal);
  LWR_TT_NEAR(g_ball_sol.x(0), 1.0, 1e-9);
  LWR_TT_NEAR(g_ball_sol.x(1), 0.0, 1e-9);
  LWR_TT_NEAR(g_ball_sol.x(2), 0.0, 1e-9);
  LWR_TT_NEAR(g_ball_sol.y_cones[0], 1.0, 1e-7);

  // ---- infeasible: x0 >= 1, x1 >= -2 and x0 + x1 <= -5 ----
  g_small.reset();
  g_small.lb(0) = 1.0;
  g_small.lb(1) = -2.0;
  g_small.A.row(0) << 1.0, 1.0, 0.0;
  g_small.ubA(0) = -5.0;
  const qp::SolveStatus infeasible = qp::solve(g_small, g_small_ws, g_small_sol, settings);
  LWR_TT_CHECK(infeasible == qp::SolveStatus::kInfeasible);
  LWR_TT_CHECK(std::isfinite(g_small_sol.x.norm()));

  // ---- random controller-size problems, KKT residuals ----
  lwr::targets::Rng rng(7);
  int optimal = 0, max_iterations = 0;
  double worst_stat = 0.0, worst_primal = 0.0, worst_sign = 0.0, worst_comp = 0.0;
  constexpr int kProblems = 40;
  for (int n = 0; n < kProblems; ++n) {
    g_big.reset();
    Eigen::Matrix<double, 7, 7> B;
    for (int i = 0; i < 7; ++i)
      for (int j = 0; j < 7; ++j) B(i, j) = rng.uniform(-1.0, 1.0);
    g_big.H = B * B.transpose() + 0.1 * Eigen::Matrix<double, 7, 7>::Identity();
    for (int i = 0; i < 7; ++i) {
      g_big.f(i) = rng.uniform(-10.0, 10.0);
      g_big.lb(i) = rng.uniform(-3.0, -0.5);  // x = 0 is strictly feasible: always feasible
      g_big.ub(i) = rng.uniform(0.5, 3.0);
    }
    for (int r = 0; r < 8; ++r) {
      for (int j = 0; j < 7; ++j) g_big.A(r, j) = rng.uniform(-1.0, 1.0);
      g_big.lbA(r) = r % 3 == 0 ? -qp::kInf : rng.uniform(-2.0, -0.2);
      g_big.ubA(r) = r % 3 == 1 ? qp::kInf : rng.uniform(0.2, 2.0);
    }
    if (n % 2 == 1) {  // every other problem with an energy-like cone ||F x + g|| <= d
      for (int i = 0; i < 7; ++i)
        for (int j = 0; j < 7; ++j) g_big.cones[0].F(i, j) = rng.uniform(-0.5, 0.5);
      g_big.cones[0].g.setZero();
      g_big.cones[0].d = rng.uniform(0.2, 1.0);
      g_big.cones[0].enabled = true;
    }
    const qp::SolveStatus st = qp::solve(g_big, g_big_ws, g_big_sol, settings);
    if (st != qp::SolveStatus::kOptimal) continue;
    ++optimal;
    max_iterations = g_big_sol.iterations > max_iterations ? g_big_sol.iterations : max_iterations;
    const auto k = kktResiduals(g_big, g_big_sol);
    worst_stat = k.stationarity > worst_stat ? k.stationarity : worst_stat;
    worst_primal = k.primal > worst_primal ? k.primal : worst_primal;
    worst_sign = k.dual_sign > worst_sign ? k.dual_sign : worst_sign;
    worst_comp = k.complementarity > worst_comp ? k.complementarity : worst_comp;
  }
  lwr::tt::metricUint("qp_random_optimal", static_cast<unsigned long long>(optimal));
  lwr::tt::metricUint("qp_random_max_iterations", static_cast<unsigned long long>(max_iterations));
  lwr::tt::metric("qp_kkt_stationarity", worst_stat);
  lwr::tt::metric("qp_kkt_primal_violation", worst_primal);
  lwr::tt::metric("qp_kkt_complementarity", worst_comp);
  LWR_TT_CHECK(optimal == kProblems);  // all are feasible and strictly convex
  LWR_TT_CHECK(worst_stat < 1e-8);
  LWR_TT_CHECK(worst_primal < 1e-8);
  LWR_TT_CHECK(worst_sign < 1e-8);
  LWR_TT_CHECK(worst_comp < 1e-7);
  LWR_TT_CHECK(max_iterations <= qp::Workspace<7, 8, 1, 7>::kMaxIterations);

  return lwr::tt::finish("qp_on_target");
}
