cmake_minimum_required(VERSION 3.25)
project(lwr_energy_safe VERSION 0.1 LANGUAGES C CXX)

# Energy-safe controller firmware for the KUKA LWR4 (see README.md).
#
# LWR_PLATFORM selects what is built:
#   host          x86-64 Linux: firmware, HAL, ODE simulator, all tests and benchmarks
#   aarch64_linux 64-bit Arm Linux board (toolchain/aarch64-linux-gnu.cmake), tests under qemu-aarch64
#   cortex_m7     bare-metal Cortex-M7 (toolchain/arm-none-eabi-cortex-m7.cmake), tests under qemu-system-arm
#
# Layers, bottom to top; each links only layers below it (checked at the end of this file):
#   lwr::interfaces   hal/include: common types and status, HAL messages and interfaces (Eigen only)
#   lwr::firmware     firmware/: model, QP solver, controller, application loop (on lwr::interfaces)
#   lwr::hal_linux, lwr::board_cortex_m7
#                     hal/<backend>/: one HAL backend per platform (on lwr::interfaces)
#   lwr::sim_core, lwr::sim, lwr::sim_faults
#                     host_sim/: the ODE simulator and its HAL backend (host only)
#   tools/<name>/     host tools (LWR_BUILD_TOOLS), tests/<area>/ (LWR_BUILD_TESTS)
set(LWR_PLATFORM "host" CACHE STRING "host | aarch64_linux | cortex_m7")
set_property(CACHE LWR_PLATFORM PROPERTY STRINGS host aarch64_linux cortex_m7)
option(LWR_SANITIZE "Build everything with ASan + UBSan (host only)" OFF)
option(LWR_BUILD_TESTS "Build the tests (tests/<area>/) and register them with CTest" ON)
option(LWR_BUILD_TOOLS "Build the host tools (tools/<name>/)" ON)
# -Werror on the firmware and HAL targets (lwr::werror, cmake/Warnings.cmake); every other
# target reports the same warnings without failing.
option(LWR_WERROR "Warnings are errors in the firmware and HAL targets" ON)
# Benchmarks are not tests (timings are not pass/fail): the sanitizer preset switches them
# off to keep its CI build short; nothing CTest runs depends on them.
option(LWR_BUILD_BENCHMARKS "Build the Google Benchmark binaries (host)" ON)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()

set(LWR_ROOT ${CMAKE_CURRENT_SOURCE_DIR})
set(LWR_URDF ${LWR_ROOT}/robot/lwr4.urdf CACHE FILEPATH "The robot description (single source of truth)")
set(LWR_PYTHON /usr/bin/python3 CACHE FILEPATH "Debian's python (has matplotlib, cvxopt)")

# Eigen is header-only; cross builds use the host's Debian headers directly.
set(LWR_EIGEN_INCLUDE_DIR /usr/include/eigen3 CACHE PATH "Eigen 3 headers")
if(NOT EXISTS ${LWR_EIGEN_INCLUDE_DIR}/Eigen/Core)
  message(FATAL_ERROR "Eigen not found in ${LWR_EIGEN_INCLUDE_DIR}: apt-get install libeigen3-dev")
endif()

include(${CMAKE_CURRENT_SOURCE_DIR}/cmake/Sanitizers.cmake)  # LWR_SANITIZE: ASan + UBSan
# Scalar Eigen everywhere: the host would otherwise sum with SSE2 packets, aarch64 with NEON
# (and its fused multiply-add), the Cortex-M7 without SIMD, and the three would round
# differently; the task QP's Hessian (condition ~1e12, docs/method.md §3) amplifies that to
# 1e-7 in the torque and can flip a solver stop test. One definition for every target, so
# no translation unit mixes vectorised and scalar Eigen (docs/targets.md §6).
add_compile_definitions(EIGEN_DONT_VECTORIZE)
include(${CMAKE_CURRENT_SOURCE_DIR}/cmake/Warnings.cmake)    # lwr::warnings, lwr::werror
include(${CMAKE_CURRENT_SOURCE_DIR}/cmake/Layering.cmake)

if(LWR_BUILD_TESTS)
  enable_testing()
endif()

add_subdirectory(hal)       # lwr::interfaces and this platform's backend
add_subdirectory(firmware)  # lwr::firmware
if(LWR_PLATFORM STREQUAL "host")
  add_subdirectory(host_sim)
endif()
if(LWR_BUILD_TOOLS AND LWR_PLATFORM STREQUAL "host")
  add_subdirectory(tools)   # before tests/: tests of a tool check if(TARGET <its library>)
endif()
if(LWR_BUILD_TESTS)
  add_subdirectory(tests)
endif()
lwr_sanitizer_defaults()  # LWR_SANITIZE: runtime options into every executable

lwr_check_layering(TARGET lwr::interfaces ALLOWED)  # the bottom: nothing of the project
lwr_check_layering(TARGET lwr::firmware ALLOWED lwr::interfaces)  # no backend, no simulator
lwr_check_warnings_linked(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
