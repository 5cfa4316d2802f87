# Toolchain for the 64-bit Arm Linux control board (Cortex-A53/A72 class, PREEMPT_RT),
# docs/architecture.md §4. Debian's cross compiler; tests run under qemu-aarch64 user-mode
# emulation with the cross sysroot (CTest prefixes every test command with the emulator).
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)

set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)
# -ffp-contract=off: GCC contracts a*b+c into one fused multiply-add (FMADD, rounded once)
# by default, also in ISO C++ mode; the x86-64 host has no FMA in its baseline ISA and
# rounds twice. The board must round like the host (replay equivalence,
# tests/targets/replay_on_target.cpp).
set(CMAKE_C_FLAGS_INIT "-ffp-contract=off")
set(CMAKE_CXX_FLAGS_INIT "-ffp-contract=off")

set(LWR_AARCH64_SYSROOT /usr/aarch64-linux-gnu CACHE PATH "aarch64 Linux sysroot (libc, libstdc++)")
set(CMAKE_FIND_ROOT_PATH ${LWR_AARCH64_SYSROOT})
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)

set(LWR_PLATFORM "aarch64_linux" CACHE STRING "host | aarch64_linux | cortex_m7" FORCE)
set(CMAKE_CROSSCOMPILING_EMULATOR qemu-aarch64;-L;${LWR_AARCH64_SYSROOT}
    CACHE STRING "Runs cross-built test programs" FORCE)
