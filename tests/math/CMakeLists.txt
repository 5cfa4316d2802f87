# Portable libm replacements (firmware/include/lwr/math): accuracy against the platform's
# long double libm. Host and aarch64 (long double there is IEEE quad).
lwr_add_gtest(NAME math_portable SOURCES test_portable_math.cpp
  LIBS lwr::firmware LABELS math TIMEOUT 300)

# The element-wise finite check the firmware uses in place of Eigen's allFinite().
lwr_add_gtest(NAME math_finite SOURCES test_finite.cpp
  LIBS lwr::firmware LABELS math)
