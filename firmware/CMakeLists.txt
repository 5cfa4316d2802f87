# lwr::firmware: the portable controller (model, QP solver, controller, application loop),
# on lwr::interfaces only. Fixed-size Eigen, no heap, no exceptions, no RTTI, no I/O.
#
# Each firmware area adds its translation units through firmware/src/<area>/sources.cmake
# (list(APPEND LWR_FIRMWARE_SOURCES ...)): a new area is a new folder, nothing to edit here.
set(LWR_FIRMWARE_SOURCES "")
file(GLOB _lwr_fw_parts CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*/sources.cmake)
foreach(_part IN LISTS _lwr_fw_parts)
  include(${_part})
endforeach()
add_library(lwr_firmware STATIC ${LWR_FIRMWARE_SOURCES})
add_library(lwr::firmware ALIAS lwr_firmware)
target_include_directories(lwr_firmware PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(lwr_firmware PUBLIC lwr::interfaces
  PRIVATE lwr::firmware_options lwr::werror)
