// Heap-allocation counting under AddressSanitizer (the host-asan preset, LWR_SANITIZE=ON).
//
// The zero-allocation tests (DESIGN section 3) normally replace malloc/calloc/realloc with
// wrappers that call glibc's __libc_malloc. Under ASan that is wrong: the block then comes
// from glibc but is released by ASan's free, which ASan reports as
// "attempting free on address which was not malloc()-ed" (and the block escapes ASan's
// checks). So under ASan these tests keep the allocator ASan's own and count through the
// sanitizer allocator's documented hook instead, which sees every malloc, calloc, realloc,
// memalign/posix_memalign/aligned_alloc and operator new of the process.
#pragma once

#include <cstddef>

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
