// Proves the emulator wrapper reports failures (CTest: m7_failed_check_fails, expected to
// fail) and that a fault exception ends the image with a report (m7_fault_is_reported).
//   no argument: one failed check -> exit code 1
//   "fault":     an undefined instruction -> UsageFault (CFSR.UNDEFINSTR), exit code 3
//                (QEMU 7.2 does not trap integer division by zero even with CCR.DIV_0_TRP)
#include <cstring>

#include "harness/target_test.hpp"
#include "lwr/hal/cortex_m7/board.hpp"

int main() {
  char cmdline[128] = {};
  const bool want_fault = lwr::hal::cortex_m7::commandLine(cmdline, sizeof cmdline) > 0 &&
                          std::strstr(cmdline, "fault");
  if (want_fault) {
    __asm volatile("udf #0");
  }
  LWR_TT_CHECK(1 + 1 == 3);
  return lwr::tt::finish("failure_probe");
}
