# Application area: the one read -> step -> write loop, compiled into lwr_firmware.
list(APPEND LWR_FIRMWARE_SOURCES ${CMAKE_CURRENT_LIST_DIR}/application_loop.cpp
  ${CMAKE_CURRENT_LIST_DIR}/hal_status_faults.cpp)
