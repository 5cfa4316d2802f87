// The application loop: lifecycle and the read -> step -> write tick (application_loop.hpp).
#include "lwr/app/application_loop.hpp"

#include <cstdint>

namespace lwr::app {

ApplicationLoop::ApplicationLoop(control::Controller& controller, hal::RobotHardware& hardware,
                                 const ApplicationLoopConfig& config)
    : controller_(controller), hardware_(hardware), config_(config) {}

AppStatus ApplicationLoop::configure(const control::ControllerConfig& cfg,
                                     const control::TrajectoryParams& traj) {
  if (state_ != AppState::kUnconfigured && state_ != AppState::kInactive) {
    return AppStatus::kWrongState;
  }
  if (!ok(controller_.configure(cfg, traj))) {
    state_ = AppState::kUnconfigured;
    return AppStatus::kControllerRejected;
  }
  if (hardware_.state() == hal::LifecycleState::kUnconfigured &&
      hardware_.configure() != hal::HalStatus::kOk) {
    state_ = AppState::kUnconfigured;
    return AppStatus::kHardwareRefused;
  }
  state_ = AppState::kInactive;
  consecutive_overruns_ = 0;
  return AppStatus::kOk;
}

AppStatus ApplicationLoop::activate() {
  if (state_ == AppState::kSafeStopped || (latched_ & kAppSafeStopMask) != 0u) {
    return AppStatus::kSafeStopLatched;
  }
  if (state_ != AppState::kInactive) return AppStatus::kWrongState;
  if (hardware_.activate() != hal::HalStatus::kOk) return AppStatus::kHardwareRefused;
  state_ = AppState::kActive;
  consecutive_overruns_ = 0;
  return AppStatus::kOk;
}

AppStatus ApplicationLoop::deactivate() {
  if (state_ != AppState::kActive && state_ != AppState::kSafeStopped) {
    return AppStatus::kWrongState;
  }
  const bool safe_stopped = state_ == AppState::kSafeStopped;
  // After a safe stop the backend is already inactive: nothing more to ask of it.
  if (!safe_stopped && hardware_.deactivate() != hal::HalStatus::kOk) {
    return AppStatus::kHardwareRefused;
  }
  state_ = safe_stopped ? AppState::kSafeStopped : AppState::kInactive;
  return AppStatus::kOk;
}

void ApplicationLoop::clearFaults() {
  latched_ = kAppFaultNone;
  consecutive_overruns_ = 0;
  if (state_ == AppState::kSafeStopped) state_ = AppState::kInactive;
}

TickResult ApplicationLoop::tick(const TickTiming& timing) {
  if (state_ != AppState::kActive) return finish(kAppNotActive, false, false);
  std::uint32_t faults = countOverrun(timing.missed_deadlines);
  if ((faults & kAppRepeatedOverruns) != 0u) return finish(faults | safeStop(), false, false);

  faults |= readInputs();
  controller_.step(joint_state_, obstacle_, timing.now_s, command_, report_);
  if (!commandWithinLimits(command_, controller_.config().limits.tau_max_Nm)) {
    return finish(faults | kAppCommandInvalid | safeStop(), true, false);
  }
  const hal::HalStatus written = hardware_.writeTorque(command_);
  faults |= halStatusFaults(written, kAppWriteFailed, kAppWriteFailed);
  return finish(faults, true, written == hal::HalStatus::kOk);
}

std::uint32_t ApplicationLoop::countOverrun(std::uint32_t missed_deadlines) {
  if (missed_deadlines == 0u) {
    consecutive_overruns_ = 0;
    return kAppFaultNone;
  }
  if (consecutive_overruns_ < UINT32_MAX) ++consecutive_overruns_;
  const bool repeated = config_.overrun_safe_stop_count != 0u &&
                        consecutive_overruns_ >= config_.overrun_safe_stop_count;
  return kAppDeadlineOverrun | (repeated ? kAppRepeatedOverruns : kAppFaultNone);
}

std::uint32_t ApplicationLoop::readInputs() {
  // A failed or empty read is handed to step() as "no sample" (valid = false): the
  // controller's own staleness and hold-last-valid rules then apply (docs/controller.md).
  const hal::HalStatus js = hardware_.readJointState(joint_state_);
  if (js != hal::HalStatus::kOk) joint_state_.valid = false;
  const hal::HalStatus ob = hardware_.readObstacle(obstacle_);
  if (ob != hal::HalStatus::kOk) obstacle_.valid = false;
  return halStatusFaults(js, kAppJointReadFailed, kAppJointNoData) |
         halStatusFaults(ob, kAppObstacleReadFailed, kAppObstacleNoData);
}

std::uint32_t ApplicationLoop::safeStop() {
  state_ = AppState::kSafeStopped;
  return hardware_.deactivate() == hal::HalStatus::kOk ? kAppFaultNone : kAppSafeStopFailed;
}

TickResult ApplicationLoop::finish(std::uint32_t faults, bool stepped, bool written) {
  latched_ |= faults & ~kAppNoticeMask;
  TickResult result;
  result.faults = faults;
  result.latched = latched_;
  result.stepped = stepped;
  result.written = written;
  return result;
}

}  // namespace lwr::app
