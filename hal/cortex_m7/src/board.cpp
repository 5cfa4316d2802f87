// Instruction counter, stack probe and tick source of the mps2-an500 board.
#include "lwr/hal/cortex_m7/board.hpp"

#include <cstddef>
#include <cstdint>

extern "C" {
extern std::uint32_t __stack_bottom__[];
extern std::uint32_t __stack_top__[];
}

namespace lwr::hal::cortex_m7 {
namespace {

volatile std::uint32_t& reg(std::uintptr_t address) {
  return *reinterpret_cast<volatile std::uint32_t*>(address);
}

// CMSDK APB dual timer, timer 1 (ARM DDI 0479, AN500 memory map: 0x40002000).
constexpr std::uintptr_t kDualTimer1 = 0x40002000U;
constexpr std::uintptr_t kTimerLoad = kDualTimer1 + 0x00U;
constexpr std::uintptr_t kTimerValue = kDualTimer1 + 0x04U;
constexpr std::uintptr_t kTimerControl = kDualTimer1 + 0x08U;
constexpr std::uint32_t kTimerEnable = 1U << 7;  // free-running mode (bit 6 = 0)
constexpr std::uint32_t kTimer32Bit = 1U << 1;   // prescale 1 (bits 3:2 = 0)

// SysTick (ARMv7-M ARM B3.3).
constexpr std::uintptr_t kSysTickCsr = 0xE000E010U;
constexpr std::uintptr_t kSysTickRvr = 0xE000E014U;
constexpr std::uintptr_t kSysTickCvr = 0xE000E018U;

// 64-bit extension of the 32-bit down-counter (call at least every 2^32 counts = 171 s).
std::uint32_t g_last_raw = 0xFFFFFFFFU;
std::uint64_t g_elapsed_counts = 0;

std::uint64_t elapsedCounts() {
  const std::uint32_t raw = reg(kTimerValue);
  // uint32_t is not promoted (int is 32-bit here): the difference wraps mod 2^32 itself.
  g_elapsed_counts += g_last_raw - raw;  // down-counter, mod 2^32
  g_last_raw = raw;
  return g_elapsed_counts;
}

inline std::uintptr_t stackPointer() {
  std::uintptr_t sp;
  __asm volatile("mov %0, sp" : "=r"(sp));
  return sp;
}

}  // namespace

void instructionCounterStart() {
  reg(kTimerControl) = 0U;
  reg(kTimerLoad) = 0xFFFFFFFFU;
  reg(kTimerControl) = kTimerEnable | kTimer32Bit;
  g_last_raw = reg(kTimerValue);
  g_elapsed_counts = 0;
}

std::uint64_t instructionsNow() { return elapsedCounts() * kInstructionsPerTimerCount; }

void systickStartFreeRunning() {
  reg(kSysTickCsr) = 0U;
  reg(kSysTickRvr) = 0x00FFFFFFU;
  reg(kSysTickCvr) = 0U;              // any write clears the counter and COUNTFLAG
  reg(kSysTickCsr) = (1U << 2) | 1U;  // CLKSOURCE = processor clock, ENABLE, no interrupt
}

std::uint32_t systickValue() { return reg(kSysTickCvr); }

void StackProbe::begin() {
  // Re-paint everything below the current frame (minus a margin for this function).
  start_sp_ = stackPointer();
  const std::uintptr_t limit = start_sp_ - 32U;
  for (volatile std::uint32_t* p = __stack_bottom__; reinterpret_cast<std::uintptr_t>(p) < limit;
       ++p) {
    *p = kStackPaint;
  }
}

std::size_t StackProbe::endBytes() const {
  const volatile std::uint32_t* p = __stack_bottom__;
  while (reinterpret_cast<std::uintptr_t>(p) < start_sp_ && *p == kStackPaint) {
    ++p;
  }
  const auto deepest = reinterpret_cast<std::uintptr_t>(p);
  return deepest < start_sp_ ? start_sp_ - deepest : 0U;  // uintptr_t is std::size_t here
}

std::size_t stackRegionBytes() {
  return reinterpret_cast<std::uintptr_t>(__stack_top__) -
         reinterpret_cast<std::uintptr_t>(__stack_bottom__);
}

std::size_t stackHighWaterBytes() {
  const volatile std::uint32_t* p = __stack_bottom__;
  while (p < __stack_top__ && *p == kStackPaint) {
    ++p;
  }
  return reinterpret_cast<std::uintptr_t>(__stack_top__) - reinterpret_cast<std::uintptr_t>(p);
}

TimerTickSource::TimerTickSource(std::uint32_t period_us)
    : grid_(static_cast<std::uint64_t>(period_us) * (kSysclkHz / 1'000'000U)) {}

hal::HalStatus TimerTickSource::waitNextTick(std::uint32_t& missed_ticks) {
  const hal::GridRelease release = grid_.nextRelease(elapsedCounts());
  missed_ticks = release.missed;
  while (elapsedCounts() < release.deadline) {
  }
  return hal::HalStatus::kOk;
}

double TimerTickSource::nowSeconds() const {
  return static_cast<double>(elapsedCounts()) / static_cast<double>(kSysclkHz);
}

}  // namespace lwr::hal::cortex_m7
