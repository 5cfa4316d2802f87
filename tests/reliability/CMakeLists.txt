# Reliability (issue 7): fault injection unit tests and the fault campaign. Host only
# (the injectors and the campaign drive the ODE simulator).
if(NOT LWR_PLATFORM STREQUAL "host")
  return()
endif()

# lwr_sim_faults (host_sim/faults/CMakeLists.txt) is the fault-injection layer.

lwr_add_gtest(NAME test_fault_injection SOURCES test_fault_injection.cpp
  LIBS lwr_sim_faults LABELS reliability)

# The campaign command and its library (tools/fault_campaign).
if(TARGET lwr_sim AND TARGET lwr_sim_faults)
  add_subdirectory(${LWR_ROOT}/tools/fault_campaign ${CMAKE_BINARY_DIR}/tools/fault_campaign)
endif()

# The campaign's pass criteria, in two shards so CTest -j2 runs them in parallel
# (~25 s of CPU each; several minutes of wall time on a loaded 2-core machine).
# Under ASan+UBSan (LWR_SANITIZE) too, every run of the matrix: host-asan is the host
# configuration CI runs (scripts/run_tests.sh), so the full campaign criteria are checked
# there (~4 min wall for both shards in parallel, measured on the preset).
if(TARGET lwr_fault_campaign_lib)
  set(_lwr_campaign_sub --subsample=1)
  lwr_add_gtest(NAME test_fault_campaign SOURCES test_fault_campaign.cpp
    LIBS lwr_fault_campaign_lib LABELS reliability ARGS --shard=0/2 ${_lwr_campaign_sub}
    TIMEOUT 900)
  add_test(NAME test_fault_campaign_shard1 COMMAND test_fault_campaign --shard=1/2
    ${_lwr_campaign_sub})
  set_tests_properties(test_fault_campaign_shard1 PROPERTIES LABELS reliability TIMEOUT 900)
endif()
