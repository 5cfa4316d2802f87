# Model tests. Portable tests build for every platform;
# the KDL oracle and the benchmark are host-only.
lwr_add_gtest(NAME model_consistency SOURCES test_model_consistency.cpp
  LIBS lwr::firmware LABELS model)
lwr_add_gtest(NAME model_no_alloc SOURCES test_model_no_alloc.cpp
  LIBS lwr::firmware LABELS model)
lwr_add_gtest(NAME model_float SOURCES test_model_float.cpp
  LIBS lwr::firmware LABELS model)

if(LWR_PLATFORM STREQUAL "host")
  find_package(orocos_kdl REQUIRED)
  find_package(tinyxml2 REQUIRED)
  lwr_add_gtest(NAME model_kdl_oracle SOURCES test_model_kdl_oracle.cpp kdl_from_urdf.cpp
    LIBS lwr::firmware ${orocos_kdl_LIBRARIES} tinyxml2::tinyxml2 LABELS model)
  target_include_directories(model_kdl_oracle PRIVATE ${orocos_kdl_INCLUDE_DIRS})
  target_compile_definitions(model_kdl_oracle PRIVATE LWR_URDF_PATH="${LWR_URDF}")

  lwr_add_benchmark(NAME bench_model SOURCES bench_model.cpp kdl_from_urdf.cpp
    LIBS lwr::firmware ${orocos_kdl_LIBRARIES} tinyxml2::tinyxml2)
  if(TARGET bench_model)  # benchmarks are optional (LWR_BUILD_BENCHMARKS)
    target_include_directories(bench_model PRIVATE ${orocos_kdl_INCLUDE_DIRS})
    target_compile_definitions(bench_model PRIVATE LWR_URDF_PATH="${LWR_URDF}")
  endif()
endif()
