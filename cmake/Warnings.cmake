# Build settings shared by every target of the project (include() before any target).
#
#   lwr::warnings          the project's warning list, linked by EVERY target (firmware, HAL,
#                          simulator, tools, tests) through link_libraries() below. The list
#                          follows PX4-Matrix (fixed-size maths on embedded targets): implicit
#                          narrowing, sign changes, float->double promotion, shadowing and C
#                          casts are what hides unit and precision errors in control code.
#   lwr::werror            -Werror, linked by the firmware and the HAL targets (LWR_WERROR).
#   lwr::firmware_options  the firmware's language subset: no exceptions, no RTTI. Linked by
#                          the firmware, the HAL backends and the on-target test programs.
#
# None of these changes code generation of arithmetic (no -ffast-math, -march or
# -ffp-contract here): the golden replays (tests/targets/golden) must stay bit for bit.
set(LWR_WARNING_FLAGS
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wsign-conversion -Wold-style-cast
  -Wdouble-promotion -Wcast-align -Wnull-dereference -Woverloaded-virtual -Wnon-virtual-dtor)
# GCC-only warnings (clang builds only the libFuzzer target and is the clang-tidy front end).
set(LWR_WARNING_FLAGS_GCC -Wuseless-cast -Wduplicated-cond -Wlogical-op)

add_library(lwr_warnings INTERFACE)
add_library(lwr::warnings ALIAS lwr_warnings)
target_compile_options(lwr_warnings INTERFACE
  $<$<COMPILE_LANGUAGE:CXX>:${LWR_WARNING_FLAGS}>
  $<$<AND:$<COMPILE_LANGUAGE:CXX>,$<CXX_COMPILER_ID:GNU>>:${LWR_WARNING_FLAGS_GCC}>)

add_library(lwr_werror INTERFACE)
add_library(lwr::werror ALIAS lwr_werror)
if(LWR_WERROR)
  target_compile_options(lwr_werror INTERFACE $<$<COMPILE_LANGUAGE:CXX>:-Werror>)
endif()

add_library(lwr_firmware_options INTERFACE)
add_library(lwr::firmware_options ALIAS lwr_firmware_options)
target_compile_options(lwr_firmware_options INTERFACE
  $<$<COMPILE_LANGUAGE:CXX>:-fno-exceptions -fno-rtti>)

# Every target created from here on (this directory and below) links the warning list.
# Third-party code built from source (GoogleTest on aarch64) is added with it removed,
# see tests/CMakeLists.txt.
link_libraries(lwr::warnings)
