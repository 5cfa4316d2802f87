// Benchmark: lwr::qp::solve vs Ipopt (TNLP interface) on the same controller-shaped
// problems (LWR4 along a smooth joint path, 1 ms ticks, eq. 10-13), cold and warm,
// without and with one energy cone (whole-arm kinetic energy ||L^T qdot+|| <= sqrt(2E)).
// Timings are per solve with steady_clock; median, p99.9 and max are computed here (not a
// pass/fail test). Run: build/<dir>/tests/qp/bench_qp
#include <benchmark/benchmark.h>

#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <vector>

#include "lwr/qp/solver.hpp"
#include "qp_problem_set.hpp"

namespace {

using namespace lwr::qp;
constexpr int kN = 7, kM = 16, kNC = 1, kCD = 7;
using P = Problem<kN, kM, kNC, kCD>;
using Vec = Eigen::Matrix<double, kN, 1>;
using Mat = Eigen::Matrix<double, kN, kN>;

std::vector<P> makeSequence(int ticks, bool cone) {
  lwr::Model<double> model = lwr::makeLwr4Model<double>();
  lwr::Data<double> data;
  std::vector<P> out;
  for (int k = 0; k < ticks; ++k) {
    const double t = 1e-3 * k;
    Vec q, qd;
    for (int j = 0; j < kN; ++j) {
      q(j) = 0.6 * std::sin(0.8 * t + j);
      qd(j) = 0.48 * std::cos(0.8 * t + j);
    }
    if (!lwr::ok(lwr::updateModel(model, data, q, qd))) continue;
    P p;
    const Mat Minv = data.M.inverse();
    const Eigen::Matrix<double, 6, kN> G = data.J_ee * Minv;
    Eigen::Matrix<double, 6, 1> xdd;
    for (int r = 0; r < 6; ++r) xdd(r) = 400.0 * std::sin(2.0 * t + r);
    const Mat GQG = G.transpose() * G;
    p.H = 2.0 * (GQG + 1e-5 * GQG.trace() / kN * Mat::Identity());
    p.H = (0.5 * (p.H + p.H.transpose())).eval();
    p.f = -2.0 * G.transpose() * (xdd + G * data.b - data.Jdot_qd_ee);
    const Vec Mb = Minv * data.b;
    for (int j = 0; j < kN; ++j) {
      p.lb(j) = -lwr::robot_params::joints[j].torque_max_Nm;
      p.ub(j) = lwr::robot_params::joints[j].torque_max_Nm;
      p.A.row(j) = 1e-3 * Minv.row(j);
      p.lbA(j) = -0.485 - qd(j) + 1e-3 * Mb(j);
      p.ubA(j) = 0.485 - qd(j) + 1e-3 * Mb(j);
      p.A.row(kN + j) = 0.5e-6 * Minv.row(j);
      const double base = q(j) + 1e-3 * qd(j) - 0.5e-6 * Mb(j);
      p.lbA(kN + j) = lwr::robot_params::joints[j].position_min_rad - base;
      p.ubA(kN + j) = lwr::robot_params::joints[j].position_max_rad - base;
    }
    if (cone) {
      const Mat Lt = data.L.transpose();
      p.cones[0].enabled = true;
      p.cones[0].F = 1e-3 * Lt * Minv;
      p.cones[0].g = Lt * (qd - 1e-3 * Mb);
      p.cones[0].d = std::sqrt(qd.dot(data.M * qd)) * 0.999;
    }
    out.push_back(p);
  }
  return out;
}

// Ipopt: same problem; the cone as the smooth convex ||F x + g||^2 <= d^2 (c = 0).
class QpNlp : public Ipopt::TNLP {
 public:
  const P* p = nullptr;
  Vec x_start = Vec::Zero();
  std::vector<double> z_l, z_u, lam;
  bool have_duals = false;
  Vec x_sol = Vec::Zero();
  int m_rows = 0;
  bool cone = false;

  void setProblem(const P& prob) {
    p = &prob;
    cone = prob.cones[0].enabled;
    m_rows = kM + (cone ? 1 : 0);
  }
  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_j, Ipopt::Index& nnz_h,
                    IndexStyleEnum& style) override {
    n = kN;
    m = m_rows;
    nnz_j = m_rows * kN;
    nnz_h = kN * (kN + 1) / 2;
    style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Ipopt::Index, Ipopt::Number* xl, Ipopt::Number* xu, Ipopt::Index,
                       Ipopt::Number* gl, Ipopt::Number* gu) override {
    for (int j = 0; j < kN; ++j) {
      xl[j] = p->lb(j);
      xu[j] = p->ub(j);
    }
    for (int r = 0; r < kM; ++r) {
      gl[r] = std::isfinite(p->lbA(r)) ? p->lbA(r) : -1e19;
      gu[r] = std::isfinite(p->ubA(r)) ? p->ubA(r) : 1e19;
    }
    if (cone) {
      gl[kM] = -1e19;
      gu[kM] = p->cones[0].d * p->cones[0].d;
    }
    return true;
  }
  bool get_starting_point(Ipopt::Index, bool init_x, Ipopt::Number* x, bool init_z,
                          Ipopt::Number* zl, Ipopt::Number* zu, Ipopt::Index m, bool init_lambda,
                          Ipopt::Number* l) override {
    if (init_x)
      for (int j = 0; j < kN; ++j) x[j] = x_start(j);
    if (init_z && have_duals)
      for (int j = 0; j < kN; ++j) {
        zl[j] = z_l[static_cast<std::size_t>(j)];
        zu[j] = z_u[static_cast<std::size_t>(j)];
      }
    if (init_lambda && have_duals)
      for (int r = 0; r < m; ++r) l[r] = lam[static_cast<std::size_t>(r)];
    return true;
  }
  bool eval_f(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Number& obj) override {
    const Eigen::Map<const Vec> v(x);
    obj = 0.5 * v.dot(p->H * v) + p->f.dot(v);
    return true;
  }
  bool eval_grad_f(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Number* g) override {
    const Eigen::Map<const Vec> v(x);
    Eigen::Map<Vec> gv(g);
    gv = p->H * v + p->f;
    return true;
  }
  bool eval_g(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Index, Ipopt::Number* g) override {
    const Eigen::Map<const Vec> v(x);
    for (int r = 0; r < kM; ++r) g[r] = p->A.row(r).dot(v);
    if (cone) g[kM] = (p->cones[0].F * v + p->cones[0].g).squaredNorm();
    return true;
  }
  bool eval_jac_g(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Index, Ipopt::Index,
                  Ipopt::Index* ir, Ipopt::Index* jc, Ipopt::Number* val) override {
    if (val == nullptr) {
      for (int r = 0; r < m_rows; ++r)
        for (int j = 0; j < kN; ++j) {
          ir[r * kN + j] = r;
          jc[r * kN + j] = j;
        }
      return true;
    }
    for (int r = 0; r < kM; ++r)
      for (int j = 0; j < kN; ++j) val[r * kN + j] = p->A(r, j);
    if (cone) {
      const Eigen::Map<const Vec> v(x);
      const Vec gr = 2.0 * p->cones[0].F.transpose() * (p->cones[0].F * v + p->cones[0].g);
      for (int j = 0; j < kN; ++j) val[kM * kN + j] = gr(j);
    }
    return true;
  }
  bool eval_h(Ipopt::Index, const Ipopt::Number*, bool, Ipopt::Number of, Ipopt::Index,
              const Ipopt::Number* l, bool, Ipopt::Index, Ipopt::Index* ir, Ipopt::Index* jc,
              Ipopt::Number* val) override {
    int k = 0;
    if (val == nullptr) {
      for (int i = 0; i < kN; ++i)
        for (int j = 0; j <= i; ++j) {
          ir[k] = i;
          jc[k++] = j;
        }
      return true;
    }
    Mat Hl = of * p->H;
    if (cone) Hl += l[kM] * 2.0 * p->cones[0].F.transpose() * p->cones[0].F;
    for (int i = 0; i < kN; ++i)
      for (int j = 0; j <= i; ++j) val[k++] = Hl(i, j);
    return true;
  }
  void finalize_solution(Ipopt::SolverReturn, Ipopt::Index, const Ipopt::Number* x,
                         const Ipopt::Number* zl, const Ipopt::Number* zu, Ipopt::Index m,
                         const Ipopt::Number*, const Ipopt::Number* l, Ipopt::Number,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    for (int j = 0; j < kN; ++j) x_sol(j) = x[j];
    z_l.assign(zl, zl + kN);
    z_u.assign(zu, zu + kN);
    lam.assign(l, l + m);
    have_duals = true;
  }
};

struct Stats {
  double median_us, p999_us, max_us, mean_iter;
  int max_iter;
};

Stats summarise(std::vector<double>& t_us, const std::vector<int>& it) {
  std::sort(t_us.begin(), t_us.end());
  Stats s{};
  s.median_us = t_us[t_us.size() / 2];
  s.p999_us = t_us[std::min(t_us.size() - 1,
                            static_cast<std::size_t>(0.999 * static_cast<double>(t_us.size())))];
  s.max_us = t_us.back();
  long sum = 0;
  for (int v : it) {
    sum += v;
    s.max_iter = std::max(s.max_iter, v);
  }
  s.mean_iter = double(sum) / static_cast<double>(it.size());
  return s;
}

void report(const char* name, const Stats& s) {
  std::printf("%-28s median %9.3f us  p99.9 %9.3f us  max %9.3f us  iterations mean %.2f max %d\n",
              name, s.median_us, s.p999_us, s.max_us, s.mean_iter, s.max_iter);
}

Stats runOurs(const std::vector<P>& seq, bool warm, int reps) {
  Workspace<kN, kM, kNC, kCD> ws;
  Solution<kN, kM, kNC, kCD> sol;
  Settings st;
  st.warm_start = warm;
  std::vector<double> t;
  std::vector<int> it;
  for (int r = 0; r < reps; ++r) {
    ws.reset();
    for (const P& p : seq) {
      const auto a = std::chrono::steady_clock::now();
      const SolveStatus s = solve(p, ws, sol, st);
      const auto b = std::chrono::steady_clock::now();
      benchmark::DoNotOptimize(s);
      benchmark::DoNotOptimize(sol.x.data());
      t.push_back(std::chrono::duration<double, std::micro>(b - a).count());
      it.push_back(sol.iterations);
    }
  }
  return summarise(t, it);
}

Stats runIpopt(const std::vector<P>& seq, bool warm, int count) {
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->Options()->SetIntegerValue("print_level", 0);
  app->Options()->SetStringValue("sb", "yes");
  app->Options()->SetNumericValue("tol", 1e-9);
  app->Options()->SetStringValue("hessian_constant", "yes");
  app->Options()->SetStringValue("mu_strategy", "adaptive");
  if (warm) {
    app->Options()->SetStringValue("warm_start_init_point", "yes");
    app->Options()->SetNumericValue("warm_start_bound_push", 1e-9);
    app->Options()->SetNumericValue("warm_start_mult_bound_push", 1e-9);
    app->Options()->SetNumericValue("mu_init", 1e-6);
  }
  if (app->Initialize() != Ipopt::Solve_Succeeded) std::abort();
  Ipopt::SmartPtr<QpNlp> nlp = new QpNlp();
  std::vector<double> t;
  std::vector<int> it;
  for (int k = 0; k < count && k < static_cast<int>(seq.size()); ++k) {
    nlp->setProblem(seq[static_cast<std::size_t>(k)]);
    if (!warm) {
      nlp->x_start.setZero();
      nlp->have_duals = false;
    } else {
      nlp->x_start = nlp->x_sol;
    }
    const auto a = std::chrono::steady_clock::now();
    const Ipopt::ApplicationReturnStatus s = app->OptimizeTNLP(nlp);
    const auto b = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(s);
    t.push_back(std::chrono::duration<double, std::micro>(b - a).count());
    it.push_back(Ipopt::IsValid(app->Statistics()) ? app->Statistics()->IterationCount() : -1);
  }
  return summarise(t, it);
}

// Agreement check on the sequence (so the timings compare equal answers).
double maxDiffVsIpopt(const std::vector<P>& seq, int count) {
  Workspace<kN, kM, kNC, kCD> ws;
  Solution<kN, kM, kNC, kCD> sol;
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->Options()->SetIntegerValue("print_level", 0);
  app->Options()->SetStringValue("sb", "yes");
  app->Options()->SetNumericValue("tol", 1e-10);
  app->Options()->SetStringValue("hessian_constant", "yes");
  (void)app->Initialize();
  Ipopt::SmartPtr<QpNlp> nlp = new QpNlp();
  double worst = 0;
  for (int k = 0; k < count && k < static_cast<int>(seq.size()); ++k) {
    nlp->setProblem(seq[static_cast<std::size_t>(k)]);
    nlp->x_start.setZero();
    nlp->have_duals = false;
    (void)app->OptimizeTNLP(nlp);
    (void)solve(seq[static_cast<std::size_t>(k)], ws, sol, Settings());
    worst = std::max(worst, (sol.x - nlp->x_sol).cwiseAbs().maxCoeff() /
                                std::max(1.0, nlp->x_sol.cwiseAbs().maxCoeff()));
  }
  return worst;
}

void BM_QpWarmNoCone(benchmark::State& state) {
  static const std::vector<P> seq = makeSequence(2000, false);
  Workspace<kN, kM, kNC, kCD> ws;
  Solution<kN, kM, kNC, kCD> sol;
  std::size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(solve(seq[k], ws, sol, Settings()));
    k = (k + 1) % seq.size();
  }
}
BENCHMARK(BM_QpWarmNoCone);

void BM_QpWarmCone(benchmark::State& state) {
  static const std::vector<P> seq = makeSequence(2000, true);
  Workspace<kN, kM, kNC, kCD> ws;
  Solution<kN, kM, kNC, kCD> sol;
  std::size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(solve(seq[k], ws, sol, Settings()));
    k = (k + 1) % seq.size();
  }
}
BENCHMARK(BM_QpWarmCone);

}  // namespace

int main(int argc, char** argv) {
  const std::vector<P> plain = makeSequence(5000, false);
  const std::vector<P> cone = makeSequence(5000, true);
  std::printf("controller-shaped sequence: %zu ticks (N=7, 14 rows + 7 torque bounds)\n",
              plain.size());
  report("lwr::qp cold, no cone", runOurs(plain, false, 4));
  report("lwr::qp warm, no cone", runOurs(plain, true, 4));
  report("lwr::qp cold, cone", runOurs(cone, false, 4));
  report("lwr::qp warm, cone", runOurs(cone, true, 4));
  report("Ipopt cold, no cone", runIpopt(plain, false, 60));
  report("Ipopt warm, no cone", runIpopt(plain, true, 60));
  report("Ipopt cold, cone", runIpopt(cone, false, 60));
  report("Ipopt warm, cone", runIpopt(cone, true, 60));
  std::printf("max |x_ours - x_ipopt| / max(1,|x|): no cone %.2e, cone %.2e (Ipopt tol 1e-10)\n",
              maxDiffVsIpopt(plain, 30), maxDiffVsIpopt(cone, 30));
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  return 0;
}
