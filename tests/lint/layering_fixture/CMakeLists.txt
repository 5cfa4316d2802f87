# A project whose firmware links a HAL backend: cmake/Layering.cmake must reject it.
# Configured by the test layering_rejects_backend_in_firmware (tests/lint/CMakeLists.txt);
# -DLWR_FIXTURE_CLEAN=ON configures the same layers without the bad link (must pass).
cmake_minimum_required(VERSION 3.25)
project(lwr_layering_fixture LANGUAGES NONE)
option(LWR_FIXTURE_CLEAN "Leave out the forbidden link" OFF)
include(${LWR_SOURCE_ROOT}/cmake/Layering.cmake)

add_library(lwr_interfaces INTERFACE)
add_library(lwr::interfaces ALIAS lwr_interfaces)
add_library(lwr_hal_linux INTERFACE)
add_library(lwr::hal_linux ALIAS lwr_hal_linux)
target_link_libraries(lwr_hal_linux INTERFACE lwr::interfaces)
add_library(lwr_firmware INTERFACE)
add_library(lwr::firmware ALIAS lwr_firmware)
target_link_libraries(lwr_firmware INTERFACE lwr::interfaces)
if(NOT LWR_FIXTURE_CLEAN)
  # The cycle this check exists for: the firmware reaching a backend (here through a
  # helper target, to show the walk is recursive).
  add_library(lwr_helper INTERFACE)
  target_link_libraries(lwr_helper INTERFACE lwr::hal_linux)
  target_link_libraries(lwr_firmware INTERFACE lwr_helper)
endif()

lwr_check_layering(TARGET lwr::interfaces ALLOWED)
lwr_check_layering(TARGET lwr::firmware ALLOWED lwr::interfaces)
