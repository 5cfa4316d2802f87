# Controller tests (portable: no KDL/ODE/python; they also build for aarch64).
lwr_add_gtest(NAME control_building_blocks
  SOURCES test_trajectory.cpp test_task.cpp test_joint_limits.cpp test_obstacle_geometry.cpp
          test_energy_constraint.cpp test_time_scaling.cpp test_obstacle_filter.cpp
  LIBS lwr_firmware lwr_hal_interfaces
  LABELS control)

lwr_add_gtest(NAME control_controller
  SOURCES test_controller_closed_loop.cpp test_controller_faults.cpp test_controller_allocations.cpp
          test_controller_obstacle_filter.cpp
  LIBS lwr_firmware lwr_hal_interfaces
  LABELS control
  TIMEOUT 300)

# Timing (not a test): median / max step time over 10^6 closed-loop ticks.
lwr_add_benchmark(NAME bench_controller
  SOURCES bench_controller.cpp
  LIBS lwr_firmware lwr_hal_interfaces)
