# Tests: one folder per area, tests named after what they test.
# Host builds use Debian's GoogleTest; cross builds build GoogleTest from /usr/src/googletest
# (aarch64) or use the tiny on-target harness (cortex_m7).
if(LWR_PLATFORM STREQUAL "host")
  find_package(GTest REQUIRED)
  find_package(benchmark QUIET)
elseif(LWR_PLATFORM STREQUAL "aarch64_linux")
  if(NOT TARGET gtest)
    set(INSTALL_GTEST OFF CACHE BOOL "" FORCE)
    set(BUILD_GMOCK OFF CACHE BOOL "" FORCE)
    # Third-party code: built without the project's warning list (cmake/Warnings.cmake).
    get_directory_property(_lwr_link_libraries LINK_LIBRARIES)
    set_directory_properties(PROPERTIES LINK_LIBRARIES "")
    add_subdirectory(/usr/src/googletest ${CMAKE_BINARY_DIR}/googletest EXCLUDE_FROM_ALL)
    set_directory_properties(PROPERTIES LINK_LIBRARIES "${_lwr_link_libraries}")
  endif()
  if(NOT TARGET GTest::gtest_main)
    add_library(GTest::gtest ALIAS gtest)
    add_library(GTest::gtest_main ALIAS gtest_main)
  endif()
endif()

include(${CMAKE_CURRENT_SOURCE_DIR}/lwr_test_helpers.cmake)

add_test(NAME robot_params_match_urdf
  COMMAND ${LWR_PYTHON} ${LWR_ROOT}/tools/gen_robot_params.py ${LWR_URDF}
          ${LWR_ROOT}/firmware/include/lwr/model/robot_params.hpp --check)
set_tests_properties(robot_params_match_urdf PROPERTIES LABELS "model")

# One folder per area (tests/<area>/CMakeLists.txt): a new area is a new folder, nothing to
# edit here.
if(LWR_PLATFORM STREQUAL "cortex_m7")
  # Bare metal: no GoogleTest; only the on-target images of tests/targets.
  set(_lwr_test_areas ${CMAKE_CURRENT_SOURCE_DIR}/targets/CMakeLists.txt)
else()
  file(GLOB _lwr_test_areas CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/CMakeLists.txt)
endif()
foreach(_area_cmakelists IN LISTS _lwr_test_areas)
  cmake_path(GET _area_cmakelists PARENT_PATH _area)
  add_subdirectory(${_area})
endforeach()
