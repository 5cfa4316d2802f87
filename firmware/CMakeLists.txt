# The portable controller. Header-only templates plus a small static library.
add_library(lwr_firmware_headers INTERFACE)
target_include_directories(lwr_firmware_headers INTERFACE
  ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(lwr_firmware_headers SYSTEM INTERFACE ${LWR_EIGEN_INCLUDE_DIR})
# No Eigen assertions in the firmware image; no SIMD alignment surprises across targets.
target_compile_definitions(lwr_firmware_headers INTERFACE EIGEN_MPL2_ONLY)

# Each firmware area may add its sources to lwr_firmware through firmware/src/<area>/sources.cmake.
set(LWR_FIRMWARE_SOURCES "")
file(GLOB _lwr_fw_parts ${CMAKE_CURRENT_SOURCE_DIR}/src/*/sources.cmake)
foreach(_part IN LISTS _lwr_fw_parts)
  include(${_part})
endforeach()
if(LWR_FIRMWARE_SOURCES)
  add_library(lwr_firmware STATIC ${LWR_FIRMWARE_SOURCES})
else()
  add_library(lwr_firmware STATIC ${CMAKE_CURRENT_SOURCE_DIR}/src/firmware_version.cpp)
endif()
target_link_libraries(lwr_firmware PUBLIC lwr_firmware_headers PRIVATE lwr_firmware_flags)
