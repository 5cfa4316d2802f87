// Post-processing of the selected command (command.hpp).
#include "lwr/control/command.hpp"

#include <cmath>

#include "lwr/math/finite.hpp"

namespace lwr::control {

bool replaceNonFiniteTorque(Vec7<double>& tau_Nm, const Vec7<double>& fallback_Nm) {
  if (lwr::allFinite(tau_Nm)) return false;
  tau_Nm = fallback_Nm;
  if (!lwr::allFinite(tau_Nm)) tau_Nm.setZero();
  return true;
}

bool clampTorque(Vec7<double>& tau_Nm, const Vec7<double>& tau_max_Nm) {
  constexpr double kReportedClamp_Nm = 1e-6;
  bool clamped = false;
  for (int i = 0; i < kDof; ++i) {
    const double t = std::fmin(std::fmax(tau_Nm(i), -tau_max_Nm(i)), tau_max_Nm(i));
    if (std::fabs(t - tau_Nm(i)) > kReportedClamp_Nm) clamped = true;
    tau_Nm(i) = t;
  }
  return clamped;
}

bool limitTorqueRate(Vec7<double>& tau_Nm, const Vec7<double>& last_tau_Nm, double max_step_Nm) {
  constexpr double kReportedClamp_Nm = 1e-9;
  bool clamped = false;
  for (int i = 0; i < kDof; ++i) {
    const double t =
        std::fmin(std::fmax(tau_Nm(i), last_tau_Nm(i) - max_step_Nm), last_tau_Nm(i) + max_step_Nm);
    if (std::fabs(t - tau_Nm(i)) > kReportedClamp_Nm) clamped = true;
    tau_Nm(i) = t;
  }
  return clamped;
}

}  // namespace lwr::control
