// Board support for the bare-metal Cortex-M7 target as emulated by QEMU's mps2-an500
// (docs/architecture.md §4): semihosting console/exit/file I/O, the instruction counter used
// for the 1 ms budget (docs/architecture.md §3), the painted-stack high-water probe, and a
// 1 kHz SysTick tick source implementing hal::TickSource.
//
// Not part of the firmware: only board code, test images and the application loop on
// the Cortex-M7 include this header.
#pragma once

#include <cstddef>
#include <cstdint>

#include "lwr/hal/deadline_grid.hpp"
#include "lwr/hal/interfaces.hpp"

namespace lwr::hal::cortex_m7 {

// ---- Semihosting (ARM semihosting v2, `bkpt 0xAB`; QEMU -semihosting-config) ----

// Writes a NUL-terminated string to the host's stdout (SYS_WRITE0).
void writeString(const char* text);
// Writes `length` bytes (SYS_WRITE to the console handle).
void writeChars(const char* text, std::size_t length);
// Ends the emulation with `code` as the QEMU process exit status (SYS_EXIT_EXTENDED).
[[noreturn]] void exitProgram(int code);
// Copies the command line (SYS_GET_CMDLINE: image name and the arguments given to
// toolchain/qemu-cortex-m7.sh) into `buffer`; returns its length, or -1 on failure.
int commandLine(char* buffer, std::size_t capacity);

// Host files through semihosting (replay traces). Return -1 on failure.
enum class FileMode : std::uint8_t { kReadBinary = 1, kWriteBinary = 5 };
int fileOpen(const char* path, FileMode mode);
// Reads up to `length` bytes; returns the number of bytes read (0 at end of file), -1 on error.
int fileRead(int handle, void* buffer, std::size_t length);
int fileWrite(int handle, const void* buffer, std::size_t length);
int fileLength(int handle);
int fileClose(int handle);

// ---- Instruction counter ----
//
// QEMU run with -icount shift=0 (toolchain/qemu-cortex-m7.sh) advances its virtual clock
// 1 ns per executed instruction. The board's timers run from the 25 MHz SYSCLK, so one
// timer count = 40 ns = 40 instructions. The counter is the CMSDK dual timer 1 in
// free-running 32-bit mode (wraps after 2^32 x 40 instructions, i.e. never in a test),
// cross-checked against SysTick by tests/targets/board_selftest.cpp. On real silicon the
// same API would read DWT->CYCCNT (cycles, not instructions).
inline constexpr std::uint32_t kSysclkHz = 25'000'000;
inline constexpr std::uint32_t kInstructionsPerTimerCount = 1'000'000'000U / kSysclkHz;  // 40

void instructionCounterStart();
// Instructions executed since instructionCounterStart(), resolution 40 instructions.
[[nodiscard]] std::uint64_t instructionsNow();

// SysTick as a raw down-counter (24 bit, processor clock), for the cross-check.
void systickStartFreeRunning();
[[nodiscard]] std::uint32_t systickValue();

// ---- Stack high-water probe (painted stack) ----
//
// The reset handler paints the whole main stack with kStackPaint. begin() re-paints
// everything below the current stack pointer; end() returns how many bytes below that
// point were written since (the deepest word no longer holding the paint).
inline constexpr std::uint32_t kStackPaint = 0xA5A5A5A5U;

class StackProbe {
 public:
  void begin();
  [[nodiscard]] std::size_t endBytes() const;

 private:
  std::uintptr_t start_sp_ = 0;
};

// Bytes of the main stack region (linker symbol LWR_STACK_SIZE).
[[nodiscard]] std::size_t stackRegionBytes();
// Deepest use since reset, bytes below the stack top.
[[nodiscard]] std::size_t stackHighWaterBytes();

// ---- 1 kHz tick source (free-running timer, absolute deadlines) ----
//
// waitNextTick() spins (no interrupts, no sleep) until the next absolute deadline
// t_k = t_0 + k * period on the instruction counter's timer (hal/deadline_grid.hpp, shared
// with the Linux board), so a late step never shifts later deadlines; deadlines already
// passed on entry (now > deadline) are reported as missed ticks and skipped. Under -icount
// the period is in emulated time (1 ms = 1e6 instructions).
class TimerTickSource final : public hal::TickSource {
 public:
  explicit TimerTickSource(std::uint32_t period_us = 1000);
  [[nodiscard]] hal::HalStatus waitNextTick(std::uint32_t& missed_ticks) override;
  [[nodiscard]] double nowSeconds() const override;

 private:
  hal::DeadlineGrid grid_;  // timer counts since instructionCounterStart()
};

}  // namespace lwr::hal::cortex_m7
