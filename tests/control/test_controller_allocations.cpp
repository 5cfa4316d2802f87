// Zero heap allocations in the step (DESIGN section 3): a global allocation counter,
// armed only around the step calls of a closed-loop run with the constraint active.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "../sanitizer_alloc_count.hpp"
#include "controller_fixture.hpp"

namespace {
std::atomic<bool> g_armed{false};
std::atomic<long> g_allocs{0};
}  // namespace

#if LWR_TEST_ASAN
// ASan: count through the sanitizer allocator hook (see sanitizer_alloc_count.hpp); it sees
// the C allocator and operator new alike, so nothing is replaced.
namespace {
void countMalloc(const volatile void*, std::size_t) {
  if (g_armed.load()) g_allocs.fetch_add(1);
}
void ignoreFree(const volatile void*) {}
const bool g_hooks_installed =
    __sanitizer_install_malloc_and_free_hooks(countMalloc, ignoreFree) != 0;
}  // namespace
#define LWR_COUNTS_MALLOC 1
#else
// Eigen allocates through std::malloc (aligned_malloc), not operator new: count the C
// allocator too (glibc: the executable's definitions interpose, __libc_* do the work).
#if defined(__GLIBC__)
#define LWR_COUNTS_MALLOC 1
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void* malloc(std::size_t n) {
  if (g_armed.load()) g_allocs.fetch_add(1);
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t s) {
  if (g_armed.load()) g_allocs.fetch_add(1);
  return __libc_calloc(n, s);
}
void* realloc(void* p, std::size_t n) {
  if (g_armed.load()) g_allocs.fetch_add(1);
  return __libc_realloc(p, n);
}
int posix_memalign(void** out, std::size_t a, std::size_t n) {
  if (g_armed.load()) g_allocs.fetch_add(1);
  *out = __libc_memalign(a, n);
  return *out != nullptr ? 0 : 12;  // ENOMEM
}
void* aligned_alloc(std::size_t a, std::size_t n) {
  if (g_armed.load()) g_allocs.fetch_add(1);
  return __libc_memalign(a, n);
}
}
#else
#define LWR_COUNTS_MALLOC 0
#endif

void* operator new(std::size_t n) {
  if (g_armed.load()) g_allocs.fetch_add(1);
  void* p = std::malloc(n == 0 ? 1 : n);
  if (p == nullptr) std::abort();
  return p;
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
#endif  // LWR_TEST_ASAN

using namespace lwr;
using namespace lwr::control;
using namespace lwr::control::test;

TEST(ControllerAllocations, StepNeverAllocates) {
  // The counter works.
#if LWR_TEST_ASAN
  ASSERT_TRUE(g_hooks_installed);
#endif
  g_armed = true;
  int* probe = new int(3);
  g_armed = false;
  delete probe;
  ASSERT_GE(g_allocs.load(), 1);
#if LWR_COUNTS_MALLOC
  g_allocs = 0;
  g_armed = true;
  void* volatile raw = std::malloc(16);
  g_armed = false;
  std::free(raw);
  ASSERT_EQ(g_allocs.load(), 1);
#endif
  g_allocs = 0;

  static Controller ctrl;  // large object: static storage, as on the target
  for (EnergyVariant v : {EnergyVariant::kSignedDirectional, EnergyVariant::kPointKineticCone,
                          EnergyVariant::kArmKineticCone, EnergyVariant::kNone}) {
    Plant plant;
    ControllerConfig cfg;
    cfg.energy.variant = v;
    const Pose<double> p0 = plant.eePose();
    ASSERT_EQ(ctrl.configure(cfg, squareCycle(p0)), Status::kOk);
    const Vec3<double> centre = p0.p + Vec3<double>(0.0, 0.45, 0.0);
    hal::TorqueCommandMsg cmd;
    StepReport rep;
    int applies = 0;
    for (int k = 0; k < 1500; ++k) {
      hal::ObstacleMsg ob = sphereObstacle(centre, 0.05, plant.t_s);
      if (k % 97 == 0) ob.valid = false;  // also the stale path
      const hal::JointStateMsg js = plant.measure();
      g_armed = true;
      ctrl.step(js, ob, plant.t_s, cmd, rep);
      g_armed = false;
      if (rep.constraint_applies) ++applies;
      plant.step(cmd.tau_Nm, 1e-3);
    }
    if (v != EnergyVariant::kNone) {
      EXPECT_GT(applies, 1000) << toString(v);
    }
    EXPECT_EQ(g_allocs.load(), 0) << toString(v);
  }
}
