// Run-time heap trap for measurement images whose code still REFERENCES malloc (e.g. an
// Eigen routine with a heap fallback path): any call at run time ends the image with a
// report and exit code 3, so a passing run proves the heap was never used. The link-time
// proof (no allocator in the image at all) is the separate CTest m7_firmware_links_without_heap
// on the firmware image, which links WITHOUT this trap.
#include <cstddef>

#include "lwr/hal/cortex_m7/board.hpp"

namespace {
[[noreturn]] void heapUsed(const char* what) {
  lwr::hal::cortex_m7::writeString("\n*** heap used at run time: ");
  lwr::hal::cortex_m7::writeString(what);
  lwr::hal::cortex_m7::writeString("\n");
  lwr::hal::cortex_m7::exitProgram(3);
}
}  // namespace

extern "C" {
void* malloc(std::size_t) { heapUsed("malloc"); }
void free(void* p) {
  if (p != nullptr) heapUsed("free");
}
void* calloc(std::size_t, std::size_t) { heapUsed("calloc"); }
void* realloc(void*, std::size_t) { heapUsed("realloc"); }
}
