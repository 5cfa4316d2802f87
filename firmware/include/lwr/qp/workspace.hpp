// Preallocated state of the QP solver (solver.hpp), split by the module that owns it.
// Everything is fixed size; a Workspace is reused from one solve to the next (warm start).
#pragma once

#include <Eigen/Core>

#include "lwr/qp/array_extent.hpp"
#include "lwr/qp/work_meter.hpp"

namespace lwr::qp {

// Factorisation of the current Hessian H_k = L L^T and of the working set
// J = L^{-T} Q, L^{-1} N_W = Q [R; 0] (factorization.hpp).
template <int N>
struct FactorState {
  using Mat = Eigen::Matrix<double, N, N>;
  Mat L = Mat::Identity();
  Mat J = Mat::Identity();
  Mat R = Mat::Zero();  // upper triangular, columns = working-set constraints
};

// The working set W: constraint ids in factor column order and their multipliers
// (working_set.hpp).
template <int N>
struct ActiveSet {
  int active[kExtent<N>] = {};
  double u[kExtent<N + 1>] = {};
  int size = 0;
};

// Primal iterate and the step vectors of the dual active-set core (dual_active_set.hpp).
template <int N>
struct Iterate {
  using Vec = Eigen::Matrix<double, N, 1>;
  Vec x0 = Vec::Zero();  // unconstrained minimiser of the current QP
  Vec x = Vec::Zero();   // current iterate
  Vec d = Vec::Zero();   // J^T n of the constraint being added
  Vec z = Vec::Zero();   // primal step direction
  Vec r = Vec::Zero();   // dual step direction R^{-1} d
};

// Per-solve constraint data (constraints.hpp): row norms, A x, the cone half-spaces and
// the zero-energy cones solved as equality rows.
template <int N, int M, int NC, int CD>
struct ConstraintData {
  using Vec = Eigen::Matrix<double, N, 1>;
  Eigen::Matrix<double, M, 1> row_norm = Eigen::Matrix<double, M, 1>::Zero();
  Eigen::Matrix<double, M, 1> Ax = Eigen::Matrix<double, M, 1>::Zero();
  Vec cut_n[kExtent<NC>];
  double cut_b[kExtent<NC>] = {};
  double cut_norm[kExtent<NC>] = {};
  bool cut_on[kExtent<NC>] = {};
  bool apex[kExtent<NC>] = {};
  Eigen::Matrix<double, CD, 1> apex_norm[kExtent<NC>];
  ConstraintData() {
    for (int i = 0; i < NC; ++i) {
      cut_n[i].setZero();
      apex_norm[i].setZero();
    }
  }
};

// Cone outer loop (cone_rounds.hpp, cone_multiplier.hpp): the QP of the current round
// (H_k, f_k), its linearisation point, the half-space multipliers mu, the squared-cone
// multipliers nu, and the best feasible point seen.
template <int N, int NC, int CD>
struct ConeState {
  using Vec = Eigen::Matrix<double, N, 1>;
  using Mat = Eigen::Matrix<double, N, N>;
  Mat Hk = Mat::Identity();
  Vec fk = Vec::Zero();
  Vec xk = Vec::Zero();  // linearisation point of the cones
  double mu[kExtent<NC>] = {};
  double nu[kExtent<NC>] = {};
  Vec best_x = Vec::Zero();
  // F_i^T F_i and F_i^T g_i of the c = 0 cones, once per solve (the multiplier search
  // rebuilds H + 2 nu F^T F every round from them).
  Mat FtF[kExtent<NC>];
  Vec Ftg[kExtent<NC>];
  ConeState() {
    for (int i = 0; i < NC; ++i) {
      FtF[i].setZero();
      Ftg[i].setZero();
    }
  }
};

// Warm-start state: the previous kOptimal solve.
template <int N, int NC>
struct WarmStart {
  using Vec = Eigen::Matrix<double, N, 1>;
  bool valid = false;
  int count = 0;
  int active[kExtent<N>] = {};
  Vec x = Vec::Zero();
  double mu[kExtent<NC>] = {};
  bool cut[kExtent<NC>] = {};
  double nu[kExtent<NC>] = {};
};

template <int N, int M, int NC, int CD>
struct Workspace {
  static constexpr int kNumIds = 2 * (N + M + NC + NC * CD);
  // Active-set steps per solve (all cone rounds together). Goldfarb-Idnani needs about
  // one step per working-set change; this bound is far above what the tests measure
  // (tests/qp: max iterations over the random and controller sets).
  static constexpr int kMaxIterations = 10 * (N + M + NC * CD) + 100;
  // Cone rounds (SQP iterations) per solve; quadratic convergence needs a handful.
  static constexpr int kMaxOuterIterations = 30;
  // Evaluations of x(nu) by the c = 0 multiplier search (cone_multiplier.hpp) per solve,
  // the certificate test at the end not counted (it is one more). Each evaluation is one
  // Hessian H + 2 nu F^T F (from F^T F kept per solve), one Cholesky, one working-set
  // rebuild and its dual active-set steps. The safeguarded Newton iteration converges in a
  // few evaluations; a search that has not converged by then (nu growing against a cone
  // the polyhedron holds away, a working set that keeps changing) ends as kIterationLimit
  // with the best feasible point seen, which the caller checks before use.
  // Settings::max_multiplier_rounds lowers it (the controller's tick budget).
  static constexpr int kMaxMultiplierRounds = kMaxOuterIterations;

  FactorState<N> factor;
  ActiveSet<N> set;
  Iterate<N> it;
  ConstraintData<N, M, NC, CD> cons;
  ConeState<N, NC, CD> cone;
  WarmStart<N, NC> warm;
  WorkMeter meter;  // the work budget of the current solve (work_meter.hpp)

  // Forget the warm-start state (e.g. after a mode change of the controller).
  void reset() { warm.valid = false; }
};

}  // namespace lwr::qp
