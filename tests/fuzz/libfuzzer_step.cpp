// libFuzzer target for the controller step. Same decoder and properties as the
// seeded CTest driver (fuzz_step.hpp); a property violation aborts, so libFuzzer saves the
// input as a crash. Build and run: tools/fuzz/run_libfuzzer.sh (clang, -fsanitize=fuzzer,
// address,undefined), or the CMake target fuzz_step_libfuzzer when configured with clang.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>

#include "fuzz_step.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const auto model = lwr::makeLwr4Model<double>();
  static auto* fuzzer = new lwr::fuzz::StepFuzzer(model);  // lives for the whole process
  lwr::fuzz::PropertyFailure fail;
  if (!fuzzer->runOne(data, size, fail)) {
    std::fprintf(stderr, "PROPERTY FAILURE tick %d: %s (joint %d, value %.17g)\n", fail.tick,
                 fail.what, fail.joint, fail.value);
    std::abort();
  }
  return 0;
}
