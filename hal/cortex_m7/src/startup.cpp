// Reset handler, vector table and fault handlers for the Cortex-M7 image (mps2-an500).
//
// Order at reset (why): the FPU is enabled first, in assembly, because compiled code may
// use VFP registers anywhere (even for copying); then .data is copied from its load
// address, .bss cleared, the stack painted for the high-water probe, static constructors
// run, and main()'s return value becomes the emulator's exit code.
#include <cstdint>

#include "lwr/hal/cortex_m7/board.hpp"

extern "C" {
// Linker-script symbols (hal/cortex_m7/mps2_an500.ld).
extern std::uint32_t __data_start__[];
extern std::uint32_t __data_end__[];
extern const std::uint32_t __data_load__[];
extern std::uint32_t __bss_start__[];
extern std::uint32_t __bss_end__[];
extern std::uint32_t __stack_bottom__[];
extern std::uint32_t __stack_top__[];
extern void (*__preinit_array_start[])();
extern void (*__preinit_array_end[])();
extern void (*__init_array_start[])();
extern void (*__init_array_end[])();

// The application entry, called by symbol name (ISO C++ forbids calling ::main itself).
int lwr_application_main() __asm("main");
void Reset_Handler();
void lwr_board_start();
void lwr_fault_handler(const std::uint32_t* frame, std::uint32_t exc_return, int kind);
}

namespace {

constexpr int kExitFault = 3;  // exit code of an image that took a fault exception

void writeHex(std::uint32_t value) {
  char text[11] = {'0', 'x'};
  for (int i = 0; i < 8; ++i) {
    const std::uint32_t nibble = (value >> (28 - 4 * i)) & 0xFU;
    text[2 + i] = static_cast<char>(nibble < 10 ? '0' + nibble : 'a' + nibble - 10);
  }
  text[10] = '\0';
  lwr::hal::cortex_m7::writeString(text);
}

}  // namespace

extern "C" void lwr_board_start() {
  // Volatile pointers: the copy/clear loops must not be turned into a memcpy/memset call
  // (newlib's are fine, but this keeps the reset path free of library code).
  const volatile std::uint32_t* src = __data_load__;
  for (volatile std::uint32_t* dst = __data_start__; dst < __data_end__; ++dst, ++src) {
    *dst = *src;
  }
  for (volatile std::uint32_t* dst = __bss_start__; dst < __bss_end__; ++dst) {
    *dst = 0U;
  }
  // Paint the stack below this frame (leave 64 bytes for this function's own frame).
  const auto sp_now = reinterpret_cast<std::uintptr_t>(__builtin_frame_address(0)) - 64U;
  for (volatile std::uint32_t* p = __stack_bottom__; reinterpret_cast<std::uintptr_t>(p) < sp_now;
       ++p) {
    *p = lwr::hal::cortex_m7::kStackPaint;
  }
  // Trap divide by zero and unaligned double-word access as UsageFault; enable the
  // configurable fault handlers so faults are reported by kind instead of as HardFault.
  volatile std::uint32_t& ccr = *reinterpret_cast<volatile std::uint32_t*>(0xE000ED14U);
  ccr = ccr | (1U << 4);  // DIV_0_TRP
  volatile std::uint32_t& shcsr = *reinterpret_cast<volatile std::uint32_t*>(0xE000ED24U);
  shcsr = shcsr | (7U << 16);  // MEMFAULTENA, BUSFAULTENA, USGFAULTENA

  for (auto** f = __preinit_array_start; f < __preinit_array_end; ++f) {
    (*f)();
  }
  for (auto** f = __init_array_start; f < __init_array_end; ++f) {
    (*f)();
  }
  lwr::hal::cortex_m7::instructionCounterStart();
  const int code = lwr_application_main();
  lwr::hal::cortex_m7::exitProgram(code);
}

// Entry point (vector 1). Naked: no compiler-generated code may run before CPACR
// grants access to CP10/CP11 (the FPU), otherwise the first VFP instruction faults.
extern "C" __attribute__((naked, noreturn)) void Reset_Handler() {
  __asm volatile(
      "ldr r0, =0xE000ED88\n"  // SCB->CPACR
      "ldr r1, [r0]\n"
      "orr r1, r1, #(0xF << 20)\n"  // CP10, CP11 full access
      "str r1, [r0]\n"
      "dsb\n"
      "isb\n"
      "ldr r0, =__stack_top__\n"
      "mov sp, r0\n"
      "bl lwr_board_start\n"
      "b .\n");
}

extern "C" void lwr_fault_handler(const std::uint32_t* frame, std::uint32_t exc_return, int kind) {
  static const char* const kNames[] = {"HardFault",  "MemManage", "BusFault",
                                       "UsageFault", "NMI",       "unexpected interrupt"};
  lwr::hal::cortex_m7::writeString("\n*** fault: ");
  lwr::hal::cortex_m7::writeString(kNames[kind]);
  lwr::hal::cortex_m7::writeString(" pc=");
  writeHex(frame[6]);
  lwr::hal::cortex_m7::writeString(" lr=");
  writeHex(frame[5]);
  lwr::hal::cortex_m7::writeString(" cfsr=");
  writeHex(*reinterpret_cast<volatile std::uint32_t*>(0xE000ED28U));
  lwr::hal::cortex_m7::writeString(" hfsr=");
  writeHex(*reinterpret_cast<volatile std::uint32_t*>(0xE000ED2CU));
  lwr::hal::cortex_m7::writeString(" exc_return=");
  writeHex(exc_return);
  lwr::hal::cortex_m7::writeString("\n");
  lwr::hal::cortex_m7::exitProgram(kExitFault);
}

// Fault entry stubs: pass the stacked exception frame (MSP or PSP per EXC_RETURN bit 2).
#define LWR_FAULT_STUB(name, kind)                          \
  extern "C" __attribute__((naked, noreturn)) void name() { \
    __asm volatile(                                         \
        "tst lr, #4\n"                                      \
        "ite eq\n"                                          \
        "mrseq r0, msp\n"                                   \
        "mrsne r0, psp\n"                                   \
        "mov r1, lr\n"                                      \
        "mov r2, #" #kind                                   \
        "\n"                                                \
        "b lwr_fault_handler\n");                           \
  }
LWR_FAULT_STUB(HardFault_Handler, 0)
LWR_FAULT_STUB(MemManage_Handler, 1)
LWR_FAULT_STUB(BusFault_Handler, 2)
LWR_FAULT_STUB(UsageFault_Handler, 3)
LWR_FAULT_STUB(NMI_Handler, 4)
LWR_FAULT_STUB(Default_Handler, 5)
#undef LWR_FAULT_STUB

// The vector table (ARMv7-M: initial SP, then 15 system exceptions, then 32 IRQs on
// mps2-an500). Nothing here uses interrupts; every unused vector reports a fault.
using Vector = void (*)();
extern "C" __attribute__((section(".isr_vector"), used)) const Vector lwr_vector_table[16 + 32] = {
    reinterpret_cast<Vector>(__stack_top__),  // initial main stack pointer
    Reset_Handler,
    NMI_Handler,
    HardFault_Handler,
    MemManage_Handler,
    BusFault_Handler,
    UsageFault_Handler,
    nullptr,
    nullptr,
    nullptr,
    nullptr,
    Default_Handler,  // SVCall
    Default_Handler,  // DebugMonitor
    nullptr,
    Default_Handler,  // PendSV
    Default_Handler,  // SysTick (polled, interrupt never enabled)
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
};

// C/C++ runtime hooks that would otherwise drag in newlib's stdio and its heap:
// a pure virtual call, std::terminate or abort() end the image with a fault code.
extern "C" void __cxa_pure_virtual() {
  lwr::hal::cortex_m7::writeString("\n*** pure virtual call\n");
  lwr::hal::cortex_m7::exitProgram(kExitFault);
}
extern "C" void abort() {
  lwr::hal::cortex_m7::writeString("\n*** abort\n");
  lwr::hal::cortex_m7::exitProgram(kExitFault);
}
