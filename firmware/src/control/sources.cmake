# Controller area: the step itself is compiled into lwr_firmware with the firmware flags.
list(APPEND LWR_FIRMWARE_SOURCES ${CMAKE_CURRENT_LIST_DIR}/controller.cpp)
