// HalStatus -> AppFault flags and the final command check (app_faults.hpp).
#include <cmath>
#include <cstdint>

#include "lwr/app/application_loop.hpp"

namespace lwr::app {

std::uint32_t halStatusFaults(hal::HalStatus status, std::uint32_t call_flag,
                              std::uint32_t no_data_flag) {
  switch (status) {
    case hal::HalStatus::kOk:
      return kAppFaultNone;
    case hal::HalStatus::kNoData:
      return no_data_flag;
    case hal::HalStatus::kNotActive:
      return call_flag | kAppHalNotActive;
    case hal::HalStatus::kCommunicationError:
      return call_flag | kAppHalCommunicationError;
    case hal::HalStatus::kHardwareFault:
      return call_flag | kAppHalHardwareFault;
  }
  // A value outside the enum (a corrupted status): the call failed, cause unknown.
  return call_flag | kAppHalHardwareFault;
}

bool commandWithinLimits(const hal::TorqueCommandMsg& command, const Vec7<double>& tau_max_Nm) {
  for (int i = 0; i < kDof; ++i) {
    const double tau = command.tau_Nm(i);
    // Written so that NaN fails the comparison.
    if (!std::isfinite(tau) || !(std::fabs(tau) <= tau_max_Nm(i))) return false;
  }
  return true;
}

}  // namespace lwr::app
