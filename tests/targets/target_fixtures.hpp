// Shared, portable fixtures of the on-target tests: a deterministic pseudo-random
// generator (no <random> state tables in a 64 KiB RAM budget) and small helpers.
#pragma once

#include <cmath>
#include <cstdint>

#include "lwr/common/types.hpp"
#include "lwr/model/robot_params.hpp"

namespace lwr::targets {

// xorshift64*: deterministic on every target, no heap, 8 bytes of state.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : s_(seed != 0 ? seed : 0x9E3779B97F4A7C15ULL) {}
  std::uint64_t next() {
    s_ ^= s_ >> 12;
    s_ ^= s_ << 25;
    s_ ^= s_ >> 27;
    return s_ * 0x2545F4914F6CDD1DULL;
  }
  // Uniform in [lo, hi).
  double uniform(double lo, double hi) {
    const double u = static_cast<double>(next() >> 11) * (1.0 / 9007199254740992.0);
    return lo + (hi - lo) * u;
  }

 private:
  std::uint64_t s_;
};

// A joint configuration drawn uniformly within `fraction` of the URDF position limits.
inline Vec7<double> randomPosture(Rng& rng, double fraction = 0.9) {
  Vec7<double> q;
  for (int i = 0; i < kDof; ++i) {
    q(i) = fraction * rng.uniform(robot_params::joints[i].position_min_rad,
                                  robot_params::joints[i].position_max_rad);
  }
  return q;
}

inline Vec7<double> randomVelocity(Rng& rng, double fraction = 1.0) {
  Vec7<double> qd;
  for (int i = 0; i < kDof; ++i) {
    const double v = robot_params::joints[i].velocity_max_rad_s;
    qd(i) = fraction * rng.uniform(-v, v);
  }
  return qd;
}

}  // namespace lwr::targets
