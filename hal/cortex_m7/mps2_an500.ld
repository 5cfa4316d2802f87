/* Linker script for the bare-metal Cortex-M7 image on QEMU's mps2-an500 board.
 *
 * Memory map of the board (QEMU hw/arm/mps2.c, AN385/AN386/AN500 images; verified by
 * tests/targets/board_selftest.cpp, which writes and reads both regions):
 *   0x00000000 .. 0x003fffff  ZBT SSRAM1, 4 MiB: used as "flash" (vector table at 0,
 *                             VTOR resets to 0; QEMU loads the ELF there)
 *   0x20000000 .. 0x203fffff  ZBT SSRAM2&3, 4 MiB: data RAM
 * The real target (STM32H7 class) budget is smaller: flash <= 256 KiB, RAM <= 64 KiB,
 * stack <= 16 KiB. Those budgets are checked on the controller image by the memory
 * report (toolchain/memory_report.py, CTest m7_memory_budget), not by this script, so
 * that test images with large test tables still link.
 *
 * No heap: there is no .heap section, no `end` symbol and no _sbrk anywhere, so any
 * code that needs malloc fails to link (checked by CTest m7_heap_link_fails).
 */
ENTRY(Reset_Handler)

MEMORY
{
  FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 4M
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 4M
}

/* Stack region (painted at reset for the high-water measurement). Larger than the
 * 16 KiB budget on purpose: an overrun of the budget is measured, not a silent crash. */
LWR_STACK_SIZE = DEFINED(LWR_STACK_SIZE) ? LWR_STACK_SIZE : 64K;

SECTIONS
{
  .isr_vector ORIGIN(FLASH) :
  {
    KEEP(*(.isr_vector))
  } > FLASH

  .text :
  {
    . = ALIGN(4);
    *(.text .text.* .gnu.linkonce.t.*)
    *(.glue_7) *(.glue_7t) *(.vfp11_veneer) *(.v4_bx)
    . = ALIGN(4);
  } > FLASH

  .rodata :
  {
    . = ALIGN(8);
    *(.rodata .rodata.* .gnu.linkonce.r.*)
    . = ALIGN(8);
  } > FLASH

  .ARM.extab : { *(.ARM.extab* .gnu.linkonce.armextab.*) } > FLASH
  .ARM.exidx :
  {
    __exidx_start = .;
    *(.ARM.exidx* .gnu.linkonce.armexidx.*)
    __exidx_end = .;
  } > FLASH

  /* Static constructors, run by the reset handler (no crt0 / _init: -nostartfiles). */
  .init_array :
  {
    . = ALIGN(4);
    __preinit_array_start = .;
    KEEP(*(.preinit_array))
    __preinit_array_end = .;
    __init_array_start = .;
    KEEP(*(SORT(.init_array.*)))
    KEEP(*(.init_array))
    __init_array_end = .;
  } > FLASH

  /* Initialised data: stored in flash (LMA), copied to RAM (VMA) by the reset handler. */
  .data : ALIGN(8)
  {
    __data_start__ = .;
    *(.data .data.* .gnu.linkonce.d.*)
    . = ALIGN(8);
    __data_end__ = .;
  } > RAM AT > FLASH
  __data_load__ = LOADADDR(.data);

  /* Zero-initialised data, cleared by the reset handler. */
  .bss (NOLOAD) : ALIGN(8)
  {
    __bss_start__ = .;
    *(.bss .bss.* .gnu.linkonce.b.*)
    *(COMMON)
    . = ALIGN(8);
    __bss_end__ = .;
  } > RAM

  /* The main stack (full-descending, 8-byte aligned per AAPCS). */
  .stack (NOLOAD) : ALIGN(8)
  {
    __stack_bottom__ = .;
    . = . + LWR_STACK_SIZE;
    . = ALIGN(8);
    __stack_top__ = .;
  } > RAM

  /DISCARD/ : { *(.note.GNU-stack) *(.gnu_debuglink) *(.gnu.lto_*) }
}
