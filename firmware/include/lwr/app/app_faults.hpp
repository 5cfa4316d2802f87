// Named faults of the application loop (bit flags), kept apart from the controller's
// control::FaultFlag: the controller's word travels in hal::TorqueCommandMsg::fault_flags
// and is compared bit for bit by the replay checks, the loop's word describes what the loop
// saw at the HAL boundary and at the deadline grid (application_loop.hpp).
//
// A HalStatus other than kOk sets the flag of the call that returned it (joint read,
// obstacle read, write) AND the flag of its cause (not active, communication error,
// hardware fault), so both "which call" and "why" are named. kNoData is not an error
// (interfaces.hpp): it only sets a notice flag, which is never latched.
#pragma once

#include <cstdint>

namespace lwr::app {

enum AppFault : std::uint32_t {
  kAppFaultNone = 0u,
  kAppJointReadFailed = 1u << 0,        // readJointState failed: the step sees valid = false
  kAppJointNoData = 1u << 1,            // notice: readJointState returned kNoData
  kAppObstacleReadFailed = 1u << 2,     // readObstacle failed: the step sees a dropout
  kAppObstacleNoData = 1u << 3,         // notice: readObstacle returned kNoData
  kAppWriteFailed = 1u << 4,            // writeTorque did not accept the command
  kAppHalNotActive = 1u << 5,           // cause: a call returned HalStatus::kNotActive
  kAppHalCommunicationError = 1u << 6,  // cause: HalStatus::kCommunicationError
  kAppHalHardwareFault = 1u << 7,       // cause: HalStatus::kHardwareFault
  kAppNotActive = 1u << 8,              // tick() outside the active state: nothing read/written
  kAppDeadlineOverrun = 1u << 9,        // the previous tick ran past its deadline (missed > 0)
  kAppRepeatedOverruns = 1u << 10,      // consecutive overruns reached the limit: safe stop
  kAppCommandInvalid = 1u << 11,        // command non-finite or beyond tau_max: not written,
                                        // safe stop (the controller guarantees it never is)
  kAppSafeStopFailed = 1u << 12,        // deactivate() of the backend failed during a safe stop
};

inline constexpr int kNumAppFaults = 13;

// Flags that are reported per tick but never latched (not faults by themselves).
inline constexpr std::uint32_t kAppNoticeMask = kAppJointNoData | kAppObstacleNoData;

// Flags whose latch keeps the loop in the safe stop until clearFaults().
inline constexpr std::uint32_t kAppSafeStopMask =
    kAppRepeatedOverruns | kAppCommandInvalid | kAppSafeStopFailed;

// Name of ONE flag (the lowest set bit if several are set).
constexpr const char* toString(AppFault fault) {
  switch (fault) {
    case kAppFaultNone:
      return "none";
    case kAppJointReadFailed:
      return "joint_read_failed";
    case kAppJointNoData:
      return "joint_no_data";
    case kAppObstacleReadFailed:
      return "obstacle_read_failed";
    case kAppObstacleNoData:
      return "obstacle_no_data";
    case kAppWriteFailed:
      return "write_failed";
    case kAppHalNotActive:
      return "hal_not_active";
    case kAppHalCommunicationError:
      return "hal_communication_error";
    case kAppHalHardwareFault:
      return "hal_hardware_fault";
    case kAppNotActive:
      return "not_active";
    case kAppDeadlineOverrun:
      return "deadline_overrun";
    case kAppRepeatedOverruns:
      return "repeated_overruns";
    case kAppCommandInvalid:
      return "command_invalid";
    case kAppSafeStopFailed:
      return "safe_stop_failed";
  }
  return "unknown";
}

// Name of the i-th flag bit (0 <= i < kNumAppFaults), for log headers.
constexpr const char* appFaultBitName(int i) {
  return (i >= 0 && i < kNumAppFaults) ? toString(static_cast<AppFault>(1u << i)) : "unknown";
}

}  // namespace lwr::app
