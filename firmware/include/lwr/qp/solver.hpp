// Dense dual active-set QP solver with second-order cones (issue 3), header-only,
// allocation-free, every loop bounded at compile time.
//
// METHOD
// 1. Linear constraints: the dual active-set method of Goldfarb & Idnani ("A numerically
//    stable dual method for solving strictly convex quadratic programs", Math. Prog. 27,
//    1983), the method of quadprog / eiquadprog. With H = L L^T (Cholesky, once per
//    Hessian) the working set W is kept as the factorisation J = L^{-T} Q, L^{-1} N_W =
//    Q [R; 0] (R upper triangular); constraints are added / dropped with Givens rotations
//    (O(N^2) each). Every two-sided row and bound is two one-sided constraints n^T x >= b.
//    Each iteration adds the most violated constraint (violation scaled to a distance,
//    row / ||row||); a full step adds it, a partial step drops the blocking working-set
//    constraint. The dual objective increases strictly at every full step, so no working
//    set repeats (no cycling); a normal that is (numerically) in the span of the working
//    set gives a pure dual step that drops a constraint, so duplicated / parallel rows are
//    handled without a rank-deficient factorisation. If the violated constraint cannot be
//    added (no primal direction, no blocking multiplier) the problem is infeasible and the
//    dual ray is a Farkas certificate.
// 2. Cones: sequential quadratic programming on the exact conic problem. At a
//    linearisation point x_k each cone h_i(x) = ||F_i x + g_i|| - c_i^T x - d_i <= 0 is
//    replaced by its supporting half-space u_k^T (F_i x + g_i) <= c_i^T x + d_i,
//    u_k = (F_i x_k + g_i) / ||F_i x_k + g_i|| (valid for the whole cone by Cauchy-Schwarz,
//    so an infeasible subproblem proves the cone problem infeasible), and the Hessian gets
//    the cone curvature mu_i grad^2 h_i(x_k) = mu_i F^T (I - u u^T) F / ||F x_k + g||
//    (mu_i = the half-space multiplier of the previous round): Newton's method on the KKT
//    system, quadratically convergent. Rounds stop when the true conic KKT conditions
//    hold (cone violation <= feasibility_tol, stationarity residual with the exact cone
//    gradient <= stationarity_tol, relative); the first round without curvature is
//    continued in place (a dual method just adds the new half-space). A cone with c = 0,
//    d <= feasibility_tol * max(1, max|F|) (zero energy, E_lim = 0) is the set
//    F x + g = 0 and is solved exactly as CD equality rows (the apex is not smooth).
//    A cone whose optimum is its apex with c != 0 is not handled specially: the rounds
//    converge slowly there and may end with kIterationLimit (flagged).
// 3. Warm start (Settings::warm_start): the working set, the point and the cone
//    multipliers of the previous kOptimal solve are kept in the Workspace. The new
//    working set is rebuilt from them (dependent normals skipped), the equality-
//    constrained optimum and its multipliers computed, negative multipliers dropped one by
//    one, and the dual method continues from that dual-feasible point.
//
// STATUS
//   kOptimal        x, multipliers (sign convention in problem.hpp), objective.
//   kInfeasible     y_bounds / y_rows / y_cones / z_cones hold a Farkas certificate
//                   (normalised to max |y| = 1): y_bounds + A^T y_rows + sum_i (y_cones[i] c_i
//                   - F_i^T z_cones[i]) = 0 and sum_j y_bounds[j] (lb_j if y>0 else ub_j)
//                   + sum_r y_rows[r] (lbA_r if y>0 else ubA_r) + sum_i (z_i^T g_i - y_i d_i)
//                   > 0, ||z_i|| <= y_i; infeasible_constraint = id of the constraint that
//                   could not be added; x = last iterate clipped to [lb, ub] (finite, not
//                   feasible: the caller brakes).
//   kIterationLimit x = the best point known: the last iterate, or the previous (warm)
//                   solution if that one satisfies the current constraints and the last
//                   iterate does not; primal_feasible / max_violation say which holds.
//   kInvalidInput   x = 0 clipped to the (valid parts of the) box, all multipliers 0.
//   x is finite for every status.
//
// Constraint ids (Solution::infeasible_constraint, Workspace::active): bound j lower 2j,
// upper 2j+1; row r lower 2(N+r), upper 2(N+r)+1; cone i half-space 2(N+M+i); cone i
// equality row k (zero-energy cone) 2(N+M+NC+i*CD+k) (+1 for the upper side).
#pragma once

#include <Eigen/Core>
#include <cmath>

#include "lwr/qp/problem.hpp"

namespace lwr::qp {

template <int N, int M, int NC, int CD>
struct Workspace {
  using Vec = Eigen::Matrix<double, N, 1>;
  using Mat = Eigen::Matrix<double, N, N>;

  static constexpr int kNumIds = 2 * (N + M + NC + NC * CD);
  // Active-set steps per solve (all cone rounds together). Goldfarb-Idnani needs about
  // one step per working-set change; this bound is far above what the tests measure
  // (tests/qp: max iterations over the random and controller sets).
  static constexpr int kMaxIterations = 10 * (N + M + NC * CD) + 100;
  // Cone rounds (SQP iterations) per solve; quadratic convergence needs a handful.
  static constexpr int kMaxOuterIterations = 30;

  // Factorisation of the current Hessian and of the working set.
  Mat L = Mat::Identity();  // H_k = L L^T
  Mat J = Mat::Identity();  // L^{-T} Q
  Mat R = Mat::Zero();      // upper triangular, columns = working-set constraints
  Vec x0 = Vec::Zero();     // unconstrained minimiser of the current QP
  Vec x = Vec::Zero();      // current iterate
  Vec d = Vec::Zero();
  Vec z = Vec::Zero();
  Vec r = Vec::Zero();
  double u[N + 1] = {};  // working-set multipliers
  int active[N] = {};    // working-set ids
  int iq = 0;            // working-set size

  // Per-solve constraint data.
  Eigen::Matrix<double, M, 1> row_norm = Eigen::Matrix<double, M, 1>::Zero();
  Eigen::Matrix<double, M, 1> Ax = Eigen::Matrix<double, M, 1>::Zero();
  Vec cut_n[NC];
  double cut_b[NC] = {};
  double cut_norm[NC] = {};
  bool cut_on[NC] = {};
  bool apex[NC] = {};
  Eigen::Matrix<double, CD, 1> apex_norm[NC];
  Mat Hk = Mat::Identity();
  Vec fk = Vec::Zero();
  Vec xk = Vec::Zero();  // linearisation point of the cones
  double mu[NC] = {};

  // Warm-start state (previous kOptimal solve).
  bool warm_valid = false;
  int warm_count = 0;
  int warm_active[N] = {};
  Vec warm_x = Vec::Zero();
  double warm_mu[NC] = {};
  bool warm_cut[NC] = {};
  double warm_nu[NC] = {};
  double nu[NC] = {};  // multipliers of the squared cones (Lagrangian search, see header)
  Vec best_x = Vec::Zero();

  // Forget the warm-start state (e.g. after a mode change of the controller).
  void reset() { warm_valid = false; }
};

namespace detail {

template <int N, int M, int NC, int CD>
struct Engine {
  using P = Problem<N, M, NC, CD>;
  using W = Workspace<N, M, NC, CD>;
  using S = Solution<N, M, NC, CD>;
  using Vec = Eigen::Matrix<double, N, 1>;
  using Mat = Eigen::Matrix<double, N, N>;

  static constexpr int kBoundEnd = N;
  static constexpr int kRowEnd = N + M;
  static constexpr int kCutEnd = N + M + NC;

  static bool finite(double v) { return std::isfinite(v); }
  static bool isNan(double v) { return v != v; }

  // Cholesky H = L L^T; false if H is not (numerically) positive definite.
  static bool cholesky(const Mat& H, Mat& L) {
    double max_diag = 0.0;
    for (int i = 0; i < N; ++i) max_diag = std::fmax(max_diag, std::fabs(H(i, i)));
    const double pivot_min = 1e-14 * max_diag;
    L.setZero();
    for (int j = 0; j < N; ++j) {
      double s = H(j, j);
      for (int k = 0; k < j; ++k) s -= L(j, k) * L(j, k);
      if (!(s > pivot_min)) return false;
      const double ljj = std::sqrt(s);
      L(j, j) = ljj;
      for (int i = j + 1; i < N; ++i) {
        double t = H(i, j);
        for (int k = 0; k < j; ++k) t -= L(i, k) * L(j, k);
        L(i, j) = t / ljj;
      }
    }
    return true;
  }

  // J = L^{-T} (upper triangular), x0 = -H^{-1} f = -J J^T f, empty working set.
  static void initFactor(W& ws, const Vec& f) {
    Mat Linv = Mat::Zero();
    for (int j = 0; j < N; ++j) {
      Linv(j, j) = 1.0 / ws.L(j, j);
      for (int i = j + 1; i < N; ++i) {
        double s = 0.0;
        for (int k = j; k < i; ++k) s -= ws.L(i, k) * Linv(k, j);
        Linv(i, j) = s / ws.L(i, i);
      }
    }
    ws.J = Linv.transpose();
    ws.x0.noalias() = -(ws.J * (ws.J.transpose() * f));
    ws.x = ws.x0;
    ws.R.setZero();
    ws.iq = 0;
  }

  // ---- constraint access: n_id^T x >= b_id ------------------------------------------
  static bool present(const P& p, const W& ws, int id) {
    const int k = id >> 1;
    const bool upper = (id & 1) != 0;
    if (k < kBoundEnd) return upper ? (p.ub(k) < kInf) : (p.lb(k) > -kInf);
    if (k < kRowEnd) {
      const int r = k - N;
      if (ws.row_norm(r) <= 0.0) return false;
      return upper ? (p.ubA(r) < kInf) : (p.lbA(r) > -kInf);
    }
    if (k < kCutEnd) return !upper && p.cones[k - kRowEnd].enabled && ws.cut_on[k - kRowEnd];
    const int q = k - kCutEnd;
    const int i = q / CD;
    return i < NC && p.cones[i].enabled && ws.apex[i] && ws.apex_norm[i](q % CD) > 0.0;
  }

  static void normal(const P& p, const W& ws, int id, Vec& n, double& b) {
    const int k = id >> 1;
    const double sgn = (id & 1) ? -1.0 : 1.0;
    if (k < kBoundEnd) {
      n.setZero();
      n(k) = sgn;
      b = (id & 1) ? -p.ub(k) : p.lb(k);
    } else if (k < kRowEnd) {
      const int r = k - N;
      n = sgn * p.A.row(r).transpose();
      b = (id & 1) ? -p.ubA(r) : p.lbA(r);
    } else if (k < kCutEnd) {
      n = ws.cut_n[k - kRowEnd];
      b = ws.cut_b[k - kRowEnd];
    } else {
      const int q = k - kCutEnd;
      const int i = q / CD;
      const int row = q % CD;
      n = sgn * p.cones[i].F.row(row).transpose();
      b = -sgn * p.cones[i].g(row);
    }
  }

  static double normOf(const W& ws, int id) {
    const int k = id >> 1;
    if (k < kBoundEnd) return 1.0;
    if (k < kRowEnd) return ws.row_norm(k - N);
    if (k < kCutEnd) return ws.cut_norm[k - kRowEnd];
    const int q = k - kCutEnd;
    return ws.apex_norm[q / CD](q % CD);
  }

  // Most violated constraint at ws.x (scaled slack), -1 if none below -tol.
  static int mostViolated(const P& p, W& ws, double tol) {
    ws.Ax.noalias() = p.A * ws.x;
    int best = -1;
    double best_s = -tol;
    for (int j = 0; j < N; ++j) {
      const double sl = ws.x(j) - p.lb(j);  // -inf bound: +inf slack
      if (sl < best_s) {
        best_s = sl;
        best = 2 * j;
      }
      const double su = p.ub(j) - ws.x(j);
      if (su < best_s) {
        best_s = su;
        best = 2 * j + 1;
      }
    }
    for (int r = 0; r < M; ++r) {
      const double nr = ws.row_norm(r);
      if (nr <= 0.0) continue;
      const double sl = (ws.Ax(r) - p.lbA(r)) / nr;
      if (sl < best_s) {
        best_s = sl;
        best = 2 * (N + r);
      }
      const double su = (p.ubA(r) - ws.Ax(r)) / nr;
      if (su < best_s) {
        best_s = su;
        best = 2 * (N + r) + 1;
      }
    }
    for (int i = 0; i < NC; ++i) {
      if (!p.cones[i].enabled) continue;
      if (ws.cut_on[i]) {
        const double s = (ws.cut_n[i].dot(ws.x) - ws.cut_b[i]) / ws.cut_norm[i];
        if (s < best_s) {
          best_s = s;
          best = 2 * (kRowEnd + i);
        }
      } else if (ws.apex[i]) {
        const Eigen::Matrix<double, CD, 1> w = p.cones[i].F * ws.x + p.cones[i].g;
        for (int k = 0; k < CD; ++k) {
          const double nk = ws.apex_norm[i](k);
          if (nk <= 0.0) continue;
          const double s = w(k) / nk;
          const int id = 2 * (kCutEnd + i * CD + k);
          if (s < best_s) {
            best_s = s;
            best = id;
          }
          if (-s < best_s) {
            best_s = -s;
            best = id + 1;
          }
        }
      }
    }
    return best;
  }

  // ---- working-set factorisation updates --------------------------------------------
  // Adds the constraint whose transformed normal is d = J^T n (Givens rotations on the
  // columns iq..N-1 of J). Caller has checked that ||d(iq:)|| is not negligible.
  static void addToFactor(W& ws) {
    for (int j = N - 1; j > ws.iq; --j) {
      const double a = ws.d(j - 1);
      const double bb = ws.d(j);
      if (bb == 0.0) continue;
      const double h = std::hypot(a, bb);
      const double c = a / h;
      const double s = bb / h;
      ws.d(j - 1) = h;
      ws.d(j) = 0.0;
      for (int k = 0; k < N; ++k) {
        const double t1 = ws.J(k, j - 1);
        const double t2 = ws.J(k, j);
        ws.J(k, j - 1) = c * t1 + s * t2;
        ws.J(k, j) = -s * t1 + c * t2;
      }
    }
    for (int k = 0; k <= ws.iq; ++k) ws.R(k, ws.iq) = ws.d(k);
    for (int k = ws.iq + 1; k < N; ++k) ws.R(k, ws.iq) = 0.0;
  }

  // Removes working-set entry l (column l of R), restores R triangular with Givens
  // rotations on its rows and the same rotations on the columns of J.
  static void dropFromFactor(W& ws, int l) {
    for (int k = l; k < ws.iq - 1; ++k) {
      ws.active[k] = ws.active[k + 1];
      ws.u[k] = ws.u[k + 1];
      for (int row = 0; row < N; ++row) ws.R(row, k) = ws.R(row, k + 1);
    }
    for (int row = 0; row < N; ++row) ws.R(row, ws.iq - 1) = 0.0;
    ws.iq -= 1;
    for (int j = l; j < ws.iq; ++j) {
      const double a = ws.R(j, j);
      const double bb = ws.R(j + 1, j);
      if (bb == 0.0) continue;
      const double h = std::hypot(a, bb);
      const double c = a / h;
      const double s = bb / h;
      ws.R(j, j) = h;
      ws.R(j + 1, j) = 0.0;
      for (int col = j + 1; col < ws.iq; ++col) {
        const double t1 = ws.R(j, col);
        const double t2 = ws.R(j + 1, col);
        ws.R(j, col) = c * t1 + s * t2;
        ws.R(j + 1, col) = -s * t1 + c * t2;
      }
      for (int k = 0; k < N; ++k) {
        const double t1 = ws.J(k, j);
        const double t2 = ws.J(k, j + 1);
        ws.J(k, j) = c * t1 + s * t2;
        ws.J(k, j + 1) = -s * t1 + c * t2;
      }
    }
  }

  // r = R(0:iq,0:iq)^{-1} d(0:iq)
  static void solveR(W& ws) {
    for (int i = N - 1; i >= 0; --i) {
      if (i >= ws.iq) {
        ws.r(i) = 0.0;
        continue;
      }
      double s = ws.d(i);
      for (int k = i + 1; k < ws.iq; ++k) s -= ws.R(i, k) * ws.r(k);
      ws.r(i) = s / ws.R(i, i);
    }
  }

  // ||d(iq:)||^2 and ||d||^2
  static void tailNorms(const W& ws, double& tail2, double& all2) {
    tail2 = 0.0;
    all2 = 0.0;
    for (int i = 0; i < N; ++i) {
      const double v = ws.d(i) * ws.d(i);
      all2 += v;
      if (i >= ws.iq) tail2 += v;
    }
  }

  // Working set from a list of ids (warm start): factorise, equality-constrained
  // optimum, drop negative multipliers. Leaves a dual-feasible start for runGi.
  static void buildWorkingSet(const P& p, W& ws, const int* ids, int count, double dep_tol) {
    Vec n;
    double b = 0.0;
    for (int t = 0; t < count && t < N; ++t) {
      const int id = ids[t];
      if (id < 0 || id >= W::kNumIds || !present(p, ws, id) || ws.iq >= N) continue;
      bool dup = false;
      for (int k = 0; k < ws.iq; ++k) dup = dup || ((ws.active[k] >> 1) == (id >> 1));
      if (dup) continue;
      normal(p, ws, id, n, b);
      ws.d.noalias() = ws.J.transpose() * n;
      double tail2 = 0.0, all2 = 0.0;
      tailNorms(ws, tail2, all2);
      if (!(tail2 > dep_tol * dep_tol * all2)) continue;
      addToFactor(ws);
      ws.active[ws.iq] = id;
      ws.u[ws.iq] = 0.0;
      ws.iq += 1;
    }
    // Drop loop: at most N passes, each removes one constraint.
    for (int pass = 0; pass <= N; ++pass) {
      // alpha = R^{-T} (b_W - N_W^T x0) (forward substitution), x = x0 + J1 alpha,
      // lambda = R^{-1} alpha.
      Vec alpha = Vec::Zero();
      for (int i = 0; i < ws.iq; ++i) {
        normal(p, ws, ws.active[i], n, b);
        double s = b - n.dot(ws.x0);
        for (int k = 0; k < i; ++k) s -= ws.R(k, i) * alpha(k);
        alpha(i) = s / ws.R(i, i);
      }
      ws.x = ws.x0;
      for (int k = 0; k < ws.iq; ++k) ws.x += alpha(k) * ws.J.col(k);
      ws.d = alpha;
      solveR(ws);
      int worst = -1;
      double worst_u = 0.0;
      for (int k = 0; k < ws.iq; ++k) {
        ws.u[k] = ws.r(k);
        if (ws.r(k) < worst_u) {
          worst_u = ws.r(k);
          worst = k;
        }
      }
      if (worst < 0) return;
      dropFromFactor(ws, worst);
    }
  }

  enum class GiResult : std::uint8_t { kOptimal, kInfeasible, kIterationLimit };

  // The Goldfarb-Idnani loop from the current (x, working set). iter counts steps.
  static GiResult runGi(const P& p, W& ws, const Settings& st, int& iter, int max_iter,
                        int& infeasible_id) {
    Vec n;
    double b = 0.0;
    while (iter < max_iter) {  // bounded: iter increases every pass of the inner loop
      const int id = mostViolated(p, ws, st.feasibility_tol);
      if (id < 0) return GiResult::kOptimal;
      normal(p, ws, id, n, b);
      double u_plus = 0.0;
      for (;;) {
        if (iter >= max_iter) return GiResult::kIterationLimit;
        ++iter;
        ws.d.noalias() = ws.J.transpose() * n;
        double tail2 = 0.0, all2 = 0.0;
        tailNorms(ws, tail2, all2);
        const bool has_dir = tail2 > st.dependency_tol * st.dependency_tol * all2;
        ws.z.setZero();
        if (has_dir) {
          for (int k = ws.iq; k < N; ++k) ws.z += ws.d(k) * ws.J.col(k);
        }
        solveR(ws);
        double rmax = 0.0;
        for (int k = 0; k < ws.iq; ++k) rmax = std::fmax(rmax, std::fabs(ws.r(k)));
        const double r_eps = 1e-13 * std::fmax(1.0, rmax);
        double t1 = kInf;
        int l = -1;
        for (int k = 0; k < ws.iq; ++k) {
          if (ws.r(k) > r_eps) {
            const double ratio = ws.u[k] / ws.r(k);
            if (ratio < t1) {
              t1 = ratio;
              l = k;
            }
          }
        }
        const double slack = n.dot(ws.x) - b;
        const double t2 = has_dir ? -slack / tail2 : kInf;
        if (t1 == kInf && t2 == kInf) {
          // Farkas ray: y_id = 1, y_active = -r (>= 0).
          infeasible_id = id;
          return GiResult::kInfeasible;
        }
        if (!has_dir || t1 < t2) {
          // Partial step: drop the blocking constraint l.
          const double t = t1;
          if (has_dir) ws.x += t * ws.z;
          for (int k = 0; k < ws.iq; ++k) ws.u[k] -= t * ws.r(k);
          u_plus += t;
          dropFromFactor(ws, l);
          continue;
        }
        // Full step: add id.
        const double t = t2 > 0.0 ? t2 : 0.0;
        ws.x += t * ws.z;
        for (int k = 0; k < ws.iq; ++k) ws.u[k] -= t * ws.r(k);
        u_plus += t;
        addToFactor(ws);
        ws.active[ws.iq] = id;
        ws.u[ws.iq] = u_plus;
        ws.iq += 1;
        break;
      }
    }
    return GiResult::kIterationLimit;
  }

  // ---- cones --------------------------------------------------------------------------
  // Supporting half-space of cone i at ws.xk: (c - F^T u)^T x >= u^T g - d.
  static void setCut(const P& p, W& ws, int i) {
    const auto& cn = p.cones[i];
    const Eigen::Matrix<double, CD, 1> w = cn.F * ws.xk + cn.g;
    const double nw = w.norm();
    Eigen::Matrix<double, CD, 1> uu = Eigen::Matrix<double, CD, 1>::Zero();
    if (nw > 0.0) uu = w / nw;
    ws.cut_n[i].noalias() = cn.c - cn.F.transpose() * uu;
    ws.cut_b[i] = uu.dot(cn.g) - cn.d;
    ws.cut_norm[i] = ws.cut_n[i].norm();
    if (!(ws.cut_norm[i] > 0.0)) ws.cut_on[i] = false;
  }

  // H_k = H + sum mu_i grad^2 h_i(x_k), f_k = f - (sum mu_i grad^2 h_i(x_k)) x_k.
  // Returns whether any curvature was added.
  static bool buildHessian(const P& p, W& ws) {
    ws.Hk = 0.5 * (p.H + p.H.transpose());
    ws.fk = p.f;
    bool curved = false;
    for (int i = 0; i < NC; ++i) {
      if (!p.cones[i].enabled || !ws.cut_on[i] || !(ws.mu[i] > 0.0)) continue;
      const auto& cn = p.cones[i];
      const Eigen::Matrix<double, CD, 1> w = cn.F * ws.xk + cn.g;
      const double nw = w.norm();
      if (!(nw > 1e-300)) continue;
      const Eigen::Matrix<double, CD, 1> uu = w / nw;
      Eigen::Matrix<double, CD, N> PF = cn.F;
      const Eigen::Matrix<double, 1, N> uF = uu.transpose() * cn.F;
      PF.noalias() -= uu * uF;
      // Curvature radius: the cone surface at the optimum has ||w|| = c^T x + d, which is
      // smaller than ||w(x_k)|| while x_k is outside the cone; using it keeps the model
      // from underestimating the curvature far from the optimum (same limit at x*).
      const double rad = cn.c.dot(ws.xk) + cn.d;
      const double s = ws.mu[i] / ((rad > 1e-9 * nw && rad < nw) ? rad : nw);
      const Mat Hc = s * (PF.transpose() * PF);
      if (!Hc.allFinite()) continue;
      ws.Hk += Hc;
      ws.fk.noalias() -= Hc * ws.xk;
      curved = true;
    }
    return curved;
  }

  // Scaled violation of cone i at x (>0: violated) and its exact gradient normal.
  static double coneViolation(const P& p, int i, const Vec& x, Vec* n_out,
                              Eigen::Matrix<double, CD, 1>* u_out) {
    const auto& cn = p.cones[i];
    const Eigen::Matrix<double, CD, 1> w = cn.F * x + cn.g;
    const double nw = w.norm();
    Eigen::Matrix<double, CD, 1> uu = Eigen::Matrix<double, CD, 1>::Zero();
    if (nw > 0.0) uu = w / nw;
    const Vec n = cn.c - cn.F.transpose() * uu;
    const double nn = n.norm();
    const double h = nw - cn.c.dot(x) - cn.d;
    if (n_out) *n_out = n;
    if (u_out) *u_out = uu;
    return h / (nn > 1e-12 ? nn : 1.0);
  }

  // Max scaled violation of x for the original problem.
  static double maxViolation(const P& p, const W& ws, const Vec& x) {
    double v = 0.0;
    for (int j = 0; j < N; ++j) {
      v = std::fmax(v, p.lb(j) - x(j));
      v = std::fmax(v, x(j) - p.ub(j));
    }
    const Eigen::Matrix<double, M, 1> ax = p.A * x;
    for (int r = 0; r < M; ++r) {
      const double nr = ws.row_norm(r) > 0.0 ? ws.row_norm(r) : 1.0;
      v = std::fmax(v, (p.lbA(r) - ax(r)) / nr);
      v = std::fmax(v, (ax(r) - p.ubA(r)) / nr);
    }
    for (int i = 0; i < NC; ++i) {
      if (!p.cones[i].enabled) continue;
      v = std::fmax(v, coneViolation(p, i, x, nullptr, nullptr));
    }
    return v;
  }

  static bool validate(const P& p) {
    if (!p.H.allFinite() || !p.f.allFinite() || !p.A.allFinite()) return false;
    for (int j = 0; j < N; ++j) {
      if (isNan(p.lb(j)) || isNan(p.ub(j)) || p.lb(j) > p.ub(j)) return false;
      if (p.lb(j) == kInf || p.ub(j) == -kInf) return false;
    }
    for (int r = 0; r < M; ++r) {
      if (isNan(p.lbA(r)) || isNan(p.ubA(r)) || p.lbA(r) > p.ubA(r)) return false;
      if (p.lbA(r) == kInf || p.ubA(r) == -kInf) return false;
    }
    for (int i = 0; i < NC; ++i) {
      const auto& cn = p.cones[i];
      if (!cn.enabled) continue;
      if (!cn.F.allFinite() || !cn.g.allFinite() || !cn.c.allFinite() || !finite(cn.d))
        return false;
    }
    return true;
  }

  static void clipToBox(const P& p, Vec& x) {
    for (int j = 0; j < N; ++j) {
      if (!finite(x(j))) x(j) = 0.0;
      if (x(j) < p.lb(j)) x(j) = p.lb(j);
      if (x(j) > p.ub(j)) x(j) = p.ub(j);
    }
  }

  static double objective(const P& p, const Vec& x) {
    return 0.5 * x.dot(0.5 * (p.H + p.H.transpose()) * x) + p.f.dot(x);
  }

  // Multipliers from the working set (signed fields, see problem.hpp). With
  // certificate = true, uses the Farkas ray y_id = 1, y_active = -r instead.
  static void fillMultipliers(const P& p, const W& ws, S& sol, const Vec& x, bool certificate,
                              int extra_id) {
    sol.y_bounds.setZero();
    sol.y_rows.setZero();
    for (int i = 0; i < NC; ++i) {
      sol.y_cones[i] = 0.0;
      sol.z_cones[i].setZero();
    }
    Eigen::Matrix<double, CD, 1> uu[NC];
    for (int i = 0; i < NC; ++i) {
      uu[i].setZero();
      if (p.cones[i].enabled && ws.cut_on[i]) {
        // The half-space normal in use is c - F^T u(x_k); at an optimum x_k = x to
        // rounding. Report z = y u with u the exact direction at x.
        Vec nn;
        (void)coneViolation(p, i, x, &nn, &uu[i]);
      }
    }
    double scale = 1.0;
    if (certificate) {
      double mx = 1.0;
      for (int k = 0; k < ws.iq; ++k) mx = std::fmax(mx, std::fabs(ws.r(k)));
      scale = 1.0 / mx;
    }
    for (int k = 0; k <= ws.iq; ++k) {
      int id;
      double y;
      if (k == ws.iq) {
        if (!certificate) break;
        id = extra_id;
        y = scale;
      } else {
        id = ws.active[k];
        // Certificate: y = -r >= 0 up to rounding (t1 = inf means no r_k > r_eps).
        y = certificate ? std::fmax(0.0, -ws.r(k)) * scale : ws.u[k];
      }
      const int kind = id >> 1;
      const double sgn = (id & 1) ? -1.0 : 1.0;
      if (kind < kBoundEnd) {
        sol.y_bounds(kind) += sgn * y;
      } else if (kind < kRowEnd) {
        sol.y_rows(kind - N) += sgn * y;
      } else if (kind < kCutEnd) {
        const int i = kind - kRowEnd;
        // Certificate: the half-space actually used (u at x_k).
        Eigen::Matrix<double, CD, 1> ui = uu[i];
        if (certificate) {
          const Eigen::Matrix<double, CD, 1> w = p.cones[i].F * ws.xk + p.cones[i].g;
          const double nw = w.norm();
          ui = nw > 0.0 ? Eigen::Matrix<double, CD, 1>(w / nw)
                        : Eigen::Matrix<double, CD, 1>::Zero();
        }
        sol.y_cones[i] += y;
        sol.z_cones[i] += y * ui;
      } else {
        const int q = kind - kCutEnd;
        sol.z_cones[q / CD](q % CD) -= sgn * y;
      }
    }
    for (int i = 0; i < NC; ++i) {
      if (p.cones[i].enabled && ws.apex[i]) sol.y_cones[i] = sol.z_cones[i].norm();
    }
  }

  // Stationarity residual of the conic KKT at ws.x with the working-set multipliers and
  // the exact cone gradients; relative to the size of the terms.
  static double stationarity(const P& p, const W& ws) {
    Vec res = 0.5 * (p.H + p.H.transpose()) * ws.x + p.f;
    double scale = 1.0 + p.f.cwiseAbs().maxCoeff() + res.cwiseAbs().maxCoeff();
    Vec n;
    double b = 0.0;
    for (int k = 0; k < ws.iq; ++k) {
      const int id = ws.active[k];
      const int kind = id >> 1;
      if (kind >= kRowEnd && kind < kCutEnd) {
        (void)coneViolation(p, kind - kRowEnd, ws.x, &n, nullptr);
      } else {
        normal(p, ws, id, n, b);
      }
      res -= ws.u[k] * n;
      scale = std::fmax(scale, std::fabs(ws.u[k]) * n.cwiseAbs().maxCoeff());
    }
    return res.cwiseAbs().maxCoeff() / scale;
  }

  static SolveStatus finish(const P& p, W& ws, S& sol, SolveStatus status, int iter, int outer,
                            const Settings& st) {
    sol.iterations = iter;
    sol.outer_iterations = outer;
    sol.status = status;
    sol.num_active = ws.iq;
    sol.x = ws.x;
    fillMultipliers(p, ws, sol, sol.x, false, -1);
    if (status == SolveStatus::kIterationLimit) {
      const double v_last = sol.x.allFinite() ? maxViolation(p, ws, sol.x) : kInf;
      if (!(v_last <= st.feasibility_tol) && ws.warm_valid) {
        const double v_warm = maxViolation(p, ws, ws.warm_x);
        if (v_warm <= st.feasibility_tol) sol.x = ws.warm_x;
      }
      if (!sol.x.allFinite()) clipToBox(p, sol.x);
    }
    sol.max_violation = maxViolation(p, ws, sol.x);
    sol.primal_feasible = sol.max_violation <= st.feasibility_tol;
    sol.objective = objective(p, sol.x);
    if (status == SolveStatus::kOptimal) {
      ws.warm_valid = true;
      ws.warm_count = ws.iq;
      for (int k = 0; k < ws.iq; ++k) ws.warm_active[k] = ws.active[k];
      ws.warm_x = sol.x;
      for (int i = 0; i < NC; ++i) {
        ws.warm_cut[i] = ws.cut_on[i];
        ws.warm_mu[i] = 0.0;
      }
      for (int k = 0; k < ws.iq; ++k) {
        const int kind = ws.active[k] >> 1;
        if (kind >= kRowEnd && kind < kCutEnd) ws.warm_mu[kind - kRowEnd] = ws.u[k];
      }
    } else {
      ws.warm_valid = false;
    }
    return status;
  }

  static SolveStatus invalid(const P& p, W& ws, S& sol) {
    sol = S();
    sol.x.setZero();
    for (int j = 0; j < N; ++j) {
      if (!isNan(p.lb(j)) && !isNan(p.ub(j)) && p.lb(j) <= p.ub(j)) {
        if (sol.x(j) < p.lb(j) && finite(p.lb(j))) sol.x(j) = p.lb(j);
        if (sol.x(j) > p.ub(j) && finite(p.ub(j))) sol.x(j) = p.ub(j);
      }
    }
    sol.status = SolveStatus::kInvalidInput;
    ws.warm_valid = false;
    return sol.status;
  }

  static SolveStatus infeasible(const P& p, W& ws, S& sol, int id, int iter, int outer) {
    sol.iterations = iter;
    sol.outer_iterations = outer;
    sol.num_active = ws.iq;
    sol.status = SolveStatus::kInfeasible;
    sol.infeasible_constraint = id;
    sol.x = ws.x;
    clipToBox(p, sol.x);
    fillMultipliers(p, ws, sol, sol.x, id >= 0, id);
    sol.max_violation = maxViolation(p, ws, sol.x);
    sol.primal_feasible = false;
    sol.objective = objective(p, sol.x);
    ws.warm_valid = false;
    return sol.status;
  }

  // ---- c = 0 cones: Lagrangian search on nu ----------------------------------------
  // H_nu = H + sum 2 nu_i F_i^T F_i, f_nu = f + sum 2 nu_i F_i^T g_i.
  static void buildNuHessian(const P& p, W& ws) {
    ws.Hk = 0.5 * (p.H + p.H.transpose());
    ws.fk = p.f;
    for (int i = 0; i < NC; ++i) {
      if (!p.cones[i].enabled || ws.apex[i] || !(ws.nu[i] > 0.0)) continue;
      const auto& cn = p.cones[i];
      ws.Hk.noalias() += (2.0 * ws.nu[i]) * (cn.F.transpose() * cn.F);
      ws.fk.noalias() += (2.0 * ws.nu[i]) * (cn.F.transpose() * cn.g);
    }
  }

  // Solves the QP at the current nu (warm from ids); leaves x(nu) in ws.x.
  static GiResult evaluateNu(const P& p, W& ws, const Settings& st, const int* ids, int count,
                             int& iter, int max_iter, int& bad_id, bool& chol_ok) {
    buildNuHessian(p, ws);
    chol_ok = cholesky(ws.Hk, ws.L);
    if (!chol_ok) return GiResult::kIterationLimit;
    initFactor(ws, ws.fk);
    buildWorkingSet(p, ws, ids, count, st.dependency_tol);
    return runGi(p, ws, st, iter, max_iter, bad_id);
  }

  // Small dense solve (NC x NC, partial pivoting) on the rows/columns with use[i];
  // the others are replaced by identity rows. False if singular.
  static bool smallSolve(double (&a)[NC][NC], double (&b)[NC], const bool (&use)[NC]) {
    for (int i = 0; i < NC; ++i) {
      if (use[i]) continue;
      for (int j = 0; j < NC; ++j) {
        a[i][j] = 0.0;
        a[j][i] = 0.0;
      }
      a[i][i] = 1.0;
      b[i] = 0.0;
    }
    for (int c = 0; c < NC; ++c) {
      int piv = c;
      for (int r = c + 1; r < NC; ++r) {
        if (std::fabs(a[r][c]) > std::fabs(a[piv][c])) piv = r;
      }
      if (!(std::fabs(a[piv][c]) > 1e-300)) return false;
      for (int j = 0; j < NC; ++j) {
        const double t = a[c][j];
        a[c][j] = a[piv][j];
        a[piv][j] = t;
      }
      const double t = b[c];
      b[c] = b[piv];
      b[piv] = t;
      for (int r = c + 1; r < NC; ++r) {
        const double m = a[r][c] / a[c][c];
        for (int j = c; j < NC; ++j) a[r][j] -= m * a[c][j];
        b[r] -= m * b[c];
      }
    }
    for (int c = NC - 1; c >= 0; --c) {
      double s = b[c];
      for (int j = c + 1; j < NC; ++j) s -= a[c][j] * b[j];
      b[c] = s / a[c][c];
    }
    return true;
  }

  static void setNuMultipliers(const P& p, const W& ws, S& sol) {
    for (int i = 0; i < NC; ++i) {
      if (!p.cones[i].enabled || ws.apex[i]) continue;
      const Eigen::Matrix<double, CD, 1> w = p.cones[i].F * sol.x + p.cones[i].g;
      sol.z_cones[i] = (2.0 * ws.nu[i]) * w;
      sol.y_cones[i] = sol.z_cones[i].norm();
    }
  }

  // phi stays above d for huge nu: the cones and the polyhedron (almost surely) do not
  // intersect. The supporting half-spaces at the last x(nu) are valid for the cones; if
  // the polyhedron with them is infeasible the dual method returns a Farkas certificate.
  // Otherwise kIterationLimit with the best feasible point seen (if any).
  static SolveStatus capTest(const P& p, W& ws, S& sol, const Settings& st, const int* ids,
                             int count, int& iter, int max_iter, int outer, const double* phi,
                             bool have_best) {
    const Vec x_last = ws.x;
    ws.xk = ws.x;
    for (int i = 0; i < NC; ++i) {
      ws.nu[i] = 0.0;
      if (p.cones[i].enabled && !ws.apex[i] && phi[i] > p.cones[i].d) {
        ws.cut_on[i] = true;
        setCut(p, ws, i);
      }
    }
    int bad_id = -1;
    bool chol_ok = true;
    const GiResult g2 = evaluateNu(p, ws, st, ids, count, iter, max_iter, bad_id, chol_ok);
    if (!chol_ok) return invalid(p, ws, sol);
    if (g2 == GiResult::kInfeasible) return infeasible(p, ws, sol, bad_id, iter, outer);
    ws.x = have_best ? ws.best_x : x_last;
    return finish(p, ws, sol, SolveStatus::kIterationLimit, iter, outer, st);
  }

  // Solves the polyhedron with the supporting half-spaces of the violated cones at ws.x;
  // true (working set left holding the certificate, bad id in ws.warm_count) if that is
  // infeasible. Otherwise restores nu / x and returns false.
  static bool certificateProbe(const P& p, W& ws, const Settings& st, const int* ids, int count,
                               int& iter, int max_iter, const double* phi) {
    double nu_save[NC];
    const Vec x_save = ws.x;
    ws.xk = ws.x;
    for (int i = 0; i < NC; ++i) {
      nu_save[i] = ws.nu[i];
      ws.nu[i] = 0.0;
      if (p.cones[i].enabled && !ws.apex[i] && phi[i] > p.cones[i].d) {
        ws.cut_on[i] = true;
        setCut(p, ws, i);
      }
    }
    int bad_id = -1;
    bool chol_ok = true;
    const GiResult g = evaluateNu(p, ws, st, ids, count, iter, max_iter, bad_id, chol_ok);
    if (chol_ok && g == GiResult::kInfeasible) {
      ws.warm_count = bad_id;  // scratch: the caller passes it on (warm state is reset)
      return true;
    }
    for (int i = 0; i < NC; ++i) {
      ws.nu[i] = nu_save[i];
      ws.cut_on[i] = false;
    }
    ws.x = x_save;
    return false;
  }

  // Every enabled cone has c = 0: ||F x + g||^2 <= d^2 is a convex quadratic constraint
  // and x(nu) = argmin q(x) + sum nu_i (||F_i x + g_i||^2 - d_i^2) over the polyhedron is
  // a QP with Hessian H + 2 nu F^T F. The optimum is x(nu*) with nu* >= 0 complementary
  // to phi_i(nu) = ||F_i x(nu) + g_i|| <= d_i; phi is non-increasing in nu (convex
  // duality). Newton on psi_i = 1/phi_i - 1/d_i (nearly linear, as in the More-Sorensen
  // trust-region iteration): for a fixed working set dx/dnu_j = -J2 J2^T 2 F_j^T w_j, so
  // dpsi_i/dnu_j = 2 (J2^T F_i^T w_i).(J2^T F_j^T w_j) / phi_i^3; safeguarded by the
  // bracket [largest nu with phi > d, smallest nu with phi < d] (bisection / growth).
  static SolveStatus solveNu(const P& p, W& ws, S& sol, const Settings& st, int max_iter, int* ids,
                             int count, bool warm) {
    double lo[NC], hi[NC], phi[NC], ftf[NC];
    bool in_play[NC];
    double hscale = 0.0;
    for (int j = 0; j < N; ++j) hscale = std::fmax(hscale, std::fabs(p.H(j, j)));
    for (int i = 0; i < NC; ++i) {
      ws.nu[i] = 0.0;
      lo[i] = -1.0;
      hi[i] = kInf;
      phi[i] = 0.0;
      in_play[i] = false;
      ftf[i] = 0.0;
      if (!p.cones[i].enabled || ws.apex[i]) continue;
      ftf[i] = (p.cones[i].F.transpose() * p.cones[i].F).cwiseAbs().maxCoeff();
      if (warm && ws.warm_nu[i] > 0.0 && finite(ws.warm_nu[i])) ws.nu[i] = ws.warm_nu[i];
    }
    int iter = 0;
    bool have_best = false;
    double best_obj = kInf;
    bool multi = false, have_acc = false;
    double D_acc = 0.0, alpha = 1.0;
    double g_acc[NC] = {}, nu_acc[NC] = {}, dir[NC] = {};
    int acc_ids[N] = {};
    int acc_count = 0;
    for (int outer = 1; outer <= W::kMaxOuterIterations; ++outer) {
      int bad_id = -1;
      bool chol_ok = true;
      const GiResult gr = evaluateNu(p, ws, st, ids, count, iter, max_iter, bad_id, chol_ok);
      if (!chol_ok) {
        bool any_nu = false;
        for (int i = 0; i < NC; ++i) any_nu = any_nu || ws.nu[i] > 0.0;
        if (!any_nu) return invalid(p, ws, sol);  // H itself is not positive definite
        // H + 2 nu F^T F lost numerical definiteness: nu is huge, the cones are
        // (almost surely) out of reach. Certificate test at the last point.
        return capTest(p, ws, sol, st, ids, count, iter, max_iter, outer, phi, have_best);
      }
      if (gr == GiResult::kInfeasible) return infeasible(p, ws, sol, bad_id, iter, outer);
      if (gr == GiResult::kIterationLimit) {
        if (have_best) ws.x = ws.best_x;
        return finish(p, ws, sol, SolveStatus::kIterationLimit, iter, outer, st);
      }
      count = ws.iq;
      for (int k = 0; k < count; ++k) ids[k] = ws.active[k];

      bool converged = true;
      bool feasible = true;
      const double comp_tol = 1e-11 * std::fmax(1.0, std::fabs(objective(p, ws.x)));
      double psi[NC];
      Vec a[NC];
      for (int i = 0; i < NC; ++i) {
        psi[i] = 0.0;
        in_play[i] = false;
        if (!p.cones[i].enabled || ws.apex[i]) continue;
        const auto& cn = p.cones[i];
        const Eigen::Matrix<double, CD, 1> w = cn.F * ws.x + cn.g;
        phi[i] = w.norm();
        a[i].noalias() = cn.F.transpose() * w;
        const double gnorm = phi[i] > 0.0 ? a[i].norm() / phi[i] : 0.0;  // ||F^T u||
        const double scale = gnorm > 1e-12 ? gnorm : 1.0;
        const double viol = (phi[i] - cn.d) / scale;
        const double eps = std::fmax(1e-13 * cn.d, 1e-3 * st.feasibility_tol * scale);
        if (viol > st.feasibility_tol) feasible = false;
        if (phi[i] > cn.d) lo[i] = std::fmax(lo[i], ws.nu[i]);
        if (phi[i] < cn.d) hi[i] = std::fmin(hi[i], ws.nu[i]);
        if (phi[i] - cn.d > eps || (ws.nu[i] > 0.0 && cn.d - phi[i] > eps)) converged = false;
        // complementarity of the cone pair: y (d - ||w||) with y = 2 nu ||w||
        if (ws.nu[i] > 0.0 && 2.0 * ws.nu[i] * phi[i] * std::fabs(cn.d - phi[i]) > comp_tol)
          converged = false;
        in_play[i] = ws.nu[i] > 0.0 || phi[i] - cn.d > eps;
        psi[i] = (phi[i] > 0.0 ? 1.0 / phi[i] : kInf) - 1.0 / cn.d;
      }
      if (feasible) {
        const double obj = objective(p, ws.x);
        if (obj < best_obj) {
          best_obj = obj;
          ws.best_x = ws.x;
          have_best = true;
        }
      }
      if (converged) {
        const SolveStatus s = finish(p, ws, sol, SolveStatus::kOptimal, iter, outer, st);
        setNuMultipliers(p, ws, sol);
        for (int i = 0; i < NC; ++i) ws.warm_nu[i] = ws.nu[i];
        return s;
      }
      // Newton step on psi over the cones in play.
      double jac[NC][NC];
      double rhs[NC];
      Vec v[NC];
      for (int i = 0; i < NC; ++i) {
        v[i].setZero();
        rhs[i] = 0.0;
        for (int j = 0; j < NC; ++j) jac[i][j] = 0.0;
        if (!in_play[i]) continue;
        for (int k = ws.iq; k < N; ++k) v[i](k) = ws.J.col(k).dot(a[i]);
      }
      for (int i = 0; i < NC; ++i) {
        if (!in_play[i]) continue;
        rhs[i] = -psi[i];
        const double p3 = phi[i] * phi[i] * phi[i];
        for (int j = 0; j < NC; ++j) {
          if (in_play[j]) jac[i][j] = 2.0 * v[i].dot(v[j]) / p3;
        }
      }
      // The bracket is a valid safeguard only for one cone in play (phi_i depends on all nu).
      int n_play = 0;
      for (int i = 0; i < NC; ++i) n_play += in_play[i] ? 1 : 0;
      if (n_play >= 2) multi = true;
      if (multi) {
        // Several cones: projected Newton ascent on the concave dual function
        // D(nu) = q(x(nu)) + sum nu_i (phi_i^2 - d_i^2), gradient phi_i^2 - d_i^2,
        // Hessian -4 V^T V (V = J2^T F^T w, fixed working set), Armijo backtracking.
        double Dv = objective(p, ws.x);
        for (int i = 0; i < NC; ++i) {
          if (p.cones[i].enabled && !ws.apex[i])
            Dv += ws.nu[i] * (phi[i] * phi[i] - p.cones[i].d * p.cones[i].d);
        }
        if (have_acc) {
          double gd = 0.0;
          for (int i = 0; i < NC; ++i) gd += g_acc[i] * (ws.nu[i] - nu_acc[i]);
          if (Dv < D_acc + 1e-4 * gd - 1e-15 * std::fabs(D_acc) && alpha > 1e-8) {
            alpha *= 0.5;
            for (int i = 0; i < NC; ++i) ws.nu[i] = std::fmax(0.0, nu_acc[i] + alpha * dir[i]);
            count = acc_count;
            for (int k = 0; k < count; ++k) ids[k] = acc_ids[k];
            continue;
          }
        }
        have_acc = true;
        D_acc = Dv;
        acc_count = count;
        for (int k = 0; k < count; ++k) acc_ids[k] = ids[k];
        bool free_set[NC];
        for (int i = 0; i < NC; ++i) {
          nu_acc[i] = ws.nu[i];
          g_acc[i] = 0.0;
          free_set[i] = false;
          dir[i] = 0.0;
          if (!p.cones[i].enabled || ws.apex[i]) continue;
          g_acc[i] = phi[i] * phi[i] - p.cones[i].d * p.cones[i].d;
          free_set[i] = ws.nu[i] > 0.0 || g_acc[i] > 0.0;
          if (free_set[i] && !in_play[i]) {
            for (int k = ws.iq; k < N; ++k) v[i](k) = ws.J.col(k).dot(a[i]);
          }
        }
        double hm[NC][NC];
        for (int i = 0; i < NC; ++i) {
          dir[i] = free_set[i] ? g_acc[i] : 0.0;
          for (int j = 0; j < NC; ++j)
            hm[i][j] = (free_set[i] && free_set[j]) ? 4.0 * v[i].dot(v[j]) : 0.0;
        }
        if (!smallSolve(hm, dir, free_set)) {
          // Singular (a cone pinned by the working set): scaled gradient step.
          for (int i = 0; i < NC; ++i) {
            const double sc = hscale / (2.0 * (ftf[i] > 0.0 ? ftf[i] : 1.0));
            dir[i] =
                free_set[i] ? g_acc[i] * sc / std::fmax(p.cones[i].d * p.cones[i].d, 1e-300) : 0.0;
          }
        }
        alpha = 1.0;
        bool cap = false;
        // Growth limit (nu at most x10 per round, from the scale seed): a nearly singular
        // V^T V would otherwise throw nu far away and cost many backtracking rounds.
        double shrink = 1.0;
        for (int i = 0; i < NC; ++i) {
          const double seed = hscale / (2.0 * (ftf[i] > 0.0 ? ftf[i] : 1.0));
          const double nu_lim = 10.0 * std::fmax(nu_acc[i], seed);
          if (!finite(dir[i])) dir[i] = nu_lim - nu_acc[i];
          if (nu_acc[i] + dir[i] > nu_lim)
            shrink = std::fmin(shrink, (nu_lim - nu_acc[i]) / dir[i]);
          const double nu_max = 1e12 * seed;
          cap = cap || nu_acc[i] > nu_max;
        }
        for (int i = 0; i < NC; ++i) {
          dir[i] *= shrink;
          ws.nu[i] = std::fmax(0.0, nu_acc[i] + dir[i]);
        }
        if (cap) return capTest(p, ws, sol, st, ids, count, iter, max_iter, outer, phi, have_best);
        // Large multipliers: try the half-space certificate every third round (jointly
        // infeasible cones), continue the search if it does not prove infeasibility.
        bool large = false;
        for (int i = 0; i < NC; ++i)
          large = large || nu_acc[i] > 1e4 * hscale / (2.0 * (ftf[i] > 0.0 ? ftf[i] : 1.0));
        if (large && outer % 3 == 0 && certificateProbe(p, ws, st, ids, count, iter, max_iter, phi))
          return infeasible(p, ws, sol, ws.warm_count, iter, outer);
        continue;
      }
      const bool newton_ok = smallSolve(jac, rhs, in_play);
      const bool bracketed = n_play == 1;
      bool capped = false;
      for (int i = 0; i < NC; ++i) {
        if (!p.cones[i].enabled || ws.apex[i]) continue;
        if (!in_play[i]) {
          ws.nu[i] = 0.0;
          continue;
        }
        double prop = newton_ok ? ws.nu[i] + rhs[i] : -kInf;
        if (!bracketed) {
          lo[i] = -1.0;
          hi[i] = kInf;
          if (finite(prop) && prop < 0.0) prop = 0.0;
        }
        if (prop < 0.0 && lo[i] < 0.0) prop = 0.0;
        const bool inside = finite(prop) && prop > (lo[i] >= 0.0 ? lo[i] : -1.0) && prop < hi[i];
        if (!inside) {
          if (hi[i] < kInf) {
            prop = lo[i] >= 0.0 ? 0.5 * (lo[i] + hi[i]) : 0.0;
          } else {
            const double seed = hscale / (2.0 * (ftf[i] > 0.0 ? ftf[i] : 1.0));
            prop = std::fmax(4.0 * ws.nu[i], seed);
          }
        }
        const double nu_max = 1e12 * hscale / (2.0 * (ftf[i] > 0.0 ? ftf[i] : 1.0));
        if (prop > nu_max) capped = true;
        ws.nu[i] = prop;
      }
      if (capped) return capTest(p, ws, sol, st, ids, count, iter, max_iter, outer, phi, have_best);
    }
    // Rounds exhausted: try the half-space certificate at the last point (infeasible
    // problems end here when nu grows slowly), else kIterationLimit with the best point.
    return capTest(p, ws, sol, st, ids, count, iter, max_iter, W::kMaxOuterIterations, phi,
                   have_best);
  }

  static SolveStatus solve(const P& p, W& ws, S& sol, const Settings& st) {
    if (!validate(p)) return invalid(p, ws, sol);
    int max_iter = W::kMaxIterations;
    if (st.max_iterations > 0 && st.max_iterations < max_iter) max_iter = st.max_iterations;
    sol.infeasible_constraint = -1;

    // Per-solve constraint data.
    for (int r = 0; r < M; ++r) ws.row_norm(r) = p.A.row(r).norm();
    for (int i = 0; i < NC; ++i) {
      ws.cut_on[i] = false;
      ws.apex[i] = false;
      ws.mu[i] = 0.0;
      ws.cut_n[i].setZero();
      ws.cut_b[i] = 0.0;
      ws.cut_norm[i] = 0.0;
      ws.apex_norm[i].setZero();
    }
    ws.iq = 0;
    ws.x.setZero();
    ws.r.setZero();
    for (int r = 0; r < M; ++r) {
      // A zero row constrains nothing if 0 is in [lbA, ubA], else the problem is infeasible.
      if (ws.row_norm(r) > 0.0) continue;
      if (p.lbA(r) > 0.0 || p.ubA(r) < 0.0) {
        sol = S();
        return infeasible(p, ws, sol, -1, 0, 0);
      }
    }
    for (int i = 0; i < NC; ++i) {
      const auto& cn = p.cones[i];
      if (!cn.enabled) continue;
      const double fmax = cn.F.cwiseAbs().maxCoeff();
      if (cn.c.cwiseAbs().maxCoeff() == 0.0 &&
          cn.d <= st.feasibility_tol * (fmax > 1.0 ? fmax : 1.0)) {
        // Zero-energy cone: F x + g = 0, solved as equality rows (apex is not smooth).
        if (cn.d < 0.0) {
          sol = S();
          return infeasible(p, ws, sol, -1, 0, 0);
        }
        ws.apex[i] = true;
        for (int k = 0; k < CD; ++k) {
          ws.apex_norm[i](k) = cn.F.row(k).norm();
          if (ws.apex_norm[i](k) == 0.0 && cn.g(k) != 0.0) {
            sol = S();
            return infeasible(p, ws, sol, -1, 0, 0);
          }
        }
      }
    }

    int ids[N];
    int count = 0;
    const bool warm = st.warm_start && ws.warm_valid;
    if (warm) {
      count = ws.warm_count;
      for (int k = 0; k < count; ++k) ids[k] = ws.warm_active[k];
    }
    bool all_c_zero = true;
    for (int i = 0; i < NC; ++i) {
      const auto& cn = p.cones[i];
      if (cn.enabled && !ws.apex[i] && cn.c.cwiseAbs().maxCoeff() != 0.0) all_c_zero = false;
    }
    if (all_c_zero) return solveNu(p, ws, sol, st, max_iter, ids, count, warm);
    for (int i = 0; i < NC; ++i) ws.warm_nu[i] = 0.0;
    if (warm) {
      ws.xk = ws.warm_x;
      for (int i = 0; i < NC; ++i) {
        if (p.cones[i].enabled && !ws.apex[i] && ws.warm_cut[i]) {
          ws.cut_on[i] = true;
          ws.mu[i] = ws.warm_mu[i];
        }
      }
    }

    int iter = 0;
    bool factor_plain = false;  // factorisation valid for H (no curvature) and in use
    for (int outer = 1; outer <= W::kMaxOuterIterations; ++outer) {
      for (int i = 0; i < NC; ++i) {
        if (ws.cut_on[i]) setCut(p, ws, i);
      }
      bool cut_in_ws = false;
      for (int k = 0; k < ws.iq; ++k) {
        const int kind = ws.active[k] >> 1;
        cut_in_ws = cut_in_ws || (kind >= kRowEnd && kind < kCutEnd);
      }
      const bool curved = buildHessian(p, ws);
      if (!(factor_plain && !curved && !cut_in_ws)) {
        if (!cholesky(ws.Hk, ws.L)) {
          if (outer == 1 || !curved) return invalid(p, ws, sol);
          // Curvature made the factorisation fail numerically: drop it.
          for (int i = 0; i < NC; ++i) ws.mu[i] = 0.0;
          (void)buildHessian(p, ws);
          if (!cholesky(ws.Hk, ws.L)) return invalid(p, ws, sol);
        }
        initFactor(ws, ws.fk);
        buildWorkingSet(p, ws, ids, count, st.dependency_tol);
        factor_plain = !curved;
      }
      int bad_id = -1;
      const GiResult gr = runGi(p, ws, st, iter, max_iter, bad_id);
      if (gr == GiResult::kInfeasible) return infeasible(p, ws, sol, bad_id, iter, outer);
      if (gr == GiResult::kIterationLimit)
        return finish(p, ws, sol, SolveStatus::kIterationLimit, iter, outer, st);

      // Conic KKT test at the new point.
      bool any_cone = false;
      double cone_viol = 0.0;
      for (int i = 0; i < NC; ++i) {
        if (!p.cones[i].enabled || ws.apex[i]) continue;
        const double v = coneViolation(p, i, ws.x, nullptr, nullptr);
        cone_viol = std::fmax(cone_viol, v);
        if (v > st.feasibility_tol || ws.cut_on[i]) any_cone = true;
      }
      if (!any_cone) return finish(p, ws, sol, SolveStatus::kOptimal, iter, outer, st);
      const double step = (ws.x - ws.xk).cwiseAbs().maxCoeff();
      const double xs = 1.0 + ws.x.cwiseAbs().maxCoeff();
      if (cone_viol <= st.feasibility_tol &&
          (stationarity(p, ws) <= st.stationarity_tol || step <= 1e-14 * xs)) {
        return finish(p, ws, sol, SolveStatus::kOptimal, iter, outer, st);
      }
      // Next round: linearise at the new point with the new multipliers.
      for (int i = 0; i < NC; ++i) ws.mu[i] = 0.0;
      for (int k = 0; k < ws.iq; ++k) {
        const int kind = ws.active[k] >> 1;
        if (kind >= kRowEnd && kind < kCutEnd) ws.mu[kind - kRowEnd] = ws.u[k];
      }
      for (int i = 0; i < NC; ++i) {
        if (!p.cones[i].enabled || ws.apex[i]) continue;
        if (coneViolation(p, i, ws.x, nullptr, nullptr) > st.feasibility_tol) ws.cut_on[i] = true;
      }
      ws.xk = ws.x;
      count = ws.iq;
      for (int k = 0; k < count; ++k) ids[k] = ws.active[k];
    }
    return finish(p, ws, sol, SolveStatus::kIterationLimit, iter, W::kMaxOuterIterations, st);
  }
};

}  // namespace detail

// Solves the problem (see the method notes at the top of this file). Allocation-free,
// bounded by Workspace::kMaxIterations active-set steps and kMaxOuterIterations cone
// rounds. The workspace carries the warm-start state from one call to the next.
template <int N, int M, int NC, int CD>
[[nodiscard]] SolveStatus solve(const Problem<N, M, NC, CD>& problem,
                                Workspace<N, M, NC, CD>& workspace,
                                Solution<N, M, NC, CD>& solution, const Settings& settings) {
  return detail::Engine<N, M, NC, CD>::solve(problem, workspace, solution, settings);
}

}  // namespace lwr::qp
