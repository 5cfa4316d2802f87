// Shared helpers for the model tests: reproducible random states within the limits.
#pragma once

#include <algorithm>
#include <cmath>
#include <random>

#include "lwr/model/algorithms.hpp"
#include "lwr/model/model.hpp"

namespace lwr::test {

struct StateSampler {
  explicit StateSampler(unsigned seed) : rng(seed) {}
  std::mt19937_64 rng;
  double uniform(double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng);
  }
  Vec7<double> q(const Model<double>& m) {
    Vec7<double> v;
    for (int j = 0; j < kDof; ++j) v(j) = uniform(m.q_min_rad(j), m.q_max_rad(j));
    return v;
  }
  Vec7<double> qd(const Model<double>& m) {
    Vec7<double> v;
    for (int j = 0; j < kDof; ++j) v(j) = uniform(-m.qd_max_rad_s(j), m.qd_max_rad_s(j));
    return v;
  }
  Vec7<double> qdd(double amax) {
    Vec7<double> v;
    for (int j = 0; j < kDof; ++j) v(j) = uniform(-amax, amax);
    return v;
  }
};

// ||a - b||_inf / max(1, ||b||_inf): absolute near zero, relative for large values.
template <typename A, typename B>
double relErr(const A& a, const B& b) {
  const double scale = std::max(1.0, b.template lpNorm<Eigen::Infinity>());
  return (a - b).template lpNorm<Eigen::Infinity>() / scale;
}

}  // namespace lwr::test
