# Linux control-board backend (host and aarch64_linux): the 1 kHz periodic loop on
# absolute deadlines with SCHED_FIFO/mlockall when permitted (DESIGN sections 3-4).
add_library(lwr_hal_linux STATIC src/periodic_loop.cpp)
target_include_directories(lwr_hal_linux PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(lwr_hal_linux PUBLIC lwr_hal_interfaces PRIVATE lwr_firmware_flags)
