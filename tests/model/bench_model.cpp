// Model timings, side by side with Orocos KDL computing the same quantities (host only).
// Run: build/<dir>/tests/model/bench_model --benchmark_repetitions=5
// --benchmark_report_aggregates_only=true States cycle through 256 random samples within the limits
// (no constant folding, realistic branch/cache behaviour). Not a pass/fail test: timings are
// reported, never asserted.
#include <benchmark/benchmark.h>

#include <Eigen/Cholesky>
#include <cstdio>
#include <cstdlib>
#include <kdl/chaindynparam.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainidsolver_recursive_newton_euler.hpp>
#include <kdl/chainjnttojacdotsolver.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <string>
#include <vector>

#include "kdl_from_urdf.hpp"
#include "model_test_utils.hpp"

namespace {

using lwr::kDof;
using V7 = lwr::Vec7<double>;

constexpr int kStates = 256;
constexpr std::size_t kStateMask = kStates - 1;  // kStates is a power of two

struct States {
  std::vector<V7> q, qd, qdd;
  std::vector<KDL::JntArray> kq, kqd, kqdd;
  States() {
    const lwr::Model<double> m = lwr::makeLwr4Model<double>();
    lwr::test::StateSampler s(42);
    for (int i = 0; i < kStates; ++i) {
      q.push_back(s.q(m));
      qd.push_back(s.qd(m));
      qdd.push_back(s.qdd(10.0));
      KDL::JntArray a(kDof), b(kDof), c(kDof);
      for (int j = 0; j < kDof; ++j) {
        const unsigned k = static_cast<unsigned>(j);
        a(k) = q.back()(j);
        b(k) = qd.back()(j);
        c(k) = qdd.back()(j);
      }
      kq.push_back(a);
      kqd.push_back(b);
      kqdd.push_back(c);
    }
  }
};
const States& states() {
  static const States s;
  return s;
}

const KDL::Chain& chain() {
  static KDL::Chain c = [] {
    KDL::Chain ch;
    std::string err;
    if (!lwr::test::kdlChainFromUrdf(LWR_URDF_PATH, "world", "link_7", ch, &err)) {
      std::fprintf(stderr, "KDL chain: %s\n", err.c_str());
      std::abort();
    }
    return ch;
  }();
  return c;
}

// ---------------------------------------------------------------- firmware model
const lwr::Model<double> kModel = lwr::makeLwr4Model<double>();

void BM_Lwr_UpdateModel(benchmark::State& st) {
  lwr::Data<double> d;
  const States& s = states();
  std::size_t i = 0;
  for (auto _ : st) {
    benchmark::DoNotOptimize(lwr::updateModel(kModel, d, s.q[i], s.qd[i]));
    benchmark::ClobberMemory();
    i = (i + 1) & kStateMask;
  }
}
BENCHMARK(BM_Lwr_UpdateModel);

void BM_Lwr_ForwardKinematics(benchmark::State& st) {
  lwr::Data<double> d;
  const States& s = states();
  std::size_t i = 0;
  for (auto _ : st) {
    benchmark::DoNotOptimize(lwr::forwardKinematics(kModel, d, s.q[i]));
    benchmark::ClobberMemory();
    i = (i + 1) & kStateMask;
  }
}
BENCHMARK(BM_Lwr_ForwardKinematics);

void BM_Lwr_PointJacobian(benchmark::State& st) {  // FK done outside the loop
  lwr::Data<double> d;
  (void)lwr::forwardKinematics(kModel, d, states().q[3]);
  lwr::Mat6x7<double> J;
  const lwr::Vec3<double> p(0.01, 0.02, 0.05);
  for (auto _ : st) {
    benchmark::DoNotOptimize(lwr::pointJacobian(kModel, d, 7, p, J));
    benchmark::DoNotOptimize(J.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_Lwr_PointJacobian);

void BM_Lwr_PointJdotQdot(benchmark::State& st) {  // FK done outside the loop
  lwr::Data<double> d;
  const States& s = states();
  (void)lwr::forwardKinematics(kModel, d, s.q[3]);
  lwr::Vec6<double> a;
  const lwr::Vec3<double> p(0.01, 0.02, 0.05);
  std::size_t i = 0;
  for (auto _ : st) {
    benchmark::DoNotOptimize(lwr::pointJdotQdot(kModel, d, 7, p, s.qd[i], a));
    benchmark::DoNotOptimize(a.data());
    benchmark::ClobberMemory();
    i = (i + 1) & kStateMask;
  }
}
BENCHMARK(BM_Lwr_PointJdotQdot);

void BM_Lwr_MassMatrix(benchmark::State& st) {  // includes its own FK
  lwr::Data<double> d;
  const States& s = states();
  std::size_t i = 0;
  for (auto _ : st) {
    benchmark::DoNotOptimize(lwr::computeMassMatrix(kModel, d, s.q[i]));
    benchmark::ClobberMemory();
    i = (i + 1) & kStateMask;
  }
}
BENCHMARK(BM_Lwr_MassMatrix);

void BM_Lwr_Cholesky(benchmark::State& st) {
  lwr::Data<double> d;
  (void)lwr::computeMassMatrix(kModel, d, states().q[5]);
  for (auto _ : st) {
    benchmark::DoNotOptimize(lwr::choleskyFactor(d));
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_Lwr_Cholesky);

void BM_Lwr_NonLinearEffects(benchmark::State& st) {  // b = C qd + g, includes its own FK
  lwr::Data<double> d;
  const States& s = states();
  std::size_t i = 0;
  for (auto _ : st) {
    benchmark::DoNotOptimize(lwr::nonLinearEffects(kModel, d, s.q[i], s.qd[i]));
    benchmark::ClobberMemory();
    i = (i + 1) & kStateMask;
  }
}
BENCHMARK(BM_Lwr_NonLinearEffects);

void BM_Lwr_Gravity(benchmark::State& st) {
  lwr::Data<double> d;
  const States& s = states();
  std::size_t i = 0;
  for (auto _ : st) {
    benchmark::DoNotOptimize(lwr::computeGravity(kModel, d, s.q[i]));
    benchmark::ClobberMemory();
    i = (i + 1) & kStateMask;
  }
}
BENCHMARK(BM_Lwr_Gravity);

void BM_Lwr_Rnea(benchmark::State& st) {
  lwr::Data<double> d;
  const States& s = states();
  V7 tau;
  std::size_t i = 0;
  for (auto _ : st) {
    benchmark::DoNotOptimize(lwr::rnea(kModel, d, s.q[i], s.qd[i], s.qdd[i], tau));
    benchmark::DoNotOptimize(tau.data());
    benchmark::ClobberMemory();
    i = (i + 1) & kStateMask;
  }
}
BENCHMARK(BM_Lwr_Rnea);

// ---------------------------------------------------------------- KDL, same quantities
const KDL::Vector kGravity(0.0, 0.0, -9.81);

void BM_Kdl_ForwardKinematics(benchmark::State& st) {
  KDL::ChainFkSolverPos_recursive fk(chain());
  KDL::Frame F;
  const States& s = states();
  std::size_t i = 0;
  for (auto _ : st) {
    benchmark::DoNotOptimize(fk.JntToCart(s.kq[i], F));
    benchmark::DoNotOptimize(F);
    i = (i + 1) & kStateMask;
  }
}
BENCHMARK(BM_Kdl_ForwardKinematics);

void BM_Kdl_Jacobian(benchmark::State& st) {  // KDL computes its own FK inside
  KDL::ChainJntToJacSolver js(chain());
  KDL::Jacobian J(kDof);
  const States& s = states();
  std::size_t i = 0;
  for (auto _ : st) {
    benchmark::DoNotOptimize(js.JntToJac(s.kq[i], J));
    benchmark::DoNotOptimize(J.data.data());
    i = (i + 1) & kStateMask;
  }
}
BENCHMARK(BM_Kdl_Jacobian);

void BM_Kdl_JacDotQdot(benchmark::State& st) {
  KDL::ChainJntToJacDotSolver jd(chain());
  KDL::Twist t;
  const States& s = states();
  std::size_t i = 0;
  for (auto _ : st) {
    benchmark::DoNotOptimize(jd.JntToJacDot(KDL::JntArrayVel(s.kq[i], s.kqd[i]), t));
    benchmark::DoNotOptimize(t);
    i = (i + 1) & kStateMask;
  }
}
BENCHMARK(BM_Kdl_JacDotQdot);

void BM_Kdl_JntToMass(benchmark::State& st) {
  KDL::ChainDynParam dyn(chain(), kGravity);
  KDL::JntSpaceInertiaMatrix M(kDof);
  const States& s = states();
  std::size_t i = 0;
  for (auto _ : st) {
    benchmark::DoNotOptimize(dyn.JntToMass(s.kq[i], M));
    benchmark::DoNotOptimize(M.data.data());
    i = (i + 1) & kStateMask;
  }
}
BENCHMARK(BM_Kdl_JntToMass);

void BM_Kdl_CoriolisPlusGravity(benchmark::State& st) {  // b = C qd + g
  KDL::ChainDynParam dyn(chain(), kGravity);
  KDL::JntArray C(kDof), G(kDof);
  const States& s = states();
  std::size_t i = 0;
  for (auto _ : st) {
    benchmark::DoNotOptimize(dyn.JntToCoriolis(s.kq[i], s.kqd[i], C));
    benchmark::DoNotOptimize(dyn.JntToGravity(s.kq[i], G));
    benchmark::DoNotOptimize(C.data.data());
    benchmark::DoNotOptimize(G.data.data());
    i = (i + 1) & kStateMask;
  }
}
BENCHMARK(BM_Kdl_CoriolisPlusGravity);

void BM_Kdl_Rne(benchmark::State& st) {
  KDL::ChainIdSolver_RNE id(chain(), kGravity);
  KDL::Wrenches f(chain().getNrOfSegments(), KDL::Wrench::Zero());
  KDL::JntArray tau(kDof);
  const States& s = states();
  std::size_t i = 0;
  for (auto _ : st) {
    benchmark::DoNotOptimize(id.CartToJnt(s.kq[i], s.kqd[i], s.kqdd[i], f, tau));
    benchmark::DoNotOptimize(tau.data.data());
    i = (i + 1) & kStateMask;
  }
}
BENCHMARK(BM_Kdl_Rne);

// KDL computing everything updateModel computes: FK, J, J̇q̇, M, C q̇, g, b and the
// Cholesky factor of M (Eigen LLT on KDL's matrix).
void BM_Kdl_FullUpdateEquivalent(benchmark::State& st) {
  KDL::ChainFkSolverPos_recursive fk(chain());
  KDL::ChainJntToJacSolver js(chain());
  KDL::ChainJntToJacDotSolver jd(chain());
  KDL::ChainDynParam dyn(chain(), kGravity);
  KDL::Frame F;
  KDL::Jacobian J(kDof);
  KDL::Twist t;
  KDL::JntSpaceInertiaMatrix M(kDof);
  KDL::JntArray C(kDof), G(kDof);
  Eigen::LLT<lwr::Mat7<double>> llt;
  lwr::Vec7<double> b;
  const States& s = states();
  std::size_t i = 0;
  for (auto _ : st) {
    benchmark::DoNotOptimize(fk.JntToCart(s.kq[i], F));
    benchmark::DoNotOptimize(js.JntToJac(s.kq[i], J));
    benchmark::DoNotOptimize(jd.JntToJacDot(KDL::JntArrayVel(s.kq[i], s.kqd[i]), t));
    benchmark::DoNotOptimize(dyn.JntToMass(s.kq[i], M));
    benchmark::DoNotOptimize(dyn.JntToCoriolis(s.kq[i], s.kqd[i], C));
    benchmark::DoNotOptimize(dyn.JntToGravity(s.kq[i], G));
    b = C.data + G.data;
    llt.compute(lwr::Mat7<double>(M.data));
    benchmark::DoNotOptimize(b.data());
    benchmark::DoNotOptimize(llt.matrixLLT().data());
    benchmark::ClobberMemory();
    i = (i + 1) & kStateMask;
  }
}
BENCHMARK(BM_Kdl_FullUpdateEquivalent);

}  // namespace

BENCHMARK_MAIN();
