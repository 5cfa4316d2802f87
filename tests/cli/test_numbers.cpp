// lwr::cli::parseDouble / parseLong (host_sim/cli/include/lwr/cli/numbers.hpp): whole text,
// finite, in range; everything else refused.
#include <gtest/gtest.h>

#include <limits>

#include "lwr/cli/numbers.hpp"

namespace {

TEST(CliNumbers, DoubleAcceptsWholeFiniteNumbersInRange) {
  double v = -1.0;
  EXPECT_TRUE(lwr::cli::parseDouble("2.5", 0.0, 10.0, v));
  EXPECT_EQ(v, 2.5);
  EXPECT_TRUE(lwr::cli::parseDouble("1e-3", 1e-3, 10.0, v));
  EXPECT_EQ(v, 1e-3);
  EXPECT_TRUE(lwr::cli::parseDouble("-0.25", -1.0, 1.0, v));
  EXPECT_EQ(v, -0.25);
}

TEST(CliNumbers, DoubleRefusesTextTrailingCharactersNonFiniteAndOutOfRange) {
  const char* bad[] = {"", "abc", "2.5s", "1,5", " ", "nan", "inf", "-inf", "1e999", "0x", "--1"};
  for (const char* text : bad) {
    double v = 7.0;
    EXPECT_FALSE(lwr::cli::parseDouble(text, -1e300, 1e300, v)) << "'" << text << "'";
    EXPECT_EQ(v, 7.0) << "output changed for '" << text << "'";
  }
  double v = 7.0;
  EXPECT_FALSE(lwr::cli::parseDouble("10.5", 0.0, 10.0, v));
  EXPECT_FALSE(lwr::cli::parseDouble("0", 1e-3, 10.0, v));
  EXPECT_FALSE(lwr::cli::parseDouble(nullptr, 0.0, 1.0, v));
  EXPECT_EQ(v, 7.0);
}

TEST(CliNumbers, LongAcceptsDecimalIntegersInRangeOnly) {
  long v = -1;
  EXPECT_TRUE(lwr::cli::parseLong("100000", 1, 1000000, v));
  EXPECT_EQ(v, 100000);
  const char* bad[] = {"", "1.5", "12abc", "1e5", "abc", "99999999999999999999999"};
  for (const char* text : bad) {
    long w = 3;
    EXPECT_FALSE(lwr::cli::parseLong(text, std::numeric_limits<long>::min(),
                                     std::numeric_limits<long>::max(), w))
        << "'" << text << "'";
    EXPECT_EQ(w, 3);
  }
  EXPECT_FALSE(lwr::cli::parseLong("0", 1, 10, v));
  EXPECT_FALSE(lwr::cli::parseLong("11", 1, 10, v));
}

}  // namespace
