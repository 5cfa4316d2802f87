# Controller tests (portable: no KDL/ODE/python; they also build for aarch64).
lwr_add_gtest(NAME control_building_blocks
  SOURCES test_trajectory.cpp test_task.cpp test_joint_limits.cpp test_obstacle_geometry.cpp
          test_energy_constraint.cpp test_time_scaling.cpp test_obstacle_filter.cpp
          test_contact_point.cpp test_velocity_estimator.cpp
  LIBS lwr::firmware
  LABELS control)

# Contact limits per body region (docs/method.md §10); the test parses docs/method.md's table.
lwr_add_gtest(NAME control_region_limits
  SOURCES test_region_limits.cpp
  LIBS lwr::firmware
  LABELS control)
target_compile_definitions(control_region_limits PRIVATE
  LWR_METHOD_MD="${LWR_ROOT}/docs/method.md")

lwr_add_gtest(NAME control_controller
  SOURCES test_controller_closed_loop.cpp test_controller_faults.cpp test_controller_allocations.cpp
          test_controller_obstacle_filter.cpp test_obstacle_tracker.cpp test_command_timing.cpp
          test_frozen_sensors.cpp
  LIBS lwr::firmware
  LABELS control
  TIMEOUT 300)

lwr_add_gtest(NAME control_payload_estimator
  SOURCES test_payload_estimator.cpp test_payload_mass.cpp
  LIBS lwr::firmware
  LABELS control
  TIMEOUT 300)

# Timing (not a test): median / max step time over 10^6 closed-loop ticks.
lwr_add_benchmark(NAME bench_controller
  SOURCES bench_controller.cpp
  LIBS lwr::firmware)

# Retreat at full available torque (Mode::kRetreat): portable properties, and on the host an
# independent LP oracle (scipy linprog) on the cases the test dumps.
lwr_add_gtest(NAME control_retreat
  SOURCES test_retreat.cpp
  LIBS lwr::firmware
  LABELS control
  TIMEOUT 300)
if(LWR_PLATFORM STREQUAL "host")
  set(_retreat_cases ${CMAKE_CURRENT_BINARY_DIR}/retreat_lp_cases.txt)
  add_test(NAME control_retreat_dump
           COMMAND ${CMAKE_COMMAND} -E env LWR_RETREAT_DUMP=${_retreat_cases}
                   $<TARGET_FILE:control_retreat>
                   --gtest_filter=Retreat.RandomApproachingStatesRetreatWithinLimitsAndOptimal)
  set_tests_properties(control_retreat_dump PROPERTIES FIXTURES_SETUP retreat_cases LABELS control)
  add_test(NAME control_retreat_linprog
           COMMAND ${LWR_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/retreat_linprog_oracle.py ${_retreat_cases})
  set_tests_properties(control_retreat_linprog PROPERTIES FIXTURES_REQUIRED retreat_cases
                       LABELS control TIMEOUT 300)
endif()

# The whole arm's bodies, primitives and pair terms (arm_bodies.hpp, obstacle_set.hpp,
# arm_pairs.hpp): geometry and Jacobians, energy terms and the row selection.
lwr_add_gtest(NAME control_arm_pairs
  SOURCES test_arm_bodies.cpp test_arm_pairs.cpp
  LIBS lwr::firmware
  LABELS control
  TIMEOUT 300)

# Own executable: the allocation counter replaces the process's allocation functions.
lwr_add_gtest(NAME control_arm_pairs_allocations
  SOURCES test_arm_pairs_allocations.cpp
  LIBS lwr::firmware
  LABELS control)

# The controller's whole-arm rows (ControllerConfig::whole_arm) against an independent
# one-tick prediction of every link's energy.
lwr_add_gtest(NAME control_whole_arm_rows
  SOURCES test_whole_arm_rows.cpp
  LIBS lwr::firmware
  LABELS control
  TIMEOUT 300)
