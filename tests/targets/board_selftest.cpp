// Self-test of the Cortex-M7 board package on QEMU mps2-an500: the reset handler's
// .data copy and .bss clear, static constructors, the FPU, the memory map, the
// instruction counter (two independent timers, known instruction counts), the painted-stack
// probe and the 1 kHz tick source with absolute deadlines.
#include <cmath>
#include <cstdint>

#include "harness/target_test.hpp"
#include "lwr/hal/cortex_m7/board.hpp"

namespace board = lwr::hal::cortex_m7;

namespace {

volatile std::uint32_t g_initialised = 0x12345678U;  // .data
volatile std::uint32_t g_zeroed[16];                 // .bss

struct ConstructedAtBoot {
  ConstructedAtBoot() { value = 42; }
  volatile int value = 0;
};
ConstructedAtBoot g_constructed;

// Exactly 2 * n + 1 instructions in the loop (subs + bne per iteration, movs before);
// the timer reads around it add a few more, bounded below.
__attribute__((noinline)) void spinInstructions(std::uint32_t n) {
  __asm volatile(
      "movs r0, %0\n"
      "1: subs r0, r0, #1\n"
      "bne 1b\n"
      :
      : "r"(n)
      : "r0", "cc");
}

// Uses `bytes` of stack (volatile so it is not optimised away).
__attribute__((noinline)) std::uint32_t useStack(std::uint32_t bytes) {
  volatile std::uint8_t buffer[4096];
  for (std::uint32_t i = 0; i < bytes && i < sizeof(buffer); ++i) {
    buffer[i] = static_cast<std::uint8_t>(i);
  }
  return buffer[bytes / 2];
}

}  // namespace

int main() {
  // Reset handler and C++ runtime.
  LWR_TT_CHECK(g_initialised == 0x12345678U);
  bool all_zero = true;
  for (auto v : g_zeroed) all_zero = all_zero && v == 0U;
  LWR_TT_CHECK(all_zero);
  LWR_TT_CHECK(g_constructed.value == 42);

  // FPU enabled (CPACR CP10/CP11 full access) and double precision in hardware.
  const std::uint32_t cpacr = *reinterpret_cast<volatile std::uint32_t*>(0xE000ED88U);
  LWR_TT_CHECK(((cpacr >> 20) & 0xFU) == 0xFU);
  volatile double two = 2.0;
  const double root = std::sqrt(two);
  LWR_TT_NEAR(root * root, 2.0, 4.5e-16);
  LWR_TT_CHECK(root != static_cast<double>(static_cast<float>(root)));  // not single precision

  // Memory map: the top words of both 4 MiB SSRAM regions are RAM (linker script regions).
  volatile std::uint32_t* const code_top = reinterpret_cast<volatile std::uint32_t*>(0x003FFFFCU);
  volatile std::uint32_t* const data_top = reinterpret_cast<volatile std::uint32_t*>(0x203FFFFCU);
  *code_top = 0xCAFEF00DU;
  *data_top = 0x0BADBEEFU;
  LWR_TT_CHECK(*code_top == 0xCAFEF00DU);
  LWR_TT_CHECK(*data_top == 0x0BADBEEFU);

  // Instruction counter: 2n+1 instructions measured by the dual timer and by SysTick.
  board::systickStartFreeRunning();
  for (std::uint32_t n : {50'000U, 200'000U}) {
    const std::uint64_t expected = 2ULL * n + 1ULL;
    const std::uint32_t st0 = board::systickValue();
    const std::uint64_t t0 = board::instructionsNow();
    spinInstructions(n);
    const std::uint64_t t1 = board::instructionsNow();
    const std::uint32_t st1 = board::systickValue();
    const std::uint64_t by_timer = t1 - t0;
    const std::uint64_t by_systick =
        static_cast<std::uint64_t>((st0 - st1) & 0x00FFFFFFU) * board::kInstructionsPerTimerCount;
    lwr::tt::metricUint("spin_expected_instructions", expected);
    lwr::tt::metricUint("spin_dualtimer_instructions", by_timer);
    lwr::tt::metricUint("spin_systick_instructions", by_systick);
    // Resolution 40 instructions; call/return and the timer reads add < 120 instructions.
    LWR_TT_CHECK(by_timer + 40U >= expected && by_timer <= expected + 160U);
    LWR_TT_CHECK(by_systick + 40U >= expected && by_systick <= expected + 200U);
  }
  // Repeatable: the same stretch measured again differs by at most one timer count.
  const std::uint64_t a0 = board::instructionsNow();
  spinInstructions(100'000U);
  const std::uint64_t a1 = board::instructionsNow();
  spinInstructions(100'000U);
  const std::uint64_t a2 = board::instructionsNow();
  const std::uint64_t da = a1 - a0;
  const std::uint64_t db = a2 - a1;
  LWR_TT_CHECK((da > db ? da - db : db - da) <= board::kInstructionsPerTimerCount);

  // Stack probe: a frame of >= 3000 bytes is seen, and not much more.
  board::StackProbe probe;
  probe.begin();
  (void)useStack(3000U);
  const std::size_t used = probe.endBytes();
  lwr::tt::metricUint("stack_probe_bytes_for_3000", used);
  LWR_TT_CHECK(used >= 3000U && used <= 4096U + 256U);
  LWR_TT_CHECK(board::stackRegionBytes() >= 16U * 1024U);
  LWR_TT_CHECK(board::stackHighWaterBytes() >= used);

  // Tick source: consecutive 1 ms deadlines are 1e6 instructions apart under -icount
  // shift=0; an overrun of 2.5 periods reports 2 missed ticks and keeps the grid.
  board::TimerTickSource ticks(1000U);
  std::uint32_t missed = 99;
  LWR_TT_CHECK(ticks.waitNextTick(missed) == lwr::hal::HalStatus::kOk);
  const std::uint64_t k0 = board::instructionsNow();
  LWR_TT_CHECK(ticks.waitNextTick(missed) == lwr::hal::HalStatus::kOk);
  const std::uint64_t k1 = board::instructionsNow();
  LWR_TT_CHECK(missed == 0U);
  lwr::tt::metricUint("tick_period_instructions", k1 - k0);
  LWR_TT_CHECK(k1 - k0 + 200U >= 1'000'000U && k1 - k0 <= 1'000'000U + 200U);
  spinInstructions(1'250'000U);  // 2.5 ms of work
  LWR_TT_CHECK(ticks.waitNextTick(missed) == lwr::hal::HalStatus::kOk);
  const std::uint64_t k2 = board::instructionsNow();
  LWR_TT_CHECK(missed == 2U);
  lwr::tt::metricUint("tick_missed_after_2_5ms", missed);
  LWR_TT_CHECK(k2 - k1 + 200U >= 3'000'000U && k2 - k1 <= 3'000'000U + 200U);  // on the grid
  LWR_TT_NEAR(ticks.nowSeconds(), static_cast<double>(board::instructionsNow()) * 1e-9, 1e-6);

  // Command line through semihosting (image name at least).
  char cmdline[128];
  LWR_TT_CHECK(board::commandLine(cmdline, sizeof cmdline) > 0);

  return lwr::tt::finish("board_selftest");
}
