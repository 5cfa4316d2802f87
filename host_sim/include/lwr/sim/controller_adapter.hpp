// Maps a scenario onto the firmware controller's configuration (the controller itself is
// firmware/include/lwr/control/controller.hpp; nothing of it is re-implemented here) and
// derives the plant's collision geometry from the same configuration, so the ODE world
// and the controller agree on the end-effector capsule.
#pragma once

#include "lwr/control/controller.hpp"
#include "lwr/sim/faults/faulty_hardware.hpp"
#include "lwr/sim/scenario.hpp"

namespace lwr::sim {

struct ControllerSetup {
  control::ControllerConfig config;
  control::TrajectoryParams trajectory;
  bool energy_constraint = false;
};

// Reads [controller] (strict: unknown keys and bad values are ParseError "file:line: ...")
// and the scenario's trajectory. Call rejectUnusedKeys(sc.doc) afterwards.
ControllerSetup buildControllerSetup(const Scenario& sc);

// Plant collision geometry: link capsules between successive joint origins (radius from
// [sim] link_radius_m, 0 = none) and the controller's end-effector capsule on link_7.
ArmGeometry armGeometryFor(const control::ControllerConfig& cfg, const UrdfChain& chain,
                           double link_radius_m);

// Loads a scenario file completely (scenario + controller keys + unknown-key check).
struct LoadedScenario {
  Scenario scenario;
  ControllerSetup setup;
  double link_radius_m = control::WholeArmParams{}.link_radius_m;  // the controller's default
  // The [faults] tables (scenario_faults.hpp): has_faults = the file has one; the run then
  // goes through the fault decorator (fault_plant.hpp).
  bool has_faults = false;
  faults::FaultConfig faults;
};
LoadedScenario loadFullScenario(const std::string& path);

// Switches a loaded scenario to a position-only joint sensor (at its position_resolution_rad,
// or the LWR4's when it has none) and the controller to qd estimated from the positions.
void usePositionOnlyJointSensor(LoadedScenario& ls);
LoadedScenario parseFullScenario(const std::string& text, const std::string& file);

}  // namespace lwr::sim
