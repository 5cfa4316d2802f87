# Fault campaign: library + command lwr_fault_campaign (host only). Its pass criteria are
# tests/reliability/test_fault_campaign.cpp.
add_library(lwr_fault_campaign_lib STATIC
  cases.cpp
  plant_meter.cpp
  run_meter.cpp
  run.cpp
  output.cpp
  journal.cpp
  criteria.cpp)
add_library(lwr::fault_campaign ALIAS lwr_fault_campaign_lib)
target_include_directories(lwr_fault_campaign_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lwr_fault_campaign_lib PUBLIC lwr::sim lwr::sim_faults lwr::firmware)

add_executable(lwr_fault_campaign main.cpp)
target_link_libraries(lwr_fault_campaign PRIVATE lwr::fault_campaign lwr::cli)
