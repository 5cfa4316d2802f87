// Zero heap allocation in the per-tick model calls (docs/architecture.md §3), proven two ways:
//  1. the global allocation counter of tests/alloc_counter.hpp (operator new and, on glibc,
//     the C allocator; under ASan the sanitizer allocator's hook), counted while armed;
//  2. EIGEN_RUNTIME_NO_MALLOC with Eigen's malloc check routed to a counter (eigen_assert is
//     compiled out under NDEBUG, so it is redefined here to count instead of abort).
#include <atomic>
#include <cstddef>
#include <cstdlib>
#include <new>

namespace {
std::atomic<long> g_eigen_violations{0};
}  // namespace
#define EIGEN_RUNTIME_NO_MALLOC
#define eigen_assert(x)                        \
  do {                                         \
    if (!(x)) g_eigen_violations.fetch_add(1); \
  } while (false)

#include <gtest/gtest.h>

#include "lwr/model/algorithms.hpp"
#include "lwr/model/model.hpp"
// Last: it defines the allocation functions (after every header that declares them).
#include "../alloc_counter.hpp"  // NOLINT(build/include_order)

namespace lwr {
namespace {

struct Armed {
  Armed() {
    g_allocations = 0;
    g_eigen_violations = 0;
    Eigen::internal::set_is_malloc_allowed(false);
    g_armed = true;
  }
  ~Armed() {
    g_armed = false;
    Eigen::internal::set_is_malloc_allowed(true);
  }
};

// The counters really count: an allocation made while armed is seen by both mechanisms.
TEST(ModelNoAlloc, CountersDetectAllocations) {
  long seen_new = 0, seen_eigen = 0;
#if LWR_TEST_ASAN
  ASSERT_TRUE(g_hooks_installed);
#endif
  {
    Armed armed;
    int* volatile p = new int(3);
    delete p;
    seen_new = g_allocations.load();
    Eigen::MatrixXd* volatile m = nullptr;
    {
      Eigen::internal::set_is_malloc_allowed(false);
      Eigen::MatrixXd dyn(20, 20);  // heap-allocating Eigen object
      dyn.setZero();
      m = &dyn;
      (void)m;
    }
    seen_eigen = g_eigen_violations.load();
  }
  EXPECT_GE(seen_new, 1);
  EXPECT_GE(seen_eigen, 1);
#if LWR_COUNTS_MALLOC
  {
    Armed armed;
    void* volatile p = std::malloc(64);
    std::free(p);
    EXPECT_GE(g_allocations.load(), 1);
  }
#endif
}

TEST(ModelNoAlloc, UpdateAndEveryEntryPointAllocateNothing) {
  const Model<double> model = makeLwr4Model<double>();
  Data<double> data;
  Vec7<double> q = Vec7<double>::Constant(0.3), qd = Vec7<double>::Constant(-0.4);
  Vec7<double> tau, x;
  Mat6x7<double> J;
  Vec6<double> a;
  double m_eq = 0;
  long allocations = 0, eigen_violations = 0;
  int ok_count = 0;
  {
    Armed armed;
    for (int k = 0; k < 100; ++k) {
      q(k % kDof) += 0.01;
      ok_count += ok(updateModel(model, data, q, qd));
      ok_count += ok(forwardKinematics(model, data, q));
      ok_count += ok(pointJacobian(model, data, 4, Vec3<double>(0.01, 0.02, 0.03), J));
      ok_count += ok(pointJdotQdot(model, data, 5, Vec3<double>(0.01, 0.02, 0.03), qd, a));
      ok_count += ok(computeMassMatrix(model, data, q));
      ok_count += ok(computeGravity(model, data, q));
      ok_count += ok(nonLinearEffects(model, data, q, qd));
      ok_count += ok(rnea(model, data, q, qd, qd, tau));
      ok_count += ok(choleskyFactor(data));
      solveMassMatrix(data, tau, x);
      ok_count += ok(equivalentMass(data, data.J_ee.row(1), m_eq));
      // Failure paths too.
      Vec7<double> bad = q;
      bad(2) = std::numeric_limits<double>::quiet_NaN();
      ok_count += ok(updateModel(model, data, bad, qd));
    }
    allocations = g_allocations.load();
    eigen_violations = g_eigen_violations.load();
  }
  EXPECT_EQ(ok_count, 100 * 10);
  EXPECT_EQ(allocations, 0);
  EXPECT_EQ(eigen_violations, 0);
  std::printf("allocations during 100 ticks: %ld (malloc counted: %d), Eigen violations: %ld\n",
              allocations, LWR_COUNTS_MALLOC, eigen_violations);
}

}  // namespace
}  // namespace lwr
