# HAL: interfaces (header-only, portable) and one backend per platform.
add_library(lwr_hal_interfaces INTERFACE)
target_include_directories(lwr_hal_interfaces INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(lwr_hal_interfaces INTERFACE lwr_firmware_headers)

if(LWR_PLATFORM STREQUAL "cortex_m7" AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/cortex_m7/CMakeLists.txt)
  add_subdirectory(cortex_m7)
elseif(LWR_PLATFORM STREQUAL "aarch64_linux" AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/linux/CMakeLists.txt)
  add_subdirectory(linux)
elseif(LWR_PLATFORM STREQUAL "host")
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/linux/CMakeLists.txt)
    add_subdirectory(linux)
  endif()
endif()
