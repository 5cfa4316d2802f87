// The application loop of the firmware, ONE for every platform (ros2_control style):
//
//   configure(cfg, traj) -> activate() -> tick() ... tick() -> deactivate()
//
// Each tick (libfranka's read-once control loop): deadline bookkeeping -> read the joint
// state once -> read the obstacle once -> Controller::step -> command check (finite,
// within tau_max) -> writeTorque. Every HalStatus becomes named AppFault flags
// (app_faults.hpp); nothing is dropped. The loop changes nothing the controller computes:
// a kOk read is handed to step() as it came, so the torque, status word and controller
// fault flags are those of a direct call.
//
// Faults: tick() returns the flags of this tick; the latched word is the OR of every
// non-notice flag since the last clearFaults(). `overrun_safe_stop_count` consecutive
// ticks entered with missed deadlines, an invalid command, or a failed safe stop put the
// loop into the safe stop: the backend is deactivated (RobotHardware::deactivate =
// brake / hold), no torque is written, activate() is refused until clearFaults().
//
// Who owns what: the controller and the backend are owned by the caller (static storage
// on the bare-metal image); the loop holds references and preallocated messages.
// No heap, no exceptions, no I/O, bounded work per tick.
#pragma once

#include <cstdint>

#include "lwr/app/app_faults.hpp"
#include "lwr/control/controller.hpp"
#include "lwr/hal/interfaces.hpp"
#include "lwr/hal/messages.hpp"

namespace lwr::app {

// The loop's own lifecycle (the backend's is hal::LifecycleState).
enum class AppState : std::uint8_t {
  kUnconfigured,  // configure() not called or rejected
  kInactive,      // configured, no torque written
  kActive,        // tick() reads, steps and writes
  kSafeStopped,   // a safe-stop fault latched: backend deactivated, waits for clearFaults()
};

// Result of a lifecycle call (the loop never throws).
enum class AppStatus : std::uint8_t {
  kOk = 0,
  kWrongState,          // the call is not allowed in the current AppState
  kControllerRejected,  // Controller::configure rejected the config or trajectory
  kHardwareRefused,     // the backend's configure/activate/deactivate did not return kOk
  kSafeStopLatched,     // activate() while a safe-stop fault is latched
};

struct ApplicationLoopConfig {
  // Consecutive ticks entered with missed deadlines that trigger the safe stop (0: never).
  std::uint32_t overrun_safe_stop_count = 3;
};

// What the tick source says about this tick.
struct TickTiming {
  double now_s = 0.0;                  // the controller's monotonic clock for this tick [s]
  std::uint32_t missed_deadlines = 0;  // grid deadlines skipped just before this tick
};

struct TickResult {
  std::uint32_t faults = kAppFaultNone;   // AppFault bits of this tick (notices included)
  std::uint32_t latched = kAppFaultNone;  // the latched word after this tick
  bool stepped = false;                   // Controller::step ran this tick
  bool written = false;                   // writeTorque accepted the command
};

class ApplicationLoop {
 public:
  ApplicationLoop(control::Controller& controller, hal::RobotHardware& hardware,
                  const ApplicationLoopConfig& config = ApplicationLoopConfig{});

  // From kUnconfigured or kInactive: Controller::configure (resets the controller's
  // per-run state), then the backend's configure() when it is still unconfigured.
  [[nodiscard]] AppStatus configure(const control::ControllerConfig& cfg,
                                    const control::TrajectoryParams& traj);
  // kInactive -> kActive (backend activate()); refused while a safe-stop fault is latched.
  [[nodiscard]] AppStatus activate();
  // kActive -> kInactive (backend deactivate(): brake / hold). In kSafeStopped the backend
  // is already deactivated: kOk, the loop stays safe-stopped until clearFaults().
  [[nodiscard]] AppStatus deactivate();

  // One tick: see the file comment. Outside kActive only kAppNotActive is set.
  TickResult tick(const TickTiming& timing);

  // Clears the latched word and the overrun count; kSafeStopped -> kInactive.
  void clearFaults();

  [[nodiscard]] AppState state() const { return state_; }
  [[nodiscard]] std::uint32_t latchedFaults() const { return latched_; }
  [[nodiscard]] std::uint32_t consecutiveOverruns() const { return consecutive_overruns_; }
  // This tick's inputs as handed to step(), its command and report (valid after tick()).
  [[nodiscard]] const hal::JointStateMsg& jointState() const { return joint_state_; }
  [[nodiscard]] const hal::ObstacleMsg& obstacle() const { return obstacle_; }
  [[nodiscard]] const hal::TorqueCommandMsg& command() const { return command_; }
  [[nodiscard]] const control::StepReport& report() const { return report_; }
  [[nodiscard]] const control::Controller& controller() const { return controller_; }

 private:
  std::uint32_t countOverrun(std::uint32_t missed_deadlines);
  std::uint32_t readInputs();
  std::uint32_t safeStop();
  TickResult finish(std::uint32_t faults, bool stepped, bool written);

  control::Controller& controller_;
  hal::RobotHardware& hardware_;
  ApplicationLoopConfig config_;
  AppState state_ = AppState::kUnconfigured;
  std::uint32_t latched_ = kAppFaultNone;
  std::uint32_t consecutive_overruns_ = 0;
  hal::JointStateMsg joint_state_{};
  hal::ObstacleMsg obstacle_{};
  hal::TorqueCommandMsg command_{};
  control::StepReport report_{};
};

// The AppFault flags of one HAL call: `call_flag` (which call) plus the cause flag of a
// failure, kNoData -> `no_data_flag`, kOk -> none.
[[nodiscard]] std::uint32_t halStatusFaults(hal::HalStatus status, std::uint32_t call_flag,
                                            std::uint32_t no_data_flag);

// True when every torque is finite and |tau_i| <= tau_max_i (libfranka's checkFinite).
[[nodiscard]] bool commandWithinLimits(const hal::TorqueCommandMsg& command,
                                       const Vec7<double>& tau_max_Nm);

}  // namespace lwr::app
