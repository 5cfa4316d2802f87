# Host simulator (ODE): plant, HAL backend, scenario files, runner (DESIGN section 2).
# Host only (included from the top level for LWR_PLATFORM=host).
find_package(PkgConfig REQUIRED)
pkg_check_modules(ODE REQUIRED IMPORTED_TARGET ode)
find_package(tinyxml2 REQUIRED)

add_library(lwr_sim_core STATIC
  src/urdf.cpp
  src/ode_world.cpp
  src/toml_subset.cpp
  src/scenario.cpp)
target_include_directories(lwr_sim_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(lwr_sim_core SYSTEM PUBLIC ${LWR_EIGEN_INCLUDE_DIR})
# Debian's libode is double precision (precision.h defaults to dDOUBLE; checked at run time
# with dCheckConfiguration). Say it explicitly so a single-precision header fails to compile.
target_compile_definitions(lwr_sim_core PUBLIC dIDEDOUBLE
  LWR_URDF_PATH="${LWR_URDF}" LWR_SCENARIO_DIR="${LWR_ROOT}/scenarios")
target_compile_options(lwr_sim_core PRIVATE -Wall -Wextra -Wpedantic)
target_link_libraries(lwr_sim_core PUBLIC PkgConfig::ODE tinyxml2::tinyxml2)

# The HAL backend, the controller adapter and the runner need the firmware controller.
if(NOT EXISTS ${LWR_ROOT}/firmware/include/lwr/control/controller.hpp)
  message(STATUS "host_sim: no controller yet, building the plant only")
  return()
endif()
add_library(lwr_sim STATIC
  src/sim_hardware.cpp
  src/controller_adapter.cpp
  src/closed_loop.cpp
  src/plant_probe.cpp
  src/scenario_figures.cpp
  src/run_logs.cpp
  src/runner.cpp)
target_compile_options(lwr_sim PRIVATE -Wall -Wextra)
target_link_libraries(lwr_sim PUBLIC lwr_sim_core lwr_hal_interfaces lwr_firmware)

add_executable(lwr_sim_cli src/main.cpp)
set_target_properties(lwr_sim_cli PROPERTIES OUTPUT_NAME lwr_sim)
target_link_libraries(lwr_sim_cli PRIVATE lwr_sim)

# Other host_sim parts (e.g. fault injection) bring their own CMakeLists.txt.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/faults/CMakeLists.txt)
  add_subdirectory(faults)
endif()
