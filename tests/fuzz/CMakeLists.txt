# Fuzzing of the controller step. Portable: the seeded driver runs on the host
# (also under ASan+UBSan with LWR_SANITIZE=ON, preset host-asan) and on aarch64 (qemu).
# Number of controller steps per run: 10^6 on the host (4-6 s in Release, see
# docs/reliability.md for the measured times), also under ASan+UBSan (LWR_SANITIZE: 10^6 steps
# in 27.7 s at -O2, load ~3 on 2 cores, 20:43 UTC), 2x10^5 under qemu-aarch64 (user-mode
# emulation is ~20x slower).
if(LWR_PLATFORM STREQUAL "cortex_m7")
  return()
endif()
if(LWR_PLATFORM STREQUAL "host")
  set(_lwr_fuzz_steps 1000000)
else()
  set(_lwr_fuzz_steps 200000)
endif()
lwr_add_gtest(NAME test_fuzz_step SOURCES test_fuzz_step.cpp
  LIBS lwr::firmware
  LABELS reliability fuzz
  ARGS --steps=${_lwr_fuzz_steps}
  TIMEOUT 600)
target_compile_definitions(test_fuzz_step PRIVATE
  LWR_FUZZ_CORPUS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/corpus")

# libFuzzer target: only with clang (-fsanitize=fuzzer needs clang's runtime).
if(LWR_PLATFORM STREQUAL "host" AND CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  add_executable(fuzz_step_libfuzzer libfuzzer_step.cpp)
  target_link_libraries(fuzz_step_libfuzzer PRIVATE lwr::firmware)
  target_compile_options(fuzz_step_libfuzzer PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(fuzz_step_libfuzzer PRIVATE -fsanitize=fuzzer,address,undefined)
endif()
