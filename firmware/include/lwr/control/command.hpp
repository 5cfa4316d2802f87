// A command as a value: the torque, the mode it was chosen in and the fault flags of the
// tick, and the post-processing the controller applies to it in a fixed order, after the
// command was selected (libfranka's checkFinite -> limits -> limitRate): free functions,
// each returning whether it changed the torque.
#pragma once

#include <cstdint>

#include "lwr/common/types.hpp"
#include "lwr/control/fault_flags.hpp"

namespace lwr::control {

struct Command {
  Vec7<double> tau_Nm = Vec7<double>::Zero();
  Mode mode = Mode::kNotConfigured;
  std::uint32_t faults = 0;  // FaultFlag bits
};

// A non-finite torque is replaced by `fallback` (itself zeroed if not finite).
bool replaceNonFiniteTorque(Vec7<double>& tau_Nm, const Vec7<double>& fallback_Nm);

// Each joint into [-tau_max, tau_max]; true if a joint moved by more than 1e-6 N m.
bool clampTorque(Vec7<double>& tau_Nm, const Vec7<double>& tau_max_Nm);

// Each joint within max_step_Nm of last_tau; true if a joint moved by more than 1e-9 N m.
bool limitTorqueRate(Vec7<double>& tau_Nm, const Vec7<double>& last_tau_Nm, double max_step_Nm);

}  // namespace lwr::control
