// lwr::allFinite (lwr/math/finite.hpp) against Eigen's DenseBase::allFinite(): the same
// answer for every placement of a NaN, +inf or -inf in vectors and matrices (column-major
// and row-major, blocks of a larger matrix), and true for the extreme finite values.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <limits>

#include "lwr/math/finite.hpp"

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

TEST(AllFinite, ExtremeFiniteValuesAreFinite) {
  Eigen::Matrix<double, 3, 2> m;
  m << std::numeric_limits<double>::max(), -std::numeric_limits<double>::max(),
      std::numeric_limits<double>::min(), std::numeric_limits<double>::denorm_min(), 0.0, -0.0;
  EXPECT_TRUE(lwr::allFinite(m));
  EXPECT_TRUE(m.allFinite());
}

TEST(AllFinite, EveryPlacementOfANonFiniteValueIsFound) {
  for (const double bad : {kNaN, kInf, -kInf}) {
    for (int k = 0; k < 7 * 5; ++k) {
      Eigen::Matrix<double, 7, 5> col = Eigen::Matrix<double, 7, 5>::Constant(1.5);
      Eigen::Matrix<double, 7, 5, Eigen::RowMajor> row = col;
      col(k % 7, k / 7) = bad;
      row(k % 7, k / 7) = bad;
      EXPECT_FALSE(lwr::allFinite(col)) << k;
      EXPECT_FALSE(lwr::allFinite(row)) << k;
      EXPECT_EQ(lwr::allFinite(col), col.allFinite());
    }
    for (int k = 0; k < 7; ++k) {
      Eigen::Matrix<double, 7, 1> v = Eigen::Matrix<double, 7, 1>::Zero();
      v(k) = bad;
      EXPECT_FALSE(lwr::allFinite(v)) << k;
      EXPECT_TRUE(lwr::allFinite(v.head(k))) << k;  // the elements before it
    }
  }
}

TEST(AllFinite, BlocksSeeOnlyTheirOwnElements) {
  Eigen::Matrix<double, 6, 6> m = Eigen::Matrix<double, 6, 6>::Ones();
  m(0, 0) = kNaN;
  m(5, 5) = kInf;
  EXPECT_FALSE(lwr::allFinite(m));
  EXPECT_TRUE(lwr::allFinite(m.block<4, 4>(1, 1)));
  EXPECT_FALSE(lwr::allFinite(m.block<2, 2>(4, 4)));
  EXPECT_FALSE(lwr::allFinite(m.col(0)));
  EXPECT_TRUE(lwr::allFinite(m.row(2)));
}

}  // namespace
