# Model tests (issue 2 "Foundation", items 3-4). Portable tests build for every platform;
# the KDL oracle and the benchmark are host-only.
lwr_add_gtest(NAME model_consistency SOURCES test_model_consistency.cpp
  LIBS lwr_firmware_headers LABELS model)
lwr_add_gtest(NAME model_no_alloc SOURCES test_model_no_alloc.cpp
  LIBS lwr_firmware_headers LABELS model)
lwr_add_gtest(NAME model_float SOURCES test_model_float.cpp
  LIBS lwr_firmware_headers LABELS model)
# The model headers must compile cleanly under the firmware warning set, in double and float.
foreach(_t model_consistency model_float)
  target_compile_options(${_t} PRIVATE -Wpedantic -Werror)
endforeach()

if(LWR_PLATFORM STREQUAL "host")
  find_package(orocos_kdl REQUIRED)
  find_package(tinyxml2 REQUIRED)
  lwr_add_gtest(NAME model_kdl_oracle SOURCES test_model_kdl_oracle.cpp kdl_from_urdf.cpp
    LIBS lwr_firmware_headers ${orocos_kdl_LIBRARIES} tinyxml2::tinyxml2 LABELS model)
  target_include_directories(model_kdl_oracle PRIVATE ${orocos_kdl_INCLUDE_DIRS})
  target_compile_definitions(model_kdl_oracle PRIVATE LWR_URDF_PATH="${LWR_URDF}")

  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench_model.cpp)
    lwr_add_benchmark(NAME bench_model SOURCES bench_model.cpp kdl_from_urdf.cpp
      LIBS lwr_firmware_headers ${orocos_kdl_LIBRARIES} tinyxml2::tinyxml2)
    if(TARGET bench_model)
      target_include_directories(bench_model PRIVATE ${orocos_kdl_INCLUDE_DIRS})
      target_compile_definitions(bench_model PRIVATE LWR_URDF_PATH="${LWR_URDF}")
    endif()
  endif()
endif()
