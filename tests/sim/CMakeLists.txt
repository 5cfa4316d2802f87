# Simulator tests (label "sim"): plant validation, parser, determinism, scenario results.
if(NOT LWR_PLATFORM STREQUAL "host" OR NOT TARGET lwr_sim_core)
  return()
endif()

lwr_add_gtest(NAME sim_plant_test SOURCES test_plant.cpp LIBS lwr_sim_core LABELS sim)
lwr_add_gtest(NAME sim_plant_vs_model_test SOURCES test_plant_vs_model.cpp
  LIBS lwr_sim_core lwr_firmware_headers LABELS sim)
if(TARGET lwr_sim)
  lwr_add_gtest(NAME sim_scenario_test SOURCES test_scenarios.cpp LIBS lwr_sim LABELS sim TIMEOUT 600)
endif()
if(TARGET lwr_sim)
  lwr_add_gtest(NAME sim_parser_test SOURCES test_scenario_parser.cpp LIBS lwr_sim LABELS sim)
endif()
if(TARGET lwr_sim)
  lwr_add_gtest(NAME sim_determinism_test SOURCES test_determinism.cpp LIBS lwr_sim LABELS sim)
endif()
