# HAL building blocks shared by the backends (portable, host and aarch64).
lwr_add_gtest(NAME hal_deadline_grid SOURCES test_deadline_grid.cpp LIBS lwr::interfaces
  LABELS hal)
