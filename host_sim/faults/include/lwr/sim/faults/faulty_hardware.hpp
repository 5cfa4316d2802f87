// A RobotHardware decorator that injects sensor, actuator and plant-friction faults
// between any backend (the ODE simulator's) and the firmware (docs/reliability.md §1).
//
//   FaultyRobotHardware faulty(inner_backend, config, tau_max, dt, seed);
//   ... the application loop uses `faulty` exactly as it would use the backend ...
//   if (faulty.skipStep(t)) { /* do not run the controller this tick: drive holds */ }
//
// readJointState: reads the backend, remembers the TRUE joint velocity (for friction),
// then applies the joint-sensor faults. readObstacle: the obstacle-sensor faults at the
// time of the last joint sample. writeTorque: actuator faults (delay, lag, saturation),
// then adds the plant's joint friction evaluated at the true joint velocity.
#pragma once

#include <cstdint>

#include "lwr/hal/interfaces.hpp"
#include "lwr/sim/faults/fault_injection.hpp"
#include "lwr/sim/faults/plant_faults.hpp"

namespace lwr::sim::faults {

struct FaultConfig {
  ObstacleSensorFaults obstacle;
  JointSensorFaults joint;
  ActuatorFaults actuator;
  TickFaults ticks;
  PlantModelError plant;  // friction used here; masses/payload via applyPlantModelError()
  bool has_human = false;
  HumanApproach human;
  std::uint64_t seed = 1;
};

class FaultyRobotHardware final : public hal::RobotHardware {
 public:
  FaultyRobotHardware(hal::RobotHardware& inner, const FaultConfig& cfg,
                      const Vec7<double>& tau_max_Nm, double dt_s)
      : inner_(inner),
        cfg_(cfg),
        obstacle_(cfg.obstacle, dt_s, cfg.seed * 4u + 1u),
        joint_(cfg.joint, dt_s, cfg.seed * 4u + 2u),
        actuator_(cfg.actuator, tau_max_Nm, dt_s, cfg.seed * 4u + 4u),
        ticks_(cfg.ticks, dt_s, cfg.seed * 4u + 3u),
        dt_s_(dt_s) {}
  ~FaultyRobotHardware() = default;

  [[nodiscard]] hal::HalStatus configure() override { return inner_.configure(); }
  [[nodiscard]] hal::HalStatus activate() override { return inner_.activate(); }
  [[nodiscard]] hal::HalStatus deactivate() override { return inner_.deactivate(); }
  [[nodiscard]] hal::LifecycleState state() const override { return inner_.state(); }

  [[nodiscard]] hal::HalStatus readJointState(hal::JointStateMsg& out) override {
    hal::JointStateMsg truth;
    const hal::HalStatus s = inner_.readJointState(truth);
    if (s != hal::HalStatus::kOk) {
      out = truth;
      return s;
    }
    true_qd_ = truth.qd_rad_s;
    t_s_ = truth.stamp_s;
    out = joint_.apply(truth);
    return s;
  }

  [[nodiscard]] hal::HalStatus readObstacle(hal::ObstacleMsg& out) override {
    hal::ObstacleMsg truth;
    const hal::HalStatus s = inner_.readObstacle(truth);
    if (s != hal::HalStatus::kOk && s != hal::HalStatus::kNoData) {
      out = truth;
      return s;
    }
    out = obstacle_.apply(truth, t_s_);
    return s;
  }

  [[nodiscard]] hal::HalStatus writeTorque(const hal::TorqueCommandMsg& cmd) override {
    hal::TorqueCommandMsg applied = cmd;
    applied.tau_Nm = actuator_.apply(cmd.tau_Nm) + frictionTorque(cfg_.plant, true_qd_, dt_s_);
    return inner_.writeTorque(applied);
  }

  bool skipStep(double t_s) { return ticks_.skip(t_s); }

  const ObstacleSensorInjector& obstacleInjector() const { return obstacle_; }
  const TickInjector& tickInjector() const { return ticks_; }

 private:
  hal::RobotHardware& inner_;
  FaultConfig cfg_;
  ObstacleSensorInjector obstacle_;
  JointSensorInjector joint_;
  ActuatorInjector actuator_;
  TickInjector ticks_;
  Vec7<double> true_qd_ = Vec7<double>::Zero();
  double t_s_ = 0.0;
  double dt_s_;
};

}  // namespace lwr::sim::faults
