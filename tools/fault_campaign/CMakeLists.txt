# Fault campaign (issue 7): library + command lwr_fault_campaign. Host only; added from
# tests/reliability/CMakeLists.txt.
add_library(lwr_fault_campaign_lib STATIC
  cases.cpp
  plant_meter.cpp
  run_meter.cpp
  run.cpp
  output.cpp
  criteria.cpp)
target_include_directories(lwr_fault_campaign_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lwr_fault_campaign_lib PUBLIC lwr_sim lwr_sim_faults lwr_firmware)
target_compile_options(lwr_fault_campaign_lib PRIVATE -Wall -Wextra)

add_executable(lwr_fault_campaign main.cpp)
target_link_libraries(lwr_fault_campaign PRIVATE lwr_fault_campaign_lib)
