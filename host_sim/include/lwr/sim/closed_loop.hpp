// The closed-loop simulation driver: the firmware controller and the ODE plant stepped
// together in lock-step at the control rate (docs/scenarios.md). Per tick k (t = k dt):
//   read joint state, read obstacle -> controller step -> write torque   (the application loop)
//   observers: beforeAdvance (plant still at the state of the start of the tick)
//   plant advanced one control period with the written torque held
//   observers: afterAdvance  (plant at the state of the end of the tick, contacts of the step)
// Everything a run measures or writes (the runner's log.csv / summary.json / replay trace,
// the fault campaign's plant meter) is an observer; the driver itself records nothing.
#pragma once

#include <cstdint>
#include <vector>

#include "lwr/control/controller.hpp"
#include "lwr/hal/interfaces.hpp"
#include "lwr/sim/sim_hardware.hpp"

namespace lwr::sim {

// HAL calls of a tick that did not succeed (bit flags of TickView::hal_faults). A read that
// fails hands the controller an invalid message (valid = false), so the controller's own
// fault logic (kJointStateInvalid, kObstacleStale, ...) decides the safe reaction; a write
// that fails leaves the drive holding its previous command. kNoData from the obstacle sensor
// ("nothing new this tick") is not a fault.
enum HalFault : std::uint32_t {
  kHalFaultNone = 0u,
  kHalFaultJointRead = 1u << 0,
  kHalFaultObstacleRead = 1u << 1,
  kHalFaultTorqueWrite = 1u << 2,
};

// What observers see of one tick. References stay valid for the duration of the call only.
struct TickView {
  long k = 0;
  double t_s = 0.0;
  const hal::JointStateMsg& joint_state;  // as read by the controller
  const hal::ObstacleMsg& obstacle;       // as read by the controller
  const hal::TorqueCommandMsg& command;   // the last command written (held when !stepped)
  const control::StepReport& report;      // this tick's (the previous one when !stepped)
  bool stepped = true;                    // false: the controller step was skipped this tick
  std::uint32_t hal_faults = kHalFaultNone;
};

class TickObserver {
 public:
  virtual void beforeAdvance(const TickView& /*tick*/) {}
  virtual void afterAdvance(const TickView& /*tick*/) {}

 protected:
  ~TickObserver() = default;
};

// Decides per tick whether the controller step runs (a missed deadline: the drive holds the
// last command). The fault campaign's tick-fault injector; nullptr in the driver: always run.
class StepGate {
 public:
  virtual bool skipControllerStep(double t_s) = 0;

 protected:
  ~StepGate() = default;
};

// The parts of one closed loop. `hardware` is what the controller reads and writes: the
// plant backend itself or a decorator around it (fault injection); `plant` is advanced.
struct ClosedLoopParts {
  hal::RobotHardware& hardware;
  SimRobotHardware& plant;
  control::Controller& controller;
  StepGate* gate = nullptr;
};

struct ClosedLoopResult {
  long ticks = 0;
  long skipped_ticks = 0;                    // controller steps skipped by the gate
  long hal_fault_ticks = 0;                  // ticks with hal_faults != 0
  std::uint32_t hal_faults = kHalFaultNone;  // OR over the run
};

// Runs n_ticks ticks of dt_s from the plant's current state; observers are called in order.
// The hardware must be active (activateHardware()).
ClosedLoopResult runClosedLoop(const ClosedLoopParts& parts, long n_ticks, double dt_s,
                               const std::vector<TickObserver*>& observers);

// configure() + activate() of the hardware; false if either does not return kOk.
bool activateHardware(hal::RobotHardware& hardware);

}  // namespace lwr::sim
