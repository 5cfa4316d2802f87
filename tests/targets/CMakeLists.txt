# On-target test programs (the control boards).
#
# lwr_add_target_test(NAME name SOURCES ... [LIBS ...] [LABELS ...] [TIMEOUT s] [ARGS ...]
#                     [M7_ONLY] [NO_TEST])
#   cortex_m7: a bare-metal image linked with the board package, run by CTest through
#              toolchain/qemu-cortex-m7.sh (CMAKE_CROSSCOMPILING_EMULATOR);
#   elsewhere: an ordinary executable using the same harness (stdio output), unless M7_ONLY.
set(LWR_TARGET_TEST_IMAGES "" CACHE INTERNAL "")

add_library(lwr_target_harness STATIC harness/target_test.cpp)
target_include_directories(lwr_target_harness PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lwr_target_harness PRIVATE lwr::firmware_options)
if(LWR_PLATFORM STREQUAL "cortex_m7")
  target_compile_definitions(lwr_target_harness PRIVATE LWR_TT_BAREMETAL)
  target_link_libraries(lwr_target_harness PRIVATE lwr::board_cortex_m7)
endif()

function(lwr_add_target_test)
  cmake_parse_arguments(T "M7_ONLY;NO_TEST" "NAME;TIMEOUT" "SOURCES;LIBS;LABELS;ARGS" ${ARGN})
  if(T_M7_ONLY AND NOT LWR_PLATFORM STREQUAL "cortex_m7")
    return()
  endif()
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE lwr_target_harness lwr::firmware_options ${T_LIBS})
  if(LWR_PLATFORM STREQUAL "cortex_m7")
    target_link_libraries(${T_NAME} PRIVATE lwr::board_cortex_m7)
    target_compile_definitions(${T_NAME} PRIVATE LWR_TARGET_CORTEX_M7)
    set(LWR_TARGET_TEST_IMAGES ${LWR_TARGET_TEST_IMAGES} ${T_NAME} CACHE INTERNAL "")
  endif()
  if(T_NO_TEST)
    return()
  endif()
  add_test(NAME ${T_NAME} COMMAND ${T_NAME} ${T_ARGS})
  set_tests_properties(${T_NAME} PROPERTIES LABELS "targets;${T_LABELS}")
  if(T_TIMEOUT)
    set_tests_properties(${T_NAME} PROPERTIES TIMEOUT ${T_TIMEOUT})
  endif()
endfunction()

if(LWR_PLATFORM STREQUAL "cortex_m7")
  lwr_add_target_test(NAME m7_board_selftest SOURCES board_selftest.cpp M7_ONLY TIMEOUT 120)

  # The wrapper propagates a failed check (exit 1) and a fault (exit 3, reported).
  lwr_add_target_test(NAME m7_failed_check_fails SOURCES failure_probe.cpp M7_ONLY TIMEOUT 60)
  set_tests_properties(m7_failed_check_fails PROPERTIES WILL_FAIL TRUE)
  add_test(NAME m7_fault_is_reported COMMAND m7_failed_check_fails fault)
  set_tests_properties(m7_fault_is_reported PROPERTIES LABELS "targets" TIMEOUT 60
    PASS_REGULAR_EXPRESSION "\\*\\*\\* fault: UsageFault pc=0x[0-9a-f]+.*cfsr=0x00010000")

  # A link that needs malloc must fail: no _sbrk, no heap in the image.
  add_executable(m7_heap_probe EXCLUDE_FROM_ALL heap_probe.cpp)
  target_link_libraries(m7_heap_probe PRIVATE lwr::board_cortex_m7)
  add_test(NAME m7_heap_link_fails
    COMMAND ${CMAKE_COMMAND} --build ${CMAKE_BINARY_DIR} --target m7_heap_probe)
  set_tests_properties(m7_heap_link_fails PROPERTIES LABELS "targets"
    PASS_REGULAR_EXPRESSION "undefined reference to `_sbrk'")
endif()

if(LWR_PLATFORM STREQUAL "host" OR LWR_PLATFORM STREQUAL "aarch64_linux")
  lwr_add_gtest(NAME test_linux_periodic_loop SOURCES test_linux_periodic_loop.cpp
    LIBS lwr::hal_linux LABELS "targets" TIMEOUT 60)
endif()

# Firmware on the target (all platforms: bare-metal image on cortex_m7, plain programs
# elsewhere).
lwr_add_target_test(NAME target_model SOURCES model_on_target.cpp LIBS lwr::firmware
  LABELS "model" TIMEOUT 120)
lwr_add_target_test(NAME target_qp SOURCES qp_on_target.cpp LIBS lwr::firmware
  LABELS "qp" TIMEOUT 120)
lwr_add_target_test(NAME target_step_budget SOURCES step_budget_on_target.cpp
  LIBS lwr::firmware LABELS "control;budget" TIMEOUT 300)
lwr_add_target_test(NAME target_arm_pairs SOURCES arm_pairs_on_target.cpp
  LIBS lwr::firmware LABELS "control" TIMEOUT 300)

if(LWR_PLATFORM STREQUAL "cortex_m7")
  # The production-shaped image (controller + board + tick loop) and its memory budgets:
  # flash <= 256 KiB, static RAM <= 64 KiB, stack <= 16 KiB (static analysis of
  # Controller::step and of the whole program from Reset_Handler, plus the painted stack of
  # a run), no allocator or exception runtime in the image.
  add_executable(m7_firmware_image firmware_image.cpp)
  target_link_libraries(m7_firmware_image PRIVATE lwr::firmware lwr::board_cortex_m7
    lwr::firmware_options)
  target_include_directories(m7_firmware_image PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  add_test(NAME m7_memory_budget
    COMMAND ${LWR_PYTHON} ${LWR_ROOT}/toolchain/memory_report.py
      --elf $<TARGET_FILE:m7_firmware_image> --build-dir ${CMAKE_BINARY_DIR}
      --size ${CMAKE_SIZE} --nm ${CMAKE_NM} --objdump arm-none-eabi-objdump
      --flash-max 262144 --ram-max 65536 --stack-max 16384
      --stack-root _ZN3lwr7control10Controller4step --stack-root Reset_Handler
      --stack-root _ZN3lwr3app15ApplicationLoop4tick
      --virtual-calls _ZN3lwr3app15ApplicationLoop
      --run ${LWR_ROOT}/toolchain/qemu-cortex-m7.sh)
  set_tests_properties(m7_memory_budget PROPERTIES LABELS "targets;budget" TIMEOUT 120)
endif()

# Replay equivalence against the simulator's traces: scenario C for 6.0 s (the energy
# constraint binds from ~2.9 s: the move towards the obstacle), the whole 6.2 s of
# scenario E (binding from ~3.0 s, stop at d_safe at ~3.7 s, then held there) and
# scenario F for 6.0 s (the person walks in from ~3 s; the whole-arm rows put 4 or more
# energy rows into the QP on ~2 000 of its ticks). A replay
# starts at t = 0 because the controller's state depends on the whole history.
# The host build records the traces (lwr_sim --replay), packs them with the scenario's
# controller configuration (replay_pack) and replays them bit for bit; the cross builds
# replay the host's packs (LWR_REPLAY_DIR, default build/host/replay: run the host
# configuration first, as scripts/run_tests.sh does). A missing pack is reported as skipped
# on a developer's machine and FAILS when configured in CI (environment CI=true) or with
# -DLWR_REPLAY_REQUIRED=ON, so a CI run cannot pass without replaying.
set(LWR_REPLAY_DIR ${LWR_ROOT}/build/host/replay CACHE PATH "Replay packs written by the host build")
lwr_option_required_in_ci(LWR_REPLAY_REQUIRED
  "A missing replay pack fails target_replay_* (else: skipped)")
set(_lwr_replay_scenarios C E F)
set(_lwr_replay_duration_C 6.0)
set(_lwr_replay_duration_E 6.2)
set(_lwr_replay_duration_F 6.0)
# Coverage required of each replay (replay_on_target.cpp): binding ticks, E stops at d_safe,
# F has ticks with >= 4 energy rows in the QP.
set(_lwr_replay_args_C 500)
set(_lwr_replay_args_E 500 stop)
set(_lwr_replay_args_F 500 1500)
if(LWR_PLATFORM STREQUAL "host")
  add_executable(replay_pack replay_pack.cpp)
  target_link_libraries(replay_pack PRIVATE lwr::sim)
  foreach(_sc IN LISTS _lwr_replay_scenarios)
    add_test(NAME replay_record_${_sc}
      COMMAND sh -c "$<TARGET_FILE:lwr_sim_cli> run ${LWR_ROOT}/scenarios/${_sc}.toml --out ${LWR_REPLAY_DIR}/sim --replay --no-csv --duration ${_lwr_replay_duration_${_sc}} > /dev/null && $<TARGET_FILE:replay_pack> ${LWR_ROOT}/scenarios/${_sc}.toml ${LWR_REPLAY_DIR}/sim/${_sc}/replay.txt ${LWR_REPLAY_DIR}/${_sc}.pack")
    set_tests_properties(replay_record_${_sc} PROPERTIES LABELS "targets;replay"
      FIXTURES_SETUP replay_${_sc} TIMEOUT 300)
  endforeach()
endif()
lwr_add_target_test(NAME target_replay SOURCES replay_on_target.cpp LIBS lwr::firmware NO_TEST)
if(LWR_PLATFORM STREQUAL "host")
  target_compile_definitions(target_replay PRIVATE LWR_REPLAY_EXPECT_BITWISE)
endif()
foreach(_sc IN LISTS _lwr_replay_scenarios)
  add_test(NAME target_replay_${_sc}
    COMMAND target_replay ${LWR_REPLAY_DIR}/${_sc}.pack ${_lwr_replay_args_${_sc}})
  set_tests_properties(target_replay_${_sc} PROPERTIES LABELS "targets;replay" TIMEOUT 300)
  if(NOT LWR_REPLAY_REQUIRED)
    set_tests_properties(target_replay_${_sc} PROPERTIES SKIP_RETURN_CODE 77)
  endif()
  if(LWR_PLATFORM STREQUAL "host")
    set_tests_properties(target_replay_${_sc} PROPERTIES FIXTURES_REQUIRED replay_${_sc})
  endif()
endforeach()

# Host tick timing of the closed-loop packs, warm and cold (timings reported, never
# pass/fail; docs/targets.md §4 "Host tick timing"). The test runs a short window once and
# checks only that the timed ticks are the recorded ones (bit for bit).
if(LWR_PLATFORM STREQUAL "host")
  add_executable(replay_tick_timing replay_tick_timing.cpp)
  target_link_libraries(replay_tick_timing PRIVATE lwr::firmware lwr::firmware_options lwr::cli)
  target_include_directories(replay_tick_timing PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  add_test(NAME replay_tick_timing_E
    COMMAND replay_tick_timing ${LWR_REPLAY_DIR}/E.pack --repeats 1 --ticks 3500)
  set_tests_properties(replay_tick_timing_E PROPERTIES LABELS "targets;replay" TIMEOUT 300
    FIXTURES_REQUIRED replay_E)
endif()

# Step budget against a worst-case hunt, and replay equivalence on random inputs
# (budget_search.cpp): the host build searches short abrupt input sequences (seeded,
# deterministic; random, then mutations of the worst by priced solver work) and writes the
# worst 200 of each budget class (hunt.bundle), >= 10 000 random ticks over every variant
# and fault condition (random.bundle) and both together (certificate.bundle) into
# LWR_REPLAY_DIR with its own outputs. Every configuration replays the first two: the host
# bit for bit, the cross builds within the replay tolerance, and the M7 image fails when a
# hunted step exceeds 320 000 instructions. The M7 tree also checks the tick certificate
# on certificate.bundle (docs/targets.md §4, "Tick certificate"). CI searches
# LWR_BUDGET_SEARCH_CANDIDATES candidates (about 6 s in a Release build); a deep manual
# run: budget_search DIR --candidates 400000
set(LWR_BUDGET_SEARCH_CANDIDATES 100000 CACHE STRING "Candidates of the budget hunt in CTest")
if(LWR_PLATFORM STREQUAL "host")
  add_executable(budget_search budget_search.cpp)
  target_link_libraries(budget_search PRIVATE lwr::firmware lwr::firmware_options lwr::cli)
  target_include_directories(budget_search PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  add_test(NAME budget_search_record
    COMMAND sh -c "mkdir -p ${LWR_REPLAY_DIR} && $<TARGET_FILE:budget_search> ${LWR_REPLAY_DIR} --candidates ${LWR_BUDGET_SEARCH_CANDIDATES}")
  set_tests_properties(budget_search_record PROPERTIES LABELS "targets;replay;budget"
    FIXTURES_SETUP replay_hunt TIMEOUT 300)
endif()
add_test(NAME target_replay_hunt COMMAND target_replay ${LWR_REPLAY_DIR}/hunt.bundle budget)
add_test(NAME target_replay_random
  COMMAND target_replay ${LWR_REPLAY_DIR}/random.bundle equivalence)
if(LWR_PLATFORM STREQUAL "cortex_m7")
  # The tick certificate: every unit of every replayed solve within its price, the bound
  # (measured fixed terms + the tick's work budget) <= 160 000 instructions for every
  # budget class (the signed energy row with or without the whole-arm rows, the cone
  # variants), every replayed step within it.
  add_test(NAME target_tick_certificate
    COMMAND target_replay ${LWR_REPLAY_DIR}/certificate.bundle certificate)
  set_tests_properties(target_tick_certificate PROPERTIES LABELS "targets;replay;budget"
    TIMEOUT 900)
  if(NOT LWR_REPLAY_REQUIRED)
    set_tests_properties(target_tick_certificate PROPERTIES SKIP_RETURN_CODE 77)
  endif()
  # Cycles of the hunt's worst step from its executed instruction mix (docs/targets.md §4,
  # "Cycles"); fails if the traced step and the image's own count disagree.
  add_test(NAME m7_cycle_estimate
    COMMAND ${LWR_PYTHON} ${LWR_ROOT}/toolchain/m7_cycle_estimate.py
      $<TARGET_FILE:target_replay> ${LWR_REPLAY_DIR}/hunt.bundle)
  set_tests_properties(m7_cycle_estimate PROPERTIES LABELS "targets;replay;budget" TIMEOUT 600)
  if(NOT LWR_REPLAY_REQUIRED)
    set_tests_properties(m7_cycle_estimate PROPERTIES SKIP_RETURN_CODE 77)
  endif()
endif()
foreach(_t target_replay_hunt target_replay_random)
  set_tests_properties(${_t} PROPERTIES LABELS "targets;replay;budget" TIMEOUT 600)
  if(NOT LWR_REPLAY_REQUIRED)
    set_tests_properties(${_t} PROPERTIES SKIP_RETURN_CODE 77)
  endif()
  if(LWR_PLATFORM STREQUAL "host")
    set_tests_properties(${_t} PROPERTIES FIXTURES_REQUIRED replay_hunt)
  endif()
endforeach()

# Frozen behaviour: packs recorded once (tests/targets/golden/README.md) and committed, so
# that a refactor is checked against the controller as it was, not against itself. The host
# must reproduce their torques, status words and fault flags bit for bit; aarch64 within
# the replay tolerance. A deliberate change of behaviour re-records them (README there).
if(NOT LWR_PLATFORM STREQUAL "cortex_m7")
  foreach(_sc IN LISTS _lwr_replay_scenarios)
    add_test(NAME target_replay_golden_${_sc}
      COMMAND target_replay ${CMAKE_CURRENT_SOURCE_DIR}/golden/${_sc}.pack ${_lwr_replay_args_${_sc}})
    set_tests_properties(target_replay_golden_${_sc} PROPERTIES LABELS "targets;replay" TIMEOUT 300)
  endforeach()
endif()

# The 1 kHz loop of the Linux board against the simulator's recorded trace (scenario E,
# 6.2 s in real time): a HAL backend plays the trace, overruns are counted, injected
# consecutive overruns must raise the named fault and lead to the backend's brake/hold.
if(LWR_PLATFORM STREQUAL "host" OR LWR_PLATFORM STREQUAL "aarch64_linux")
  lwr_add_target_test(NAME linux_loop_replay SOURCES linux_loop_replay.cpp
    LIBS lwr::firmware lwr::hal_linux NO_TEST)
  add_test(NAME linux_loop_replay_E COMMAND linux_loop_replay ${LWR_REPLAY_DIR}/E.pack)
  set_tests_properties(linux_loop_replay_E PROPERTIES LABELS "targets;replay" TIMEOUT 120
    RUN_SERIAL TRUE)
  if(NOT LWR_REPLAY_REQUIRED)
    set_tests_properties(linux_loop_replay_E PROPERTIES SKIP_RETURN_CODE 77)
  endif()
  if(LWR_PLATFORM STREQUAL "host")
    set_tests_properties(linux_loop_replay_E PROPERTIES FIXTURES_REQUIRED replay_E)
  endif()
endif()
