// The closed-loop simulation driver: the firmware's application loop (lwr/app/
// application_loop.hpp: read joint state and obstacle once -> Controller::step -> command
// check -> writeTorque, every HalStatus turned into named AppFault flags) and the ODE plant
// stepped together in lock-step at the control rate (docs/scenarios.md). Per tick k
// (t = k dt):
//   the application loop's tick (or, when the gate skips the step, the tick's inputs read
//   and dropped: the drive holds the last command, the sensors keep sampling)
//   observers: beforeAdvance (plant still at the state of the start of the tick)
//   plant advanced one control period with the written torque held
//   observers: afterAdvance  (plant at the state of the end of the tick, contacts of the step)
// Everything a run measures or writes (the runner's log.csv / summary.json / replay trace,
// the fault campaign's plant meter) is an observer; the driver itself records nothing.
#pragma once

#include <csignal>
#include <cstdint>
#include <string>
#include <vector>

#include "lwr/app/application_loop.hpp"
#include "lwr/control/controller.hpp"
#include "lwr/hal/interfaces.hpp"
#include "lwr/sim/sim_hardware.hpp"

namespace lwr::sim {

// What observers see of one tick. References stay valid for the duration of the call only.
struct TickView {
  long k = 0;
  double t_s = 0.0;
  const hal::JointStateMsg& joint_state;  // as handed to the controller (last stepped tick)
  const hal::ObstacleMsg& obstacle;       // as handed to the controller (last stepped tick)
  const hal::TorqueCommandMsg& command;   // the last command computed (held when !stepped)
  const control::StepReport& report;      // this tick's (the previous one when !stepped)
  bool stepped = true;                    // false: the controller step did not run this tick
  std::uint32_t app_faults = app::kAppFaultNone;  // app::AppFault bits (notices included)
};

class TickObserver {
 public:
  virtual void beforeAdvance(const TickView& /*tick*/) {}
  virtual void afterAdvance(const TickView& /*tick*/) {}

 protected:
  ~TickObserver() = default;
};

// Decides per tick whether the controller step runs (a missed deadline: the drive holds the
// last command). The fault campaign's tick-fault injector; none: always run.
class StepGate {
 public:
  virtual bool skipControllerStep(double t_s) = 0;

 protected:
  ~StepGate() = default;
};

struct ClosedLoopResult {
  long ticks = 0;
  long skipped_ticks = 0;                     // controller steps skipped by the gate
  long fault_ticks = 0;                       // ticks with an AppFault other than a notice
  std::uint32_t faults = app::kAppFaultNone;  // OR of those AppFaults over the run
  app::AppState final_state = app::AppState::kUnconfigured;
};

class ClosedLoop {
 public:
  // `hardware` is what the firmware reads and writes: the plant backend itself or a
  // decorator around it (fault injection); `plant` is advanced. All are the caller's.
  ClosedLoop(control::Controller& controller, hal::RobotHardware& hardware, SimRobotHardware& plant,
             StepGate* gate = nullptr);

  // The application loop's configure (controller + backend) and activate: kOk or why not.
  [[nodiscard]] app::AppStatus start(const control::ControllerConfig& cfg,
                                     const control::TrajectoryParams& traj);

  // n_ticks ticks of dt_s from the plant's current state; observers are called in order.
  // Fewer if *stop_request becomes non-zero (checked before each tick; ClosedLoopResult::
  // ticks says how many ran).
  ClosedLoopResult run(long n_ticks, double dt_s, const std::vector<TickObserver*>& observers,
                       const volatile std::sig_atomic_t* stop_request = nullptr);

  const app::ApplicationLoop& application() const { return app_; }

 private:
  std::uint32_t dropInputs();

  app::ApplicationLoop app_;
  hal::RobotHardware& hardware_;
  SimRobotHardware& plant_;
  StepGate* gate_;
  hal::JointStateMsg dropped_joint_state_{};
  hal::ObstacleMsg dropped_obstacle_{};
};

// Names of the AppFault bits set in `faults`, comma-separated (for messages).
std::string appFaultNames(std::uint32_t faults);

}  // namespace lwr::sim
