// Global heap-allocation counter for the zero-allocation tests (docs/architecture.md §3). Include
// it in exactly ONE translation unit of a test executable, AFTER every other header (it
// defines the process's allocation functions; <mm_malloc.h>, pulled in by Eigen, declares
// posix_memalign with a different exception specification).
//
//  - Normal builds: operator new/delete (plain, array, nothrow, aligned) are replaced, and
//    on glibc also malloc, calloc, realloc, posix_memalign and aligned_alloc (Eigen
//    allocates through the C allocator, not operator new; the executable's definitions
//    interpose, glibc's __libc_* do the work). A call may be counted twice (operator new
//    counts and then calls the counted malloc): the tests only assert zero or at least one.
//  - ASan builds: nothing is replaced; the sanitizer
//    allocator's hook counts every allocation of the process.
//
// Count only while g_armed is true; g_allocations holds the count.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdlib>
#include <new>

// Under ASan, replacing malloc with wrappers around __libc_malloc is wrong: the block comes
// from glibc but is released by ASan's free ("attempting free on address which was not
// malloc()-ed"). So the allocator stays ASan's and the count goes through the sanitizer
// allocator's documented hook, which sees every allocation of the process.
#if defined(__SANITIZE_ADDRESS__)  // GCC
#define LWR_TEST_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)  // clang
#define LWR_TEST_ASAN 1
#endif
#endif
#ifndef LWR_TEST_ASAN
#define LWR_TEST_ASAN 0
#endif

#if LWR_TEST_ASAN
// Declared here because GCC 12 does not ship <sanitizer/allocator_interface.h>; the symbol
// is exported by libasan (and clang's runtime). Returns non-zero when the hooks are installed.
extern "C" int __sanitizer_install_malloc_and_free_hooks(
    void (*malloc_hook)(const volatile void* ptr, std::size_t size),
    void (*free_hook)(const volatile void* ptr));
#endif

namespace {
std::atomic<bool> g_armed{false};
std::atomic<long> g_allocations{0};
inline void countAllocation() {
  if (g_armed.load(std::memory_order_relaxed)) g_allocations.fetch_add(1);
}
}  // namespace

#if LWR_TEST_ASAN
namespace {
void countMalloc(const volatile void*, std::size_t) { countAllocation(); }
void ignoreFree(const volatile void*) {}
const bool g_hooks_installed =
    __sanitizer_install_malloc_and_free_hooks(countMalloc, ignoreFree) != 0;
}  // namespace
#define LWR_COUNTS_MALLOC 1
#else
#if defined(__GLIBC__)
#define LWR_COUNTS_MALLOC 1
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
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
int posix_memalign(void** out, std::size_t a, std::size_t n) {
  countAllocation();
  *out = __libc_memalign(a, n);
  return *out != nullptr ? 0 : 12;  // ENOMEM
}
void* aligned_alloc(std::size_t a, std::size_t n) {
  countAllocation();
  return __libc_memalign(a, n);
}
}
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
  const std::size_t al = static_cast<std::size_t>(a);
  void* p = std::aligned_alloc(al, (n + al - 1) & ~(al - 1));
  if (p == nullptr) std::abort();
  return p;
}
void* operator new[](std::size_t n, std::align_val_t a) { return operator new(n, a); }
// Every operator new above allocates with the C allocator, so free() is the matching release
// for all of them; GCC's -Wmismatched-new-delete sees operator new's pointer reach free().
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
#endif  // LWR_TEST_ASAN
