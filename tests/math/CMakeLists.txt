# Portable libm replacements (firmware/include/lwr/math): accuracy against the platform's
# long double libm. Host and aarch64 (long double there is IEEE quad).
lwr_add_gtest(NAME math_portable SOURCES test_portable_math.cpp
  LIBS lwr::firmware LABELS math TIMEOUT 300)
