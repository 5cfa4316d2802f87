// Named controller faults (bit flags) and the controller mode, as written into
// hal::TorqueCommandMsg::fault_flags / status_word and the StepReport.
// What sets and what clears each flag, and the safe behaviour it triggers, is
// documented in docs/controller.md ("Fault flags").
#pragma once

#include <cstdint>

namespace lwr::control {

// Faults are re-evaluated every tick: a flag is set in the tick where its cause is
// observed and is clear in the next tick where the cause is gone (no latching here;
// a supervisor may latch TorqueCommandMsg::fault_flags if it wants).
enum FaultFlag : std::uint32_t {
  kFaultNone = 0u,
  kJointStateNonFinite = 1u << 0,    // NaN/Inf in q, qd or the stamp
  kJointStateOutOfRange = 1u << 1,   // q beyond limits + tolerance, or |qd| implausible
  kJointStateInvalid = 1u << 2,      // backend says valid = false (no new sample)
  kTimestampNotAdvancing = 1u << 3,  // joint stamp or controller time not increasing
  kJointStateTimeout = 1u << 4,      // no usable joint sample for longer than the timeout
  kObstacleStale = 1u << 5,          // no fresh obstacle measurement this tick (worst-case used)
  kObstacleInvalid = 1u << 6,        // obstacle message valid but with bad content
  kObstacleInsideRobot = 1u << 7,    // obstacle penetrates the end-effector geometry (d < 0)
  kObstacleTimeout = 1u << 8,        // obstacle unknown for longer than the timeout: braking
  kModelFailure = 1u << 9,           // model update / Cholesky / Jacobian failed
  kQpInfeasible = 1u << 10,          // solver reported infeasible
  kQpIterationLimit = 1u << 11,      // solver stopped at a step, round or work bound
  kQpInvalid = 1u << 12,             // solver rejected the problem or returned non-finite x
  kQpSolutionRejected = 1u << 13,    // solver point violates hard constraints: braking used
  kCommandClamped = 1u << 14,        // final torque clamped to limits or rate
  kCommandNonFinite = 1u << 15,      // computed torque was non-finite (replaced by braking)
  kConfigInvalid = 1u << 16,         // configure() rejected the config: controller brakes
  kTrajectoryInvalid = 1u << 17,     // trajectory sample non-finite
  // Values repeat while the stamps advance, against the model / the reported velocity
  // (frozen_sensor.hpp; docs/controller.md "Frozen sensors").
  kJointStateFrozen = 1u << 18,  // joint reading unchanged while the model predicts motion
  kObstacleFrozen = 1u << 19,    // obstacle position unchanged while its velocity says it moves
  // The tick's solver work budget (qp::kControllerTickWork) ran out: the tracking solve
  // stopped (its best point is used only if it satisfies every hard constraint) or the
  // retreat solve stopped or was left out; the command is then that point or braking.
  kTickBudgetExhausted = 1u << 20,
  // Whole-arm rows (ControllerConfig::whole_arm): more link pairs need an energy row than
  // the QP holds (kQpArmRows), or a link pair could not be evaluated: some part of the arm
  // would be unconstrained, so the tick brakes (docs/controller.md "Whole-arm rows").
  kArmRowsOverflow = 1u << 21,
};

inline constexpr int kNumFaultFlags = 22;

// Name of ONE flag (the lowest set bit of `flag` if several are set).
constexpr const char* toString(FaultFlag flag) {
  switch (flag) {
    case kFaultNone:
      return "none";
    case kJointStateNonFinite:
      return "joint_state_non_finite";
    case kJointStateOutOfRange:
      return "joint_state_out_of_range";
    case kJointStateInvalid:
      return "joint_state_invalid";
    case kTimestampNotAdvancing:
      return "timestamp_not_advancing";
    case kJointStateTimeout:
      return "joint_state_timeout";
    case kObstacleStale:
      return "obstacle_stale";
    case kObstacleInvalid:
      return "obstacle_invalid";
    case kObstacleInsideRobot:
      return "obstacle_inside_robot";
    case kObstacleTimeout:
      return "obstacle_timeout";
    case kModelFailure:
      return "model_failure";
    case kQpInfeasible:
      return "qp_infeasible";
    case kQpIterationLimit:
      return "qp_iteration_limit";
    case kQpInvalid:
      return "qp_invalid";
    case kQpSolutionRejected:
      return "qp_solution_rejected";
    case kCommandClamped:
      return "command_clamped";
    case kCommandNonFinite:
      return "command_non_finite";
    case kConfigInvalid:
      return "config_invalid";
    case kTrajectoryInvalid:
      return "trajectory_invalid";
    case kJointStateFrozen:
      return "joint_state_frozen";
    case kObstacleFrozen:
      return "obstacle_frozen";
    case kTickBudgetExhausted:
      return "tick_budget_exhausted";
    case kArmRowsOverflow:
      return "arm_rows_overflow";
  }
  return "unknown";
}

// Name of the i-th flag bit (0 <= i < kNumFaultFlags), for log headers.
constexpr const char* faultBitName(int i) {
  return (i >= 0 && i < kNumFaultFlags) ? toString(static_cast<FaultFlag>(1u << i)) : "unknown";
}

// Writes the names of all set flags, '|' separated, into buf (always NUL-terminated,
// truncated if too small). Returns the number of characters written (without NUL).
inline int faultsToString(std::uint32_t flags, char* buf, int size) {
  if (buf == nullptr || size <= 0) return 0;
  int n = 0;
  auto put = [&](const char* s) {
    for (; *s != '\0' && n < size - 1; ++s) buf[n++] = *s;
  };
  if (flags == 0u) put("none");
  bool first = true;
  for (int i = 0; i < kNumFaultFlags; ++i) {
    if ((flags & (1u << i)) != 0u) {
      if (!first) put("|");
      put(faultBitName(i));
      first = false;
    }
  }
  buf[n] = '\0';
  return n;
}

// Controller mode (low byte of TorqueCommandMsg::status_word).
enum class Mode : std::uint8_t {
  kTracking = 0,       // QP solution applied (energy constraint may or may not apply)
  kTrackingBestPoint,  // solver not optimal, but its point satisfied all hard constraints
  kDampedBraking,      // fallback: tau = b(q, qd) - s D M qd (or g(q) - s D M qd), braking.hpp
  kHoldLastValid,      // joint state unusable: braking computed at the last valid state
  kNotConfigured,      // configure() not called or failed: zero-velocity braking at last q
  // Energy row infeasible (or the solver point rejected) while the obstacle approaches
  // along n or d is in zone 2 (eq. 4-6): the contact cannot be avoided within the
  // limit, so the arm retreats at full available torque, tau = argmax -n^T a_C over the
  // torque box and the joint-limit rows (eq. 12, 13 + braking), the energy row dropped
  // (ControllerConfig::retreat_when_infeasible; docs/controller.md "Retreat").
  // Appended last: the numeric values of the other modes (status_word) are unchanged.
  kRetreat,
};

constexpr const char* toString(Mode m) {
  switch (m) {
    case Mode::kTracking:
      return "tracking";
    case Mode::kTrackingBestPoint:
      return "tracking_best_point";
    case Mode::kDampedBraking:
      return "damped_braking";
    case Mode::kHoldLastValid:
      return "hold_last_valid";
    case Mode::kNotConfigured:
      return "not_configured";
    case Mode::kRetreat:
      return "retreat";
  }
  return "unknown";
}

// status_word = mode | solver status << 8 | min(iterations, 0xffff) << 16.
constexpr std::uint32_t packStatusWord(Mode mode, std::uint8_t solver_status, int iterations) {
  const std::uint32_t it =
      iterations < 0 ? 0u
                     : (iterations > 0xffff ? 0xffffu : static_cast<std::uint32_t>(iterations));
  return static_cast<std::uint32_t>(mode) | (static_cast<std::uint32_t>(solver_status) << 8) |
         (it << 16);
}

}  // namespace lwr::control
