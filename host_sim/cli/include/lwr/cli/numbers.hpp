// Strict parsing of the numbers given on a host tool's command line: the whole text must
// be one number (no trailing characters, no empty text), finite, and in the stated range.
// std::atof / std::atoi would turn "abc" into 0 and "1e999" into inf without a word.
#pragma once

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace lwr::cli {

// True and `out` set if `text` is a finite number in [lo, hi].
inline bool parseDouble(const char* text, double lo, double hi, double& out) {
  if (text == nullptr || *text == '\0') return false;
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(text, &end);
  if (errno != 0 || end == text || *end != '\0' || !std::isfinite(v)) return false;
  if (v < lo || v > hi) return false;
  out = v;
  return true;
}

// True and `out` set if `text` is a decimal integer in [lo, hi].
inline bool parseLong(const char* text, long lo, long hi, long& out) {
  if (text == nullptr || *text == '\0') return false;
  char* end = nullptr;
  errno = 0;
  const long v = std::strtol(text, &end, 10);
  if (errno != 0 || end == text || *end != '\0' || v < lo || v > hi) return false;
  out = v;
  return true;
}

// The error line every tool prints for a bad numeric flag (then exits with status 2).
inline void reportBadNumber(const char* tool, const char* flag, const char* text, double lo,
                            double hi) {
  std::fprintf(stderr, "%s: %s: '%s' is not a number in [%g, %g]\n", tool, flag,
               text == nullptr ? "" : text, lo, hi);
}

}  // namespace lwr::cli
