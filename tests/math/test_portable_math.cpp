// lwr::math::sinCosRad, hypotPortable and atan2Portable against the long double libm (x87 80-bit on
// the x86-64 host, IEEE quad on aarch64): at most 1 ulp everywhere they are meant to be accurate,
// C99 special values, and the documented behaviour beyond 2^20 pi/2.
#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <vector>

#include "lwr/math/portable_math.hpp"

namespace lwr::math {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// |got - exact| in units of the last place of exact's binade (the double spacing there;
// 2^-1074 for subnormals).
long double ulpError(double got, long double exact) {
  int exponent = 0;
  static_cast<void>(std::frexp(exact, &exponent));  // exact = m 2^exponent, m in [0.5, 1)
  const long double ulp =
      exact == 0.0L ? std::ldexp(1.0L, -1074) : std::ldexp(1.0L, std::max(exponent - 53, -1074));
  return std::fabs(static_cast<long double>(got) - exact) / ulp;
}

struct WorstCase {
  long double ulps = 0.0L;
  double at = 0.0;
  void record(long double e, double x) {
    if (e > ulps) {
      ulps = e;
      at = x;
    }
  }
};

struct SinCosErrors {
  WorstCase sin;
  WorstCase cos;
  void check(double x) {
    const SinCos r = sinCosRad(x);
    const long double xl = x;
    sin.record(ulpError(r.sin, std::sin(xl)), x);
    cos.record(ulpError(r.cos, std::cos(xl)), x);
  }
  void report(const char* what) const {
    std::printf("%s: max error sin %.4Lf ulp (x = %.17g), cos %.4Lf ulp (x = %.17g)\n", what,
                sin.ulps, sin.at, cos.ulps, cos.at);
  }
};

TEST(PortableMath, SinCosWithinOneUlpOnDenseGrid) {
  SinCosErrors errors;
  constexpr int kPoints = 2000000;
  const double lo = -4.0 * kPi;
  const double step = 8.0 * kPi / kPoints;
  for (int i = 0; i <= kPoints; ++i) errors.check(lo + step * i);
  errors.report("grid [-4 pi, 4 pi]");
  EXPECT_LE(errors.sin.ulps, 1.0L);
  EXPECT_LE(errors.cos.ulps, 1.0L);
}

TEST(PortableMath, SinCosWithinOneUlpOnRandomArguments) {
  std::mt19937_64 rng(20261216);
  std::uniform_real_distribution<double> linear(-1.0e5, 1.0e5);
  std::uniform_real_distribution<double> log_magnitude(-9.0, 5.0);
  SinCosErrors errors;
  for (int i = 0; i < 200000; ++i) {
    errors.check(linear(rng));
    const double x = std::pow(10.0, log_magnitude(rng));
    errors.check(i % 2 == 0 ? x : -x);
  }
  errors.report("random |x| <= 1e5");
  EXPECT_LE(errors.sin.ulps, 1.0L);
  EXPECT_LE(errors.cos.ulps, 1.0L);
}

// Near multiples of pi/2 the reduction cancels most bits: the doubles nearest k pi/2 and
// their neighbours, up to the end of the accurate range 2^20 pi/2.
TEST(PortableMath, SinCosWithinOneUlpNearMultiplesOfHalfPi) {
  SinCosErrors errors;
  for (int k = -4000; k <= 4000; ++k) {
    const double x = k * (kPi / 2.0);
    errors.check(x);
    errors.check(std::nextafter(x, kInf));
    errors.check(std::nextafter(x, -kInf));
  }
  std::mt19937_64 rng(7);
  std::uniform_int_distribution<int> multiple(-(1 << 20), 1 << 20);
  for (int i = 0; i < 100000; ++i) {
    const double x = static_cast<double>(static_cast<long double>(multiple(rng)) *
                                         (3.14159265358979323846264338327950288L / 2.0L));
    errors.check(x);
  }
  const double edge = 1647099.3291652855;  // 2^20 pi/2, the end of the accurate range
  errors.check(edge);
  errors.check(-edge);
  errors.check(std::nextafter(edge, 0.0));
  errors.report("near k pi/2");
  EXPECT_LE(errors.sin.ulps, 1.0L);
  EXPECT_LE(errors.cos.ulps, 1.0L);
}

TEST(PortableMath, SinCosOfSignedZerosKeepsTheSign) {
  const SinCos pz = sinCosRad(0.0);
  EXPECT_EQ(pz.sin, 0.0);
  EXPECT_FALSE(std::signbit(pz.sin));
  EXPECT_EQ(pz.cos, 1.0);
  const SinCos nz = sinCosRad(-0.0);
  EXPECT_EQ(nz.sin, 0.0);
  EXPECT_TRUE(std::signbit(nz.sin));  // sin(-0) = -0
  EXPECT_EQ(nz.cos, 1.0);
}

TEST(PortableMath, SinCosOfTinyAndNonFiniteArguments) {
  for (double x : {DBL_TRUE_MIN, -DBL_TRUE_MIN, 1.0e-310, -DBL_MIN, 1.0e-200, 1.0e-9}) {
    EXPECT_EQ(sinCosRad(x).sin, x) << x;  // |x| < 2^-27: sin x rounds to x
    EXPECT_EQ(sinCosRad(x).cos, 1.0) << x;
  }
  for (double x : {kInf, -kInf, kNaN, -kNaN}) {
    EXPECT_TRUE(std::isnan(sinCosRad(x).sin)) << x;
    EXPECT_TRUE(std::isnan(sinCosRad(x).cos)) << x;
  }
}

TEST(PortableMath, SinCosOverloadsAgree) {
  EXPECT_EQ(sinRad(1.0), sinCosRad(1.0).sin);
  EXPECT_EQ(cosRad(1.0), sinCosRad(1.0).cos);
  EXPECT_EQ(sinCosRad(1.0f).sin, static_cast<float>(sinCosRad(1.0).sin));
}

// Beyond 2^20 pi/2 the argument is first reduced exactly modulo the double nearest 2 pi
// (portable_math.hpp): finite, bounded and the documented function of x.
TEST(PortableMath, SinCosBeyondMediumRangeIsTheDocumentedFallback) {
  constexpr double kTwoPiRounded = 6.283185307179586;
  for (double x : {1647100.0, -2.0e6, 1.0e10, 123456789012.345, 1.0e22, -1.0e300, DBL_MAX}) {
    const SinCos r = sinCosRad(x);
    const SinCos reduced = sinCosRad(std::fmod(x, kTwoPiRounded));
    EXPECT_EQ(r.sin, reduced.sin) << x;
    EXPECT_EQ(r.cos, reduced.cos) << x;
    EXPECT_LE(std::fabs(r.sin), 1.0) << x;
    EXPECT_LE(std::fabs(r.cos), 1.0) << x;
  }
  // Just beyond the accurate range the loss is |x| * 2.4e-16 / (2 pi) ~ 6e-11 at most.
  const double x = 2.0e6;
  EXPECT_NEAR(sinCosRad(x).sin, static_cast<double>(std::sin(static_cast<long double>(x))),
              1.0e-10);
}

long double exactHypot(double a, double b) {
  const long double al = a;
  const long double bl = b;
  return std::sqrt(al * al + bl * bl);
}

TEST(PortableMath, HypotWithinOneUlpOverAllMagnitudes) {
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> exponent(-300.0, 300.0);
  std::uniform_real_distribution<double> ratio_exponent(-20.0, 0.0);
  std::uniform_int_distribution<int> sign(0, 1);
  WorstCase worst;
  auto check = [&worst](double a, double b) {
    worst.record(ulpError(hypotPortable(a, b), exactHypot(a, b)), a);
  };
  for (int i = 0; i < 300000; ++i) {
    const double a = (sign(rng) ? 1.0 : -1.0) * std::pow(10.0, exponent(rng));
    const double b = (sign(rng) ? 1.0 : -1.0) * std::pow(10.0, exponent(rng));
    check(a, b);
    // Legs of similar size: where both squares matter.
    check(a, a * std::pow(10.0, ratio_exponent(rng)));
    check(b, -b * std::pow(10.0, ratio_exponent(rng)));
  }
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (int i = 0; i < 300000; ++i) check(unit(rng), unit(rng));  // the Givens range
  // Subnormal, tiny, huge legs and the band limits of the rescaling.
  for (double a : {DBL_TRUE_MIN, 3.0 * DBL_TRUE_MIN, 1.0e-310, DBL_MIN, 0x1p-700, 0x1p-300, 0x1p300,
                   1.0e300, DBL_MAX / 2.0}) {
    for (double f : {1.0, 0.75, 0.5, 1.0e-5, 1.0e-18}) {
      check(a, a * f);
      check(-a * f, a);
    }
  }
  std::printf("hypot: max error %.4Lf ulp (a = %.17g)\n", worst.ulps, worst.at);
  EXPECT_LE(worst.ulps, 1.0L);
}

TEST(PortableMath, HypotSpecialValues) {
  EXPECT_EQ(hypotPortable(0.0, 0.0), 0.0);
  EXPECT_FALSE(std::signbit(hypotPortable(-0.0, -0.0)));
  EXPECT_EQ(hypotPortable(0.0, -3.0), 3.0);
  EXPECT_EQ(hypotPortable(-4.0, 0.0), 4.0);
  EXPECT_EQ(hypotPortable(3.0, 4.0), 5.0);
  EXPECT_EQ(hypotPortable(DBL_TRUE_MIN, 0.0), DBL_TRUE_MIN);
  EXPECT_EQ(hypotPortable(DBL_MAX, 1.0), DBL_MAX);
  EXPECT_EQ(hypotPortable(DBL_MAX, DBL_MAX), kInf);           // the result itself overflows
  EXPECT_EQ(hypotPortable(0x3p600, 0x4p600), 0x5p600);        // squares overflow without rescaling
  EXPECT_EQ(hypotPortable(0x3p-600, -0x4p-600), 0x5p-600);    // squares underflow
  EXPECT_EQ(hypotPortable(0x3p-1074, 0x4p-1074), 0x5p-1074);  // subnormal legs
  // C99 F.10.4.3: an infinite leg gives +inf, even with a NaN.
  EXPECT_EQ(hypotPortable(kInf, 1.0), kInf);
  EXPECT_EQ(hypotPortable(1.0, -kInf), kInf);
  EXPECT_EQ(hypotPortable(kInf, kNaN), kInf);
  EXPECT_EQ(hypotPortable(kNaN, -kInf), kInf);
  EXPECT_TRUE(std::isnan(hypotPortable(kNaN, 1.0)));
  EXPECT_TRUE(std::isnan(hypotPortable(0.0, kNaN)));
}

TEST(PortableMath, Atan2WithinOneUlp) {
  std::mt19937_64 rng(31);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::uniform_real_distribution<double> exponent(-300.0, 300.0);
  std::uniform_real_distribution<double> near_exponent(-25.0, 25.0);
  WorstCase worst;
  auto check = [&worst](double y, double x) {
    worst.record(ulpError(atan2Portable(y, x),
                          std::atan2(static_cast<long double>(y), static_cast<long double>(x))),
                 y / x);
  };
  for (int i = 0; i < 400000; ++i) {
    check(unit(rng), unit(rng));  // every direction, the rotation log's range
    const double scale = std::pow(10.0, exponent(rng));
    check(scale * unit(rng), scale * std::pow(10.0, near_exponent(rng)) * unit(rng));
  }
  // The breakpoints of the reduction (7/16, 11/16, 19/16, 39/16) and their neighbours.
  for (double r : {0.4375, 0.6875, 1.1875, 2.4375, 1.0, 0.5, 1.5, 1.0e-9, 1.0e9, 0x1p66}) {
    for (double t : {r, std::nextafter(r, 0.0), std::nextafter(r, kInf)}) {
      check(t, 1.0);
      check(-t, 1.0);
      check(t, -1.0);
      check(1.0, t);
    }
  }
  std::printf("atan2: max error %.4Lf ulp (y/x = %.17g)\n", worst.ulps, worst.at);
  EXPECT_LE(worst.ulps, 1.0L);
}

TEST(PortableMath, Atan2SpecialValues) {
  EXPECT_EQ(atan2Portable(0.0, 1.0), 0.0);
  EXPECT_TRUE(std::signbit(atan2Portable(-0.0, 1.0)));
  EXPECT_EQ(atan2Portable(0.0, -1.0), kPi);
  EXPECT_EQ(atan2Portable(-0.0, -1.0), -kPi);
  EXPECT_EQ(atan2Portable(0.0, -0.0), kPi);
  EXPECT_EQ(atan2Portable(0.0, 0.0), 0.0);
  EXPECT_EQ(atan2Portable(1.0, 0.0), kPi / 2.0);
  EXPECT_EQ(atan2Portable(-1.0, -0.0), -kPi / 2.0);
  EXPECT_EQ(atan2Portable(kInf, kInf), kPi / 4.0);
  EXPECT_EQ(atan2Portable(-kInf, -kInf), -3.0 * kPi / 4.0);
  EXPECT_EQ(atan2Portable(1.0, kInf), 0.0);
  EXPECT_EQ(atan2Portable(1.0, -kInf), kPi);
  EXPECT_EQ(atan2Portable(-kInf, 5.0), -kPi / 2.0);
  EXPECT_EQ(atan2Portable(DBL_MAX, DBL_TRUE_MIN), kPi / 2.0);  // y / x would overflow
  EXPECT_EQ(atan2Portable(DBL_TRUE_MIN, DBL_MAX), 0.0);        // y / x underflows to 0
  EXPECT_TRUE(std::isnan(atan2Portable(kNaN, 1.0)));
  EXPECT_TRUE(std::isnan(atan2Portable(1.0, kNaN)));
}

}  // namespace
}  // namespace lwr::math
