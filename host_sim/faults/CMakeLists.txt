# lwr::sim_faults: fault-injection layer for the host simulator, header-only decorators on
# the HAL messages (sensor/actuator/tick faults) and plant-side faults (model error,
# friction, moving human).
add_library(lwr_sim_faults INTERFACE)
add_library(lwr::sim_faults ALIAS lwr_sim_faults)
target_include_directories(lwr_sim_faults INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(lwr_sim_faults INTERFACE lwr::sim_core lwr::interfaces)
