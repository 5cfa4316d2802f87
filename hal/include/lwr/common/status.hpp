// Status codes shared by the firmware modules. Every function that can fail
// returns one of these (no exceptions in firmware/), marked [[nodiscard]].
#pragma once

#include <cstdint>

namespace lwr {

enum class Status : std::uint8_t {
  kOk = 0,
  kNonFiniteInput,       // NaN or Inf in an input
  kOutOfRange,           // finite but physically impossible input
  kNotPositiveDefinite,  // a factorisation met a non-positive pivot
  kInvalidArgument,      // e.g. body index out of range
};

[[nodiscard]] constexpr bool ok(Status s) { return s == Status::kOk; }

constexpr const char* toString(Status s) {
  switch (s) {
    case Status::kOk:
      return "ok";
    case Status::kNonFiniteInput:
      return "non_finite_input";
    case Status::kOutOfRange:
      return "out_of_range";
    case Status::kNotPositiveDefinite:
      return "not_positive_definite";
    case Status::kInvalidArgument:
      return "invalid_argument";
  }
  return "unknown";
}

}  // namespace lwr
