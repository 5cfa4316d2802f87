# Board package for the bare-metal Cortex-M7 (QEMU mps2-an500).
# lwr::board_cortex_m7: an OBJECT library (the vector table and reset handler must be
# linked in even though nothing references them) plus the linker script. Link an
# image with lwr::board_cortex_m7 and it boots on the board.
add_library(lwr_board_cortex_m7 OBJECT
  src/startup.cpp
  src/semihosting.cpp
  src/board.cpp)
add_library(lwr::board_cortex_m7 ALIAS lwr_board_cortex_m7)
target_include_directories(lwr_board_cortex_m7 PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(lwr_board_cortex_m7 PUBLIC lwr::interfaces
  PRIVATE lwr::firmware_options lwr::werror)
set(LWR_M7_LINKER_SCRIPT ${CMAKE_CURRENT_SOURCE_DIR}/mps2_an500.ld CACHE INTERNAL "")
target_link_options(lwr_board_cortex_m7 INTERFACE
  -T${LWR_M7_LINKER_SCRIPT} -Wl,-Map=$<TARGET_PROPERTY:NAME>.map -Wl,--print-memory-usage)
set_property(TARGET lwr_board_cortex_m7 APPEND PROPERTY INTERFACE_LINK_DEPENDS ${LWR_M7_LINKER_SCRIPT})
