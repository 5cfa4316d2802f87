# Reliability (issue 7): fault injection unit tests and the fault campaign. Host only
# (the injectors and the campaign drive the ODE simulator).
if(NOT LWR_PLATFORM STREQUAL "host")
  return()
endif()

# The fault-injection layer (host_sim/faults, header-only).
add_library(lwr_sim_faults INTERFACE)
target_include_directories(lwr_sim_faults INTERFACE ${LWR_ROOT}/host_sim/faults/include)
target_link_libraries(lwr_sim_faults INTERFACE lwr_hal_interfaces)

lwr_add_gtest(NAME test_fault_injection SOURCES test_fault_injection.cpp
  LIBS lwr_sim_faults LABELS reliability)
