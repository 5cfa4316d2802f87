#include "lwr/sim/closed_loop.hpp"

#include <string>

namespace lwr::sim {

ClosedLoop::ClosedLoop(control::Controller& controller, hal::RobotHardware& hardware,
                       SimRobotHardware& plant, StepGate* gate)
    : app_(controller, hardware), hardware_(hardware), plant_(plant), gate_(gate) {}

app::AppStatus ClosedLoop::start(const control::ControllerConfig& cfg,
                                 const control::TrajectoryParams& traj) {
  const app::AppStatus configured = app_.configure(cfg, traj);
  if (configured != app::AppStatus::kOk) return configured;
  return app_.activate();
}

// A tick whose step is skipped still samples the sensors (the bus keeps streaming); the
// samples are lost, their HalStatus is reported as the application loop would.
std::uint32_t ClosedLoop::dropInputs() {
  const hal::HalStatus js = hardware_.readJointState(dropped_joint_state_);
  const hal::HalStatus ob = hardware_.readObstacle(dropped_obstacle_);
  return app::halStatusFaults(js, app::kAppJointReadFailed, app::kAppJointNoData) |
         app::halStatusFaults(ob, app::kAppObstacleReadFailed, app::kAppObstacleNoData);
}

ClosedLoopResult ClosedLoop::run(long n_ticks, double dt_s,
                                 const std::vector<TickObserver*>& observers,
                                 const volatile std::sig_atomic_t* stop_request) {
  ClosedLoopResult result;
  std::uint32_t missed_deadlines = 0;  // consecutive skipped steps before this tick
  long k = 0;
  for (; k < n_ticks; ++k) {
    if (stop_request != nullptr && *stop_request != 0) break;
    const double t = static_cast<double>(k) * dt_s;
    std::uint32_t faults = app::kAppFaultNone;
    bool stepped = false;
    if (gate_ != nullptr && gate_->skipControllerStep(t)) {
      faults = dropInputs();
      ++missed_deadlines;
      ++result.skipped_ticks;
    } else {
      const app::TickResult tick = app_.tick(app::TickTiming{t, missed_deadlines});
      faults = tick.faults;
      stepped = tick.stepped;
      missed_deadlines = 0;
    }
    if ((faults & ~app::kAppNoticeMask) != 0u) ++result.fault_ticks;
    result.faults |= faults & ~app::kAppNoticeMask;
    const TickView view{
        k, t, app_.jointState(), app_.obstacle(), app_.command(), app_.report(), stepped, faults};
    for (TickObserver* o : observers) o->beforeAdvance(view);
    plant_.advance();
    for (TickObserver* o : observers) o->afterAdvance(view);
  }
  result.ticks = k;
  result.final_state = app_.state();
  return result;
}

std::string appFaultNames(std::uint32_t faults) {
  std::string names;
  for (int i = 0; i < app::kNumAppFaults; ++i) {
    if ((faults & (1u << i)) == 0u) continue;
    if (!names.empty()) names += ",";
    names += app::appFaultBitName(i);
  }
  return names;
}

}  // namespace lwr::sim
