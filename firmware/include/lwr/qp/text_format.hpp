// Writer of the QP replay text format (docs/qp_file_format.md) into a caller-provided
// char buffer: no I/O, no allocation, no printf (newlib's float printf may allocate), so
// the controller can dump the QP of a tick and the host tool tools/qp_solve replays it.
// Numbers are written as C99 hexadecimal floats (exact: the replay solves bit-identical
// data); the reader also accepts decimal numbers.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>

#include "lwr/qp/problem.hpp"

namespace lwr::qp {

namespace detail {

struct TextSink {
  char* buf;
  std::size_t cap;
  std::size_t len;
  bool overflow;

  void put(char ch) {
    if (len + 1 < cap) {
      buf[len++] = ch;
    } else {
      overflow = true;
    }
  }
  void puts(const char* s) {
    for (int i = 0; i < 64 && s[i] != '\0'; ++i) put(s[i]);  // short literals only
  }
  void putInt(long v) {
    if (v < 0) {
      put('-');
      v = -v;
    }
    char tmp[24];
    int n = 0;
    do {
      tmp[n++] = static_cast<char>('0' + v % 10);
      v /= 10;
    } while (v > 0 && n < 24);
    while (n > 0) put(tmp[--n]);
  }
  // Exact hexadecimal float, e.g. -0x1.8p+1, 0x0p+0, 0x0.0000000000001p-1022, inf, nan.
  void putDouble(double x) {
    std::uint64_t bits = 0;
    std::memcpy(&bits, &x, sizeof bits);
    const bool neg = (bits >> 63) != 0;
    const int biased = static_cast<int>((bits >> 52) & 0x7ff);
    std::uint64_t frac = bits & ((std::uint64_t{1} << 52) - 1);
    if (biased == 0x7ff) {
      if (frac != 0) {
        puts("nan");
      } else {
        puts(neg ? "-inf" : "inf");
      }
      return;
    }
    if (neg) put('-');
    if (biased == 0 && frac == 0) {
      puts("0x0p+0");
      return;
    }
    puts(biased == 0 ? "0x0" : "0x1");
    int digits = 13;
    while (digits > 0 && (frac & 0xf) == 0) {
      frac >>= 4;
      --digits;
    }
    if (digits > 0) {
      put('.');
      for (int k = digits - 1; k >= 0; --k) {
        const int nib = static_cast<int>((frac >> (4 * k)) & 0xf);
        put(static_cast<char>(nib < 10 ? '0' + nib : 'a' + nib - 10));
      }
    }
    put('p');
    const int e = biased == 0 ? -1022 : biased - 1023;
    if (e >= 0) put('+');
    putInt(e);
  }
  template <typename Derived>
  void putMatrix(const char* tag, const Eigen::MatrixBase<Derived>& m) {
    puts(tag);
    for (int i = 0; i < m.rows(); ++i) {
      for (int j = 0; j < m.cols(); ++j) {
        put(' ');
        putDouble(m(i, j));
      }
    }
    put('\n');
  }
};

}  // namespace detail

// Formats one problem (name: letters, digits, '_' or '-', up to 63 characters, may be
// null) into buf. Returns the number of characters written, excluding the terminating
// NUL; returns 0 (and writes an empty string when cap > 0) if buf is too small.
template <int N, int M, int NC, int CD>
[[nodiscard]] std::size_t formatProblem(const Problem<N, M, NC, CD>& p, const char* name, char* buf,
                                        std::size_t cap) {
  if (buf == nullptr || cap == 0) return 0;
  detail::TextSink s{buf, cap, 0, false};
  s.puts("qp ");
  s.puts(name != nullptr && name[0] != '\0' ? name : "problem");
  s.put(' ');
  s.putInt(N);
  s.put(' ');
  s.putInt(M);
  s.put(' ');
  s.putInt(NC);
  s.put(' ');
  s.putInt(CD);
  s.put('\n');
  s.putMatrix("H", p.H);
  s.putMatrix("f", p.f.transpose());
  s.putMatrix("lb", p.lb.transpose());
  s.putMatrix("ub", p.ub.transpose());
  s.putMatrix("A", p.A);
  s.putMatrix("lbA", p.lbA.transpose());
  s.putMatrix("ubA", p.ubA.transpose());
  for (int i = 0; i < NC; ++i) {
    const Cone<N, CD>& c = p.cones[i];
    s.puts("cone ");
    s.putInt(i);
    s.puts(c.enabled ? " 1 " : " 0 ");
    s.putDouble(c.d);
    s.put('\n');
    s.putMatrix("F", c.F);
    s.putMatrix("g", c.g.transpose());
    s.putMatrix("c", c.c.transpose());
  }
  s.puts("end\n");
  if (s.overflow) {
    buf[0] = '\0';
    return 0;
  }
  buf[s.len] = '\0';
  return s.len;
}

// Upper bound of the characters formatProblem needs (for sizing the buffer).
template <int N, int M, int NC, int CD>
constexpr std::size_t formatProblemCapacity() {
  // 24 characters per number at most ("-0x1.fffffffffffffp+1023" and a space).
  return static_cast<std::size_t>(25) *
             (N * N + 3 * N + M * N + 2 * M + NC * (CD * N + CD + N + 1)) +
         64 * (12 + 4 * NC) + 1;
}

}  // namespace lwr::qp
