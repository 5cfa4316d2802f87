# The application loop (firmware/include/lwr/app): lifecycle, HalStatus -> fault flags,
# latching, overruns -> safe stop, against a scripted fake backend (host and aarch64).
lwr_add_gtest(NAME app_application_loop SOURCES test_application_loop.cpp
  LIBS lwr::firmware LABELS app TIMEOUT 120)
target_include_directories(app_application_loop PRIVATE ${LWR_ROOT}/tests/targets)
