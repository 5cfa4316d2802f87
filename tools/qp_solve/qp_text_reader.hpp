// Host-side reader of the QP replay text format (docs/qp_file_format.md); the writer is
// lwr/qp/text_format.hpp (firmware, no I/O). Used by tools/qp_solve and tests/qp.
#pragma once

#include <cstdlib>
#include <istream>
#include <sstream>
#include <string>
#include <vector>

#include "lwr/qp/problem.hpp"

namespace lwr::qp::text {

struct RawCone {
  bool enabled = false;
  double d = 0.0;
  std::vector<double> F, g, c;
};

struct RawProblem {
  std::string name;
  int n = 0, m = 0, nc = 0, cd = 0;
  std::vector<double> H, f, lb, ub, A, lbA, ubA;
  std::vector<RawCone> cones;
};

inline bool parseNumber(const std::string& tok, double& v) {
  const char* s = tok.c_str();
  char* end = nullptr;
  v = std::strtod(s, &end);
  return end != s && *end == '\0';
}

// Reads every problem of the stream. Returns false with a message on a format error.
inline bool readProblems(std::istream& in, std::vector<RawProblem>& out, std::string& err) {
  std::vector<std::string> toks;
  std::string line;
  while (std::getline(in, line)) {
    const auto hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    std::istringstream ls(line);
    std::string t;
    while (ls >> t) toks.push_back(t);
  }
  std::size_t pos = 0;
  auto next = [&](std::string& t) {
    if (pos >= toks.size()) return false;
    t = toks[pos++];
    return true;
  };
  auto expect = [&](const char* tag) {
    std::string t;
    if (!next(t) || t != tag) {
      err = std::string("expected '") + tag + "' near token " + std::to_string(pos);
      return false;
    }
    return true;
  };
  auto numbers = [&](const char* tag, std::size_t count, std::vector<double>& v) {
    if (!expect(tag)) return false;
    v.resize(count);
    for (std::size_t i = 0; i < count; ++i) {
      std::string t;
      if (!next(t) || !parseNumber(t, v[i])) {
        err = std::string("bad number in '") + tag + "' near token " + std::to_string(pos);
        return false;
      }
    }
    return true;
  };
  auto integer = [&](int& v) {
    std::string t;
    double d = 0;
    if (!next(t) || !parseNumber(t, d)) return false;
    v = static_cast<int>(d);
    return static_cast<double>(v) == d;
  };
  while (pos < toks.size()) {
    RawProblem p;
    if (!expect("qp")) return false;
    if (!next(p.name) || !integer(p.n) || !integer(p.m) || !integer(p.nc) || !integer(p.cd) ||
        p.n < 1 || p.m < 0 || p.nc < 0 || p.cd < 0) {
      err = "bad 'qp' header near token " + std::to_string(pos);
      return false;
    }
    const auto n = static_cast<std::size_t>(p.n), m = static_cast<std::size_t>(p.m),
               cd = static_cast<std::size_t>(p.cd);
    if (!numbers("H", n * n, p.H) || !numbers("f", n, p.f) || !numbers("lb", n, p.lb) ||
        !numbers("ub", n, p.ub) || !numbers("A", m * n, p.A) || !numbers("lbA", m, p.lbA) ||
        !numbers("ubA", m, p.ubA))
      return false;
    for (int i = 0; i < p.nc; ++i) {
      RawCone c;
      int idx = 0, en = 0;
      std::string t;
      if (!expect("cone") || !integer(idx) || idx != i || !integer(en) || !next(t) ||
          !parseNumber(t, c.d)) {
        err = "bad 'cone' header near token " + std::to_string(pos);
        return false;
      }
      c.enabled = en != 0;
      if (!numbers("F", cd * n, c.F) || !numbers("g", cd, c.g) || !numbers("c", n, c.c))
        return false;
      p.cones.push_back(c);
    }
    if (!expect("end")) return false;
    out.push_back(std::move(p));
  }
  return true;
}

// Element i of a raw vector; the fixed-size side counts in int (Eigen's index type).
inline double rawAt(const std::vector<double>& v, int i) { return v[static_cast<std::size_t>(i)]; }

// Copies a raw problem into a fixed-size one. N must match; unused rows become
// (-inf, +inf) zero rows, unused cones are disabled, a smaller cone dimension is padded
// with zero rows of F and zero entries of g (all exactly equivalent). False if it does
// not fit.
template <int N, int M, int NC, int CD>
bool toProblem(const RawProblem& r, Problem<N, M, NC, CD>& p) {
  if (r.n != N || r.m > M || r.nc > NC || r.cd > CD) return false;
  p.reset();
  for (int i = 0; i < N; ++i) {
    for (int j = 0; j < N; ++j) p.H(i, j) = rawAt(r.H, i * N + j);
    p.f(i) = rawAt(r.f, i);
    p.lb(i) = rawAt(r.lb, i);
    p.ub(i) = rawAt(r.ub, i);
  }
  for (int k = 0; k < r.m; ++k) {
    for (int j = 0; j < N; ++j) p.A(k, j) = rawAt(r.A, k * N + j);
    p.lbA(k) = rawAt(r.lbA, k);
    p.ubA(k) = rawAt(r.ubA, k);
  }
  for (int i = 0; i < r.nc; ++i) {
    const RawCone& c = r.cones[static_cast<std::size_t>(i)];
    p.cones[i].enabled = c.enabled;
    p.cones[i].d = c.d;
    for (int k = 0; k < r.cd; ++k) {
      for (int j = 0; j < N; ++j) p.cones[i].F(k, j) = rawAt(c.F, k * N + j);
      p.cones[i].g(k) = rawAt(c.g, k);
    }
    for (int j = 0; j < N; ++j) p.cones[i].c(j) = rawAt(c.c, j);
  }
  return true;
}

}  // namespace lwr::qp::text
