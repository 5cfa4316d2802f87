// The lifecycle part of a test HAL backend (ros2_control-style configure/activate/
// deactivate, hal/include/lwr/hal/interfaces.hpp): unconfigured -> inactive -> active and
// back, every transition accepted. The test backends of tests/targets (a loopback on the
// Cortex-M7 image, a trace player on the Linux loop) derive from it and add only their
// read/write behaviour. Header-only, no heap, no I/O: it is linked into the bare-metal image.
#pragma once

#include "lwr/hal/interfaces.hpp"

namespace lwr::targets {

class FakeLifecycleHardware : public hal::RobotHardware {
 public:
  hal::HalStatus configure() override {
    state_ = hal::LifecycleState::kInactive;
    return hal::HalStatus::kOk;
  }
  hal::HalStatus activate() override {
    state_ = hal::LifecycleState::kActive;
    return hal::HalStatus::kOk;
  }
  hal::HalStatus deactivate() override {
    state_ = hal::LifecycleState::kInactive;
    return hal::HalStatus::kOk;
  }
  hal::LifecycleState state() const override { return state_; }

 protected:
  // Like hal::RobotHardware: never deleted through the base (no heap on the bare-metal image).
  ~FakeLifecycleHardware() = default;
  bool active() const { return state_ == hal::LifecycleState::kActive; }

 private:
  hal::LifecycleState state_ = hal::LifecycleState::kUnconfigured;
};

}  // namespace lwr::targets
