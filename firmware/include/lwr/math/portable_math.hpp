// sin, cos, atan2 and hypot with the same result bits on every IEEE-754 binary64 target
// (docs/targets.md "Same bits on every target"). glibc (x86-64 host, aarch64 Linux) and
// newlib (Cortex-M7) round std::sin/cos/atan2/hypot differently in the last bit, which
// moved the controller's outputs between host and board. These functions use only + - * /,
// std::sqrt and std::fabs (correctly rounded by IEEE 754), comparisons, double <-> int
// conversions and, above 2^20 pi/2, std::fmod (exact): with FLT_EVAL_METHOD 0 and no FMA
// contraction (-ffp-contract=off, toolchain/*.cmake) every target computes the same bits.
// Loop-free; no heap, no exceptions, no I/O.
//
// sin/cos/atan follow Sun's fdlibm 5.3 (freely redistributable: "Developed at SunPro ... Permission
// to use, copy, modify, and distribute this software is freely granted"), as kept in FreeBSD msun
// (k_sin.c, k_cos.c, e_rem_pio2.c, s_atan.c, e_atan2.c): Cody-Waite reduction by pi/2 with the
// three-part 33-bit constants, then the minimax kernels on [-pi/4, pi/4]. Written anew here,
// without fdlibm's bit tricks (word extraction): the reduction always runs its three steps, which
// is at least as accurate as fdlibm's early exits.
#pragma once

#include <cmath>
#include <limits>

namespace lwr::math {

namespace detail {

// pi/2 = kPio2Part1 + kPio2Part2 + kPio2Part3 + kPio2Part3Tail to ~151 bits; each of the
// first three parts has 33 significant bits, so n * part is exact for |n| <= 2^20 (fdlibm
// e_rem_pio2.c: pio2_1, pio2_2, pio2_3, pio2_3t).
constexpr double kPio2Part1 = 1.57079632673412561417e+00;      // 0x3FF921FB 54400000
constexpr double kPio2Part2 = 6.07710050630396597660e-11;      // 0x3DD0B461 1A600000
constexpr double kPio2Part3 = 2.02226624871116645580e-21;      // 0x3BA3198A 2E000000
constexpr double kPio2Part3Tail = 8.47842766036889956997e-32;  // 0x397B839A 252049C1
constexpr double kTwoOverPi = 6.36619772367581382433e-01;      // 0x3FE45F30 6DC9C883
// |x| up to which the reduction above is exact: |n| <= 2^20 (fdlibm's medium range).
constexpr double kMediumRangeMax = 1647099.3291652855;  // 2^20 * pi/2, rounded down
// Beyond it: x is first reduced exactly modulo this double (2 pi rounded), which is
// deterministic but loses accuracy in proportion to |x| (|x| * 2.4e-16 / (2 pi) absolute).
// The controller's inputs are joint angles (|q| < 2 pi); this only keeps the result finite.
constexpr double kTwoPiRounded = 6.28318530717958647693;
// Below 2^-27, sin x = x and cos x = 1 to double precision (fdlibm's tiny-argument test);
// returning x also keeps the sign of -0.
constexpr double kTinyArgument = 7.450580596923828125e-9;  // 2^-27

// Minimax polynomial of sin on [-pi/4, pi/4] (fdlibm k_sin.c S1..S6).
constexpr double kSin1 = -1.66666666666666324348e-01;  // 0xBFC55555 55555549
constexpr double kSin2 = 8.33333333332248946124e-03;   // 0x3F811111 1110F8A6
constexpr double kSin3 = -1.98412698298579493134e-04;  // 0xBF2A01A0 19C161D5
constexpr double kSin4 = 2.75573137070700676789e-06;   // 0x3EC71DE3 57B1FE7D
constexpr double kSin5 = -2.50507602534068634195e-08;  // 0xBE5AE5E6 8A2B9CEB
constexpr double kSin6 = 1.58969099521155010221e-10;   // 0x3DE5D93A 5ACFD57C

// Minimax polynomial of cos on [-pi/4, pi/4] (fdlibm k_cos.c C1..C6).
constexpr double kCos1 = 4.16666666666666019037e-02;   // 0x3FA55555 5555554C
constexpr double kCos2 = -1.38888888888741095749e-03;  // 0xBF56C16C 16C15177
constexpr double kCos3 = 2.48015872894767294178e-05;   // 0x3EFA01A0 19CB1590
constexpr double kCos4 = -2.75573143513906633035e-07;  // 0xBE927E4F 809C52AD
constexpr double kCos5 = 2.08757232129817482790e-09;   // 0x3E21EE9E BDB4B1C4
constexpr double kCos6 = -1.13596475577881948265e-11;  // 0xBDA8FAE9 BE8838D4

// x = n pi/2 + (head + tail), |head + tail| <= ~pi/4, head = fl(head + tail).
struct ReducedAngle {
  int quadrant;  // n mod 4, in 0..3
  double head;
  double tail;
};

// a - b = difference + error exactly (Knuth's TwoSum, no ordering of |a|, |b| needed).
struct ExactDifference {
  double difference;
  double error;
};
inline ExactDifference exactDifference(double a, double b) {
  const double difference = a - b;
  const double b_virtual = a - difference;
  const double a_virtual = difference + b_virtual;
  return ExactDifference{difference, (a - a_virtual) + (b_virtual - b)};
}

// Cody-Waite reduction by pi/2 for |x| <= kMediumRangeMax (fdlibm e_rem_pio2.c, medium
// case): x - n p1 is exact (n p1 is exact, Sterbenz); n p2 and n p3 are subtracted with
// their rounding errors kept (fdlibm skips steps when no cancellation happened and then
// needs no error term; here every step runs, so the errors are carried), ~151 bits of pi/2.
inline ReducedAngle reduceByHalfPi(double x) {
  const double scaled = x * kTwoOverPi;
  // Round to nearest by truncation of scaled +- 0.5 (a tie either way is harmless: the
  // kernels are accurate slightly beyond pi/4).
  const int n = static_cast<int>(scaled < 0.0 ? scaled - 0.5 : scaled + 0.5);
  const double fn = static_cast<double>(n);
  const double r1 = x - fn * kPio2Part1;
  const ExactDifference r2 = exactDifference(r1, fn * kPio2Part2);
  const ExactDifference r3 = exactDifference(r2.difference, fn * kPio2Part3);
  // Still to subtract: n p3t, minus the two rounding errors.
  const double w = fn * kPio2Part3Tail - (r3.error + r2.error);
  const double head = r3.difference - w;
  const double tail = (r3.difference - head) - w;
  return ReducedAngle{n & 3, head, tail};
}

// sin(x + y) for |x + y| <= ~pi/4, y a tail below ulp(x) (fdlibm k_sin.c).
inline double kernelSin(double x, double y) {
  const double z = x * x;
  const double w = z * z;
  const double r = kSin2 + z * (kSin3 + z * kSin4) + z * w * (kSin5 + z * kSin6);
  const double v = z * x;
  return x - ((z * (0.5 * y - v * r) - y) - v * kSin1);
}

// cos(x + y) for |x + y| <= ~pi/4 (FreeBSD k_cos.c: 1 - z/2 with its rounding error
// carried, instead of fdlibm 5.3's bit-built qx; same polynomial).
inline double kernelCos(double x, double y) {
  const double z = x * x;
  const double w = z * z;
  const double r =
      z * (kCos1 + z * (kCos2 + z * kCos3)) + w * w * (kCos4 + z * (kCos5 + z * kCos6));
  const double hz = 0.5 * z;
  const double one_minus_hz = 1.0 - hz;
  return one_minus_hz + (((1.0 - one_minus_hz) - hz) + (z * r - x * y));
}

// a * b = product + error exactly (Dekker's TwoProduct with Veltkamp's split, no FMA),
// valid while a, b times 2^27 do not overflow and the error stays normal (|a b| >= 2^-969).
struct ExactProduct {
  double product;
  double error;
};
struct SplitHalves {
  double high;  // 26 significant bits
  double low;
};
inline SplitHalves veltkampSplit(double x) {
  constexpr double kVeltkampFactor = 134217729.0;  // 2^27 + 1
  const double scaled = kVeltkampFactor * x;
  const double high = scaled - (scaled - x);
  return SplitHalves{high, x - high};
}
inline ExactProduct exactProduct(double a, double b) {
  const SplitHalves sa = veltkampSplit(a);
  const SplitHalves sb = veltkampSplit(b);
  const double product = a * b;
  const double error =
      (((sa.high * sb.high - product) + sa.high * sb.low) + sa.low * sb.high) + sa.low * sb.low;
  return ExactProduct{product, error};
}
inline ExactProduct exactSquare(double x) { return exactProduct(x, x); }

// hypot's rescaling by powers of two (exact both ways) keeps the squares of both legs
// normal and finite: the larger leg lands in [2^-300, 2^424] and the smaller one is at
// least 2^-60 times it (otherwise the result is the larger leg, see hypotPortable).
struct HypotScale {
  double scale;
  double unscale;
};
inline HypotScale scaleForHypot(double larger) {
  if (larger > 0x1p300) return HypotScale{0x1p-600, 0x1p600};
  if (larger < 0x1p-700) return HypotScale{0x1p1000, 0x1p-1000};
  if (larger < 0x1p-300) return HypotScale{0x1p600, 0x1p-600};
  return HypotScale{1.0, 1.0};
}

// atan on [0, 7/16) directly, else reduced to a breakpoint b in {0.5, 1, 1.5, inf}:
// atan x = atan b + atan((x - b) / (1 + b x)), atan b as head + tail (fdlibm s_atan.c).
constexpr double kAtanHead[4] = {4.63647609000806093515e-01, 7.85398163397448278999e-01,
                                 9.82793723247329054082e-01, 1.57079632679489655800e+00};
constexpr double kAtanTail[4] = {2.26987774529616870924e-17, 3.06161699786838301793e-17,
                                 1.39033110312309984516e-17, 6.12323399573676603587e-17};
// Odd minimax polynomial of atan on [-7/16, 7/16] (fdlibm aT[0..10]).
constexpr double kAtan[11] = {
    3.33333333333329318027e-01,  -1.99999999998764832476e-01, 1.42857142725034663711e-01,
    -1.11111104054623557880e-01, 9.09088713343650656196e-02,  -7.69187620504482999495e-02,
    6.66107313738753120669e-02,  -5.83357013379057348645e-02, 4.97687799461593236017e-02,
    -3.65315727442169155270e-02, 1.62858201153657823623e-02};
constexpr double kPi = 3.1415926535897931160e+00;
constexpr double kPiTail = 1.2246467991473531772e-16;  // pi - kPi
constexpr double kHalfPi = 1.5707963267948965580e+00;
constexpr double kHalfPiTail = 6.12323399573676603587e-17;  // pi/2 - kHalfPi

// atan(x + x_tail) for x >= 0 (not NaN), x_tail a correction below ulp(x) (the rounding
// error of atan2's quotient) added to first order, atan'(x) = 1 / (1 + x^2). fdlibm s_atan.c
// with its thresholds (0x3fdc0000 = 7/16, 0x3fe60000 = 11/16, 0x3ff30000 = 19/16,
// 0x40038000 = 39/16, 2^66) as doubles.
inline double atanNonNegative(double x, double x_tail) {
  if (x >= 0x1p66) return kAtanHead[3] + kAtanTail[3];
  if (x < kTinyArgument) return x + x_tail;
  const double correction = x_tail / (1.0 + x * x);
  int id = -1;
  if (x >= 0.4375) {
    if (x < 0.6875) {
      id = 0;
      x = (2.0 * x - 1.0) / (2.0 + x);
    } else if (x < 1.1875) {
      id = 1;
      x = (x - 1.0) / (x + 1.0);
    } else if (x < 2.4375) {
      id = 2;
      x = (x - 1.5) / (1.0 + 1.5 * x);
    } else {
      id = 3;
      x = -1.0 / x;
    }
  }
  const double z = x * x;
  const double w = z * z;
  const double odd =
      z * (kAtan[0] +
           w * (kAtan[2] + w * (kAtan[4] + w * (kAtan[6] + w * (kAtan[8] + w * kAtan[10])))));
  const double even =
      w * (kAtan[1] + w * (kAtan[3] + w * (kAtan[5] + w * (kAtan[7] + w * kAtan[9]))));
  if (id < 0) return x + (correction - x * (odd + even));
  return kAtanHead[id] - (((x * (odd + even) - kAtanTail[id]) - x) - correction);
}

// atan(y / x) for finite y, x > 0 with y <= x 2^60: the quotient q = fl(y / x) and its
// rounding error (y - q x) / x, exact by TwoProduct after a common power-of-two scaling.
inline double atanOfQuotient(double y, double x) {
  const HypotScale scaling = scaleForHypot(y < x ? x : y);
  const double ys = y * scaling.scale;
  const double xs = x * scaling.scale;
  const double quotient = ys / xs;
  if (!(ys >= xs * 0x1p-60)) return atanNonNegative(quotient, 0.0);  // error not normal
  const ExactProduct back = exactProduct(quotient, xs);
  return atanNonNegative(quotient, ((ys - back.product) - back.error) / xs);
}

}  // namespace detail

struct SinCos {
  double sin;
  double cos;
};

// sin and cos of x (radians) with one shared reduction. NaN or +-inf in: NaN out.
inline SinCos sinCosRad(double x) {
  const double magnitude = std::fabs(x);
  if (magnitude < detail::kTinyArgument) return SinCos{x, 1.0};
  if (!(magnitude <= detail::kMediumRangeMax)) {
    if (!(magnitude <= std::numeric_limits<double>::max())) {  // NaN or infinite
      const double nan = x - x;
      return SinCos{nan, nan};
    }
    x = std::fmod(x, detail::kTwoPiRounded);  // exact: |x| < 2 pi afterwards
  }
  const detail::ReducedAngle a = detail::reduceByHalfPi(x);
  const double s = detail::kernelSin(a.head, a.tail);
  const double c = detail::kernelCos(a.head, a.tail);
  switch (a.quadrant) {
    case 0:
      return SinCos{s, c};
    case 1:
      return SinCos{c, -s};
    case 2:
      return SinCos{-s, -c};
    default:
      return SinCos{-c, s};
  }
}

inline double sinRad(double x) { return sinCosRad(x).sin; }
inline double cosRad(double x) { return sinCosRad(x).cos; }

struct SinCosF {
  float sin;
  float cos;
};

// Single precision (the float model of tests/model): the double results, each rounded once.
inline SinCosF sinCosRad(float x) {
  const SinCos d = sinCosRad(static_cast<double>(x));
  return SinCosF{static_cast<float>(d.sin), static_cast<float>(d.cos)};
}

// sqrt(a^2 + b^2) without overflow or underflow of the squares, as C99 hypot: +inf if
// either leg is infinite (even with a NaN), NaN if a leg is NaN, otherwise finite or
// +inf on overflow of the result itself. h = sqrt(a^2 + b^2) is refined once by Newton's
// step h + (a^2 + b^2 - h^2) / (2 h) with the squares exact (exactSquare), so the result
// is within ~0.5 ulp.
inline double hypotPortable(double a, double b) {
  const double abs_a = std::fabs(a);
  const double abs_b = std::fabs(b);
  if (std::isinf(a) || std::isinf(b)) return std::numeric_limits<double>::infinity();
  if (std::isnan(a) || std::isnan(b)) return a + b;
  const double larger = abs_a < abs_b ? abs_b : abs_a;
  const double smaller = abs_a < abs_b ? abs_a : abs_b;
  // smaller^2 < 2^-120 larger^2: sqrt rounds to larger (also covers smaller == 0).
  if (smaller < larger * 0x1p-60 || larger == 0.0) return larger;
  const detail::HypotScale scaling = detail::scaleForHypot(larger);
  const double x = larger * scaling.scale;
  const double y = smaller * scaling.scale;
  const detail::ExactProduct x2 = detail::exactSquare(x);
  const double h = std::sqrt(x2.product + y * y);
  const detail::ExactProduct y2 = detail::exactSquare(y);
  const detail::ExactProduct h2 = detail::exactSquare(h);
  // x^2 + y^2 - h^2: x2.product - h2.product is exact (Sterbenz: h^2 / 2 <= x^2 <= h^2).
  const double residual =
      ((x2.product - h2.product) + y2.product) + ((x2.error + y2.error) - h2.error);
  return (h + residual / (2.0 * h)) * scaling.unscale;
}

// atan2(y, x) in [-pi, pi] (fdlibm e_atan2.c, with C99's special values: signed zeros,
// infinities; NaN in, NaN out). Where fdlibm compares exponents (|y/x| beyond 2^60 either
// way) this compares |y| with |x| 2^60, which keeps y / x from overflowing. Unlike fdlibm
// the rounding error of y / x is carried into atan (atanOfQuotient): within 1 ulp.
inline double atan2Portable(double y, double x) {
  if (std::isnan(x) || std::isnan(y)) return x + y;
  const bool y_negative = std::signbit(y);
  const bool x_negative = std::signbit(x);
  const double abs_y = std::fabs(y);
  const double abs_x = std::fabs(x);
  double angle = 0.0;  // angle of (|y|, x), in [0, pi]
  if (abs_y == 0.0) {
    angle = x_negative ? detail::kPi : 0.0;
  } else if (abs_x == 0.0) {
    angle = detail::kHalfPi;
  } else if (std::isinf(abs_x)) {
    const double quarter = std::isinf(abs_y) ? 0.25 * detail::kPi : 0.0;
    angle = x_negative ? detail::kPi - quarter : quarter;
  } else if (std::isinf(abs_y) || abs_y > abs_x * 0x1p60) {
    angle = detail::kHalfPi;
  } else if (!x_negative) {
    angle = detail::atanOfQuotient(abs_y, abs_x);
  } else if (abs_y > abs_x) {  // (pi/2, 3 pi/4): pi/2 + atan(|x| / |y|), no cancellation
    angle = detail::kHalfPi + (detail::atanOfQuotient(abs_x, abs_y) + detail::kHalfPiTail);
  } else {  // [3 pi/4, pi]: pi - atan(|y| / |x|), the subtrahend below pi/4
    const double base = abs_y < abs_x * 0x1p-60 ? 0.0 : detail::atanOfQuotient(abs_y, abs_x);
    angle = detail::kPi - (base - detail::kPiTail);
  }
  return y_negative ? -angle : angle;
}

}  // namespace lwr::math
