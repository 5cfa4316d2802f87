// Tiny test harness for on-target test programs (tests/targets/): runs the same source on
// the bare-metal Cortex-M7 image (output through semihosting, result as the emulator's
// exit code), on aarch64 Linux under qemu-aarch64 and on the host. No heap, no stdio on
// bare metal, no exceptions: GoogleTest cannot run on the Cortex-M7 image.
//
//   int main() {
//     LWR_TT_CHECK(x > 0);
//     LWR_TT_NEAR(a, b, 1e-12);
//     lwr::tt::metric("step_instructions_max", 12345);   // "METRIC name value" line
//     return lwr::tt::finish("my_test");                  // 0 if every check passed
//   }
#pragma once

#include <cstddef>
#include <cstdint>

namespace lwr::tt {

void print(const char* text);
void printInt(long long value);
void printUint(unsigned long long value);
// Scientific notation with `digits` significant digits (no printf: newlib's needs a heap).
void printDouble(double value, int digits = 10);
void newline();

// Records a failed check when !ok; returns ok.
bool check(bool ok, const char* expression, const char* file, int line);
// |actual - expected| <= tolerance (NaN never passes).
bool checkNear(double actual, double expected, double tolerance, const char* actual_text,
               const char* expected_text, const char* file, int line);
// A machine-readable line "METRIC <name> <value>" for scripts (memory/instruction reports).
void metric(const char* name, double value);
void metricUint(const char* name, unsigned long long value);

[[nodiscard]] int failureCount();
[[nodiscard]] int checkCount();
// Prints the summary line "[  PASSED  ] name: N checks" or "[  FAILED  ] ..."; returns
// the program exit code (0 on success, 1 on failure).
[[nodiscard]] int finish(const char* test_name);

}  // namespace lwr::tt

// `? true : false` converts like an if condition without a cast (-Wuseless-cast on bools).
#define LWR_TT_CHECK(...) \
  ::lwr::tt::check((__VA_ARGS__) ? true : false, #__VA_ARGS__, __FILE__, __LINE__)
#define LWR_TT_NEAR(actual, expected, tol) \
  ::lwr::tt::checkNear((actual), (expected), (tol), #actual, #expected, __FILE__, __LINE__)
