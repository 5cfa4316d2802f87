// Output back ends of the on-target harness: semihosting on the Cortex-M7 image,
// stdio elsewhere.
#include "target_test.hpp"

#include <cmath>

#if defined(LWR_TT_BAREMETAL)
#include "lwr/hal/cortex_m7/board.hpp"
#else
#include <cstdio>
#endif

namespace lwr::tt {
namespace {

int g_failures = 0;
int g_checks = 0;

}  // namespace

void print(const char* text) {
#if defined(LWR_TT_BAREMETAL)
  lwr::hal::cortex_m7::writeString(text);
#else
  std::fputs(text, stdout);
#endif
}

void newline() { print("\n"); }

void printUint(unsigned long long value) {
  char buffer[24];
  int n = 0;
  do {
    buffer[n++] = static_cast<char>('0' + value % 10U);
    value /= 10U;
  } while (value != 0U && n < 23);
  char out[24];
  for (int i = 0; i < n; ++i) {
    out[i] = buffer[n - 1 - i];
  }
  out[n] = '\0';
  print(out);
}

void printInt(long long value) {
  if (value < 0) {
    print("-");
    printUint(static_cast<unsigned long long>(-(value + 1)) + 1U);
  } else {
    printUint(static_cast<unsigned long long>(value));
  }
}

void printDouble(double value, int digits) {
  if (std::isnan(value)) {
    print("nan");
    return;
  }
  if (std::isinf(value)) {
    print(value < 0 ? "-inf" : "inf");
    return;
  }
  if (value < 0) {
    print("-");
    value = -value;
  }
  if (digits < 1) digits = 1;
  if (digits > 17) digits = 17;
  int exponent = 0;
  if (value != 0.0) {
    exponent = static_cast<int>(std::floor(std::log10(value)));
    value /= std::pow(10.0, exponent);
    if (value >= 10.0) {  // log10 rounding at exact powers of ten
      value /= 10.0;
      ++exponent;
    } else if (value < 1.0) {
      value *= 10.0;
      --exponent;
    }
  }
  // Round to `digits` significant digits as an integer mantissa.
  double scaled = std::round(value * std::pow(10.0, digits - 1));
  if (scaled >= std::pow(10.0, digits)) {
    scaled /= 10.0;
    ++exponent;
  }
  auto mantissa = static_cast<unsigned long long>(scaled);
  char text[40];
  int n = 0;
  char digit_text[20];
  for (int i = digits - 1; i >= 0; --i) {
    digit_text[i] = static_cast<char>('0' + mantissa % 10U);
    mantissa /= 10U;
  }
  text[n++] = digit_text[0];
  if (digits > 1) {
    text[n++] = '.';
    for (int i = 1; i < digits; ++i) text[n++] = digit_text[i];
  }
  text[n++] = 'e';
  text[n] = '\0';
  print(text);
  printInt(exponent);
}

bool check(bool ok, const char* expression, const char* file, int line) {
  ++g_checks;
  if (!ok) {
    ++g_failures;
    print(file);
    print(":");
    printInt(line);
    print(": check failed: ");
    print(expression);
    newline();
  }
  return ok;
}

bool checkNear(double actual, double expected, double tolerance, const char* actual_text,
               const char* expected_text, const char* file, int line) {
  const bool ok = std::fabs(actual - expected) <= tolerance;  // false for NaN
  ++g_checks;
  if (!ok) {
    ++g_failures;
    print(file);
    print(":");
    printInt(line);
    print(": check failed: |");
    print(actual_text);
    print(" - ");
    print(expected_text);
    print("| <= ");
    printDouble(tolerance, 3);
    print("  (actual ");
    printDouble(actual, 17);
    print(", expected ");
    printDouble(expected, 17);
    print(")");
    newline();
  }
  return ok;
}

void metric(const char* name, double value) {
  print("METRIC ");
  print(name);
  print(" ");
  printDouble(value, 10);
  newline();
}

void metricUint(const char* name, unsigned long long value) {
  print("METRIC ");
  print(name);
  print(" ");
  printUint(value);
  newline();
}

int failureCount() { return g_failures; }
int checkCount() { return g_checks; }

int finish(const char* test_name) {
  print(g_failures == 0 ? "[  PASSED  ] " : "[  FAILED  ] ");
  print(test_name);
  print(": ");
  printInt(g_checks);
  print(" checks, ");
  printInt(g_failures);
  print(" failed");
  newline();
  return g_failures == 0 ? 0 : 1;
}

}  // namespace lwr::tt
