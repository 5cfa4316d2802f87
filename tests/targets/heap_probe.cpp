// Deliberately needs the heap: linking this against the board package must FAIL with an
// undefined _sbrk (there is no allocator in the Cortex-M7 image; CTest m7_heap_link_fails).
#include <cstdlib>

int main() {
  void* volatile p = std::malloc(16);
  std::free(p);
  return p == nullptr ? 1 : 0;
}
