# Controller area: the step itself is compiled into lwr_firmware with the firmware flags.
# One translation unit for the step (controller_unity.cpp includes the stage files): see its
# header. region_limits.cpp (the contact-limit table's checks) and arm_pairs.cpp (the whole
# arm's pair terms, which the step's whole-arm rows call) are units of their own.
list(APPEND LWR_FIRMWARE_SOURCES ${CMAKE_CURRENT_LIST_DIR}/controller_unity.cpp
     ${CMAKE_CURRENT_LIST_DIR}/region_limits.cpp ${CMAKE_CURRENT_LIST_DIR}/arm_pairs.cpp)
