// QP / SOCP problem data, solution and settings (names binding: docs/api_contracts.md
// "QP solver"). The solver itself is in lwr/qp/solver.hpp.
//
//   minimise    1/2 x^T H x + f^T x
//   subject to  lb  <= x   <= ub           (box bounds, +-infinity = unused side)
//               lbA <= A x <= ubA          (two-sided general rows, +-infinity = unused side)
//               ||F_i x + g_i|| <= c_i^T x + d_i   for every cone i with enabled == true
//
// This is the controller QP of docs/method.md §8: x = tau (N.m), rows are the q+ and
// qdot+ predictions (eq. 12-13), cones are the energy constraints (eq. 14-15 and the
// "general energy constraints" paragraph).
//
// Sign convention of the multipliers (Solution), the KKT conditions at an optimum are
//   H x + f = y_bounds + A^T y_rows + sum_i ( y_cones[i] c_i - F_i^T z_cones[i] )
//   y_bounds[j] >= 0 if x_j is at its lower bound, <= 0 at its upper bound, 0 if inactive,
//   y_rows[r]   >= 0 at lbA_r, <= 0 at ubA_r, 0 if inactive,
//   y_cones[i] >= ||z_cones[i]||, y_cones[i] (c_i^T x + d_i - ||F_i x + g_i||) = 0,
//   and for a cone active away from its apex z_cones[i] = y_cones[i] u_i with
//   u_i = (F_i x + g_i) / ||F_i x + g_i||.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <limits>

#include "lwr/qp/array_extent.hpp"

namespace lwr::qp {

enum class SolveStatus : std::uint8_t {
  kOptimal = 0,     // KKT conditions hold to Settings tolerances
  kInfeasible,      // no x satisfies the constraints; Solution holds a Farkas certificate
  kIterationLimit,  // a compile-time iteration bound was hit; see Solution::primal_feasible
  kInvalidInput,    // non-finite data or finite data above 1e12 in magnitude (bounds: use
                    // +-inf), H not positive definite, lb > ub, lbA > ubA
};

constexpr const char* toString(SolveStatus s) {
  switch (s) {
    case SolveStatus::kOptimal:
      return "optimal";
    case SolveStatus::kInfeasible:
      return "infeasible";
    case SolveStatus::kIterationLimit:
      return "iteration_limit";
    case SolveStatus::kInvalidInput:
      return "invalid_input";
  }
  return "unknown";
}

inline constexpr double kInf = std::numeric_limits<double>::infinity();

// One second-order cone ||F x + g|| <= c^T x + d. A cone of smaller dimension is stored
// with zero rows of F and zero entries of g (exactly equivalent).
template <int N, int CD>
struct Cone {
  Eigen::Matrix<double, CD, N> F = Eigen::Matrix<double, CD, N>::Zero();
  Eigen::Matrix<double, CD, 1> g = Eigen::Matrix<double, CD, 1>::Zero();
  Eigen::Matrix<double, N, 1> c = Eigen::Matrix<double, N, 1>::Zero();
  double d = 0.0;
  bool enabled = false;
};

template <int N, int M, int NC, int CD>
struct Problem {
  static_assert(N >= 1 && M >= 1 && NC >= 1 && CD >= 1,
                "use M = 1 / NC = 1 with unused rows (+-inf) / disabled cones");
  static constexpr int kN = N;
  static constexpr int kM = M;
  static constexpr int kNC = NC;
  static constexpr int kCD = CD;

  Eigen::Matrix<double, N, N> H = Eigen::Matrix<double, N, N>::Identity();
  Eigen::Matrix<double, N, 1> f = Eigen::Matrix<double, N, 1>::Zero();
  Eigen::Matrix<double, N, 1> lb = Eigen::Matrix<double, N, 1>::Constant(-kInf);
  Eigen::Matrix<double, N, 1> ub = Eigen::Matrix<double, N, 1>::Constant(kInf);
  Eigen::Matrix<double, M, N> A = Eigen::Matrix<double, M, N>::Zero();
  Eigen::Matrix<double, M, 1> lbA = Eigen::Matrix<double, M, 1>::Constant(-kInf);
  Eigen::Matrix<double, M, 1> ubA = Eigen::Matrix<double, M, 1>::Constant(kInf);
  Cone<N, CD> cones[kExtent<NC>];

  // Back to "no constraints, H = I, f = 0".
  void reset() { *this = Problem(); }
};

template <int N, int M, int NC, int CD>
struct Solution {
  Eigen::Matrix<double, N, 1> x = Eigen::Matrix<double, N, 1>::Zero();
  Eigen::Matrix<double, N, 1> y_bounds = Eigen::Matrix<double, N, 1>::Zero();
  Eigen::Matrix<double, M, 1> y_rows = Eigen::Matrix<double, M, 1>::Zero();
  double y_cones[kExtent<NC>] = {};
  Eigen::Matrix<double, CD, 1>
      z_cones[kExtent<NC>];  // zeroed by the constructor (Eigen leaves it raw)
  double objective = 0.0;
  int iterations = 0;           // active-set steps (adds + drops), all outer iterations together
  int outer_iterations = 0;     // cone linearisation rounds (1 when no cone is active)
  int num_active = 0;           // size of the final working set
  int work = 0;                 // priced work charged by the solve (work_meter.hpp)
  bool work_exhausted = false;  // a unit of work did not run for want of Settings::max_work
  SolveStatus status = SolveStatus::kInvalidInput;
  // Largest constraint violation of x, each constraint scaled to a distance in x units
  // (row violation / ||row||, cone violation / ||c - F^T u||); and whether it is <= the
  // feasibility tolerance. Meaningful for every status except kInvalidInput.
  double max_violation = 0.0;
  bool primal_feasible = false;
  // kInfeasible: the y_* fields hold a Farkas certificate instead of multipliers (see
  // solver.hpp); infeasible_constraint is the id of the constraint that could not be added.
  int infeasible_constraint = -1;

  // Every field has a defined value, so copies (`sol = Solution()`) never read
  // uninitialised memory (GCC -Werror=maybe-uninitialized under the sanitizer build).
  Solution() {
    for (int i = 0; i < NC; ++i) z_cones[i].setZero();
  }
};

struct Settings {
  bool warm_start = true;           // start from Workspace's previous working set / point
  double feasibility_tol = 1e-9;    // constraint violation, as a distance in x units
  double stationarity_tol = 1e-10;  // relative stationarity residual for the cone rounds
  double dependency_tol = 1e-11;    // linear dependence of a new normal on the working set
  int max_iterations = -1;          // <= 0 or larger than the compile-time bound: use bound
  // Evaluations of the c = 0 cone multiplier search; <= 0 or larger than the compile-time
  // bound Workspace::kMaxMultiplierRounds: use the bound. A search stopped by it ends as
  // kIterationLimit with the best feasible point seen (primal_feasible says whether).
  int max_multiplier_rounds = -1;
  // Work budget of the solve in priced units (Cortex-M7 instructions, work_meter.hpp); < 0:
  // none. A solve that runs out ends as kIterationLimit with the best point known, like a
  // solve stopped by the step or round bound.
  int max_work = -1;
};

}  // namespace lwr::qp
