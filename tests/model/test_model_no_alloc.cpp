// Zero heap allocation in the per-tick model calls (DESIGN section 3), proven two ways:
//  1. a global allocation counter: operator new/delete (all forms) and, on glibc, malloc,
//     calloc, realloc replaced in this test binary and counted while armed;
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

#include "../sanitizer_alloc_count.hpp"
#include "lwr/model/algorithms.hpp"
#include "lwr/model/model.hpp"

namespace {
std::atomic<bool> g_armed{false};
std::atomic<long> g_allocations{0};
inline void countAllocation() {
  if (g_armed.load(std::memory_order_relaxed)) g_allocations.fetch_add(1);
}
}  // namespace

#if LWR_TEST_ASAN
// ASan: count through the sanitizer allocator hook (see sanitizer_alloc_count.hpp); it sees
// the C allocator and every operator new alike, so nothing is replaced.
namespace {
void countMalloc(const volatile void*, std::size_t) { countAllocation(); }
void ignoreFree(const volatile void*) {}
const bool g_hooks_installed =
    __sanitizer_install_malloc_and_free_hooks(countMalloc, ignoreFree) != 0;
}  // namespace
#define LWR_COUNTS_MALLOC 1
#else
#if defined(__GLIBC__)
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* malloc(std::size_t n) {
  countAllocation();
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t m) {
  countAllocation();
  return __libc_calloc(n, m);
}
void* realloc(void* p, std::size_t n) {
  countAllocation();
  return __libc_realloc(p, n);
}
}
#define LWR_COUNTS_MALLOC 1
#else
#define LWR_COUNTS_MALLOC 0
#endif

void* operator new(std::size_t n) {
  countAllocation();
  void* p = std::malloc(n == 0 ? 1 : n);
  if (p == nullptr) std::abort();
  return p;
}
void* operator new[](std::size_t n) { return operator new(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  countAllocation();
  return std::malloc(n == 0 ? 1 : n);
}
void* operator new[](std::size_t n, const std::nothrow_t& t) noexcept { return operator new(n, t); }
void* operator new(std::size_t n, std::align_val_t a) {
  countAllocation();
  void* p = std::aligned_alloc(static_cast<std::size_t>(a), (n + static_cast<std::size_t>(a) - 1) &
                                                                ~(static_cast<std::size_t>(a) - 1));
  if (p == nullptr) std::abort();
  return p;
}
void* operator new[](std::size_t n, std::align_val_t a) { return operator new(n, a); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
#endif  // LWR_TEST_ASAN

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
