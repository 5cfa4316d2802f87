# Toolchain for the bare-metal Cortex-M7 control board (STM32H7 class, double-precision
# FPU), docs/architecture.md §4. Debian's arm-none-eabi GCC with newlib. The emulated board is
# QEMU's mps2-an500 (a Cortex-M7); toolchain/qemu-cortex-m7.sh boots each test image
# there and returns its semihosting exit code, so CTest runs the images like programs.
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR cortex-m7)
# No OS: CMake's compiler checks must not try to link (there is no startup code yet).
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)

set(CMAKE_C_COMPILER arm-none-eabi-gcc)
set(CMAKE_CXX_COMPILER arm-none-eabi-g++)
set(CMAKE_ASM_COMPILER arm-none-eabi-gcc)
set(CMAKE_OBJCOPY arm-none-eabi-objcopy CACHE FILEPATH "")
set(CMAKE_SIZE arm-none-eabi-size CACHE FILEPATH "")
set(CMAKE_NM arm-none-eabi-nm CACHE FILEPATH "")

# Core and FPU (fpv5-d16: the M7's double-precision FPU), hard-float ABI, Thumb-2.
# Sections per function/object so --gc-sections keeps only what the step reaches.
set(_lwr_m7_arch "-mcpu=cortex-m7 -mfpu=fpv5-d16 -mfloat-abi=hard -mthumb")
# -ffp-contract=off: GCC contracts a*b+c into one fused multiply-add (VFMA.F64, rounded
# once) by default, also in ISO C++ mode; the x86-64 host has no FMA in its baseline ISA
# and rounds twice (replay equivalence, tests/targets/replay_on_target.cpp). With the flag
# the M7 rounds like a host build without SIMD; the host's SSE2 summation order in Eigen
# still differs, so ill-conditioned ticks can differ beyond rounding (not fixed here).
set(_lwr_fp "-ffp-contract=off")
set(CMAKE_C_FLAGS_INIT "${_lwr_m7_arch} ${_lwr_fp} -ffunction-sections -fdata-sections")
# -fstack-usage / -fcallgraph-info=su: per-function frames and call edges for the static
# worst-case stack analysis of toolchain/memory_report.py (.su/.ci files beside the objects).
set(CMAKE_CXX_FLAGS_INIT
    "${_lwr_m7_arch} ${_lwr_fp} -ffunction-sections -fdata-sections -fno-exceptions -fno-rtti -fno-threadsafe-statics -fno-use-cxa-atexit -fstack-usage -fcallgraph-info=su")
set(CMAKE_ASM_FLAGS_INIT "${_lwr_m7_arch}")
# newlib-nano, no start files (hal/cortex_m7 provides the reset handler and vector table),
# and deliberately NO nosys.specs and no _sbrk: anything that needs the heap fails to link.
set(CMAKE_EXE_LINKER_FLAGS_INIT "${_lwr_m7_arch} --specs=nano.specs -nostartfiles -Wl,--gc-sections")

set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)

set(LWR_PLATFORM "cortex_m7" CACHE STRING "host | aarch64_linux | cortex_m7" FORCE)
set(CMAKE_CROSSCOMPILING_EMULATOR ${CMAKE_CURRENT_LIST_DIR}/qemu-cortex-m7.sh
    CACHE STRING "Boots a bare-metal test image on QEMU mps2-an500" FORCE)
