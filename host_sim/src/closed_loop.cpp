#include "lwr/sim/closed_loop.hpp"

namespace lwr::sim {

namespace {

// The messages of the loop, kept across ticks: a skipped step holds the last command and
// report, as the drive does.
struct LoopMessages {
  hal::JointStateMsg joint_state;
  hal::ObstacleMsg obstacle;
  hal::TorqueCommandMsg command;
  control::StepReport report;
};

// Inputs of the tick, read once: a failed read is handed on as an invalid message.
std::uint32_t readInputs(hal::RobotHardware& hw, LoopMessages& m) {
  std::uint32_t faults = kHalFaultNone;
  if (hw.readJointState(m.joint_state) != hal::HalStatus::kOk) {
    m.joint_state.valid = false;
    faults |= kHalFaultJointRead;
  }
  const hal::HalStatus obstacle_status = hw.readObstacle(m.obstacle);
  if (obstacle_status != hal::HalStatus::kOk && obstacle_status != hal::HalStatus::kNoData) {
    m.obstacle.valid = false;
    faults |= kHalFaultObstacleRead;
  }
  return faults;
}

}  // namespace

bool activateHardware(hal::RobotHardware& hardware) {
  return hardware.configure() == hal::HalStatus::kOk && hardware.activate() == hal::HalStatus::kOk;
}

ClosedLoopResult runClosedLoop(const ClosedLoopParts& parts, long n_ticks, double dt_s,
                               const std::vector<TickObserver*>& observers) {
  ClosedLoopResult result;
  LoopMessages m;
  for (long k = 0; k < n_ticks; ++k) {
    const double t = static_cast<double>(k) * dt_s;
    std::uint32_t faults = readInputs(parts.hardware, m);
    const bool stepped = parts.gate == nullptr || !parts.gate->skipControllerStep(t);
    if (stepped) {
      parts.controller.step(m.joint_state, m.obstacle, t, m.command, m.report);
      if (parts.hardware.writeTorque(m.command) != hal::HalStatus::kOk) {
        faults |= kHalFaultTorqueWrite;
      }
    } else {
      ++result.skipped_ticks;
    }
    if (faults != kHalFaultNone) ++result.hal_fault_ticks;
    result.hal_faults |= faults;
    const TickView view{k, t, m.joint_state, m.obstacle, m.command, m.report, stepped, faults};
    for (TickObserver* o : observers) o->beforeAdvance(view);
    parts.plant.advance();
    for (TickObserver* o : observers) o->afterAdvance(view);
  }
  result.ticks = n_ticks;
  return result;
}

}  // namespace lwr::sim
