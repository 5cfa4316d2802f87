# QP solver: header-only; this translation unit instantiates the controller's shapes so
# every platform (host, aarch64, Cortex-M7) compiles them with the firmware flags.
list(APPEND LWR_FIRMWARE_SOURCES ${CMAKE_CURRENT_LIST_DIR}/qp_instantiate.cpp
     ${CMAKE_CURRENT_LIST_DIR}/work_probe.cpp)
