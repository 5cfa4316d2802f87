# Host simulator (ODE). Filled in by the simulator work; see README.md.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src)
  include(${CMAKE_CURRENT_SOURCE_DIR}/sim.cmake OPTIONAL)
endif()
