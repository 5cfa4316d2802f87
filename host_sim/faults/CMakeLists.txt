# Fault-injection layer for the host simulator (issue 7): header-only decorators on the HAL
# messages (sensor/actuator/tick faults) and plant-side faults (model error, friction,
# moving human). Included by host_sim/CMakeLists.txt when present.
add_library(lwr_sim_faults INTERFACE)
target_include_directories(lwr_sim_faults INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(lwr_sim_faults INTERFACE lwr_sim_core lwr_hal_interfaces)
