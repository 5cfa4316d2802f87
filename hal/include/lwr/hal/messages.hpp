// Typed messages that cross the HAL boundary, once per tick (docs/architecture.md §5).
// Plain structs, fixed size, SI units. The firmware reads JointStateMsg and
// ObstacleMsg and writes TorqueCommandMsg; nothing else crosses.
#pragma once

#include <cstdint>

#include "lwr/common/types.hpp"

namespace lwr::hal {

// Measured joint state. Timestamps are the sensor's sampling time, seconds, monotonic.
struct JointStateMsg {
  double stamp_s = 0.0;
  Vec7<double> q_rad = Vec7<double>::Zero();
  Vec7<double> qd_rad_s = Vec7<double>::Zero();
  bool valid = false;  // false: the backend has no new sample this tick
};

enum class ObstacleShape : std::uint8_t { kSphere = 0, kBox = 1, kCapsule = 2 };

// The obstacle (e.g. a human) as reported by the distance sensor, in the robot base frame.
struct ObstacleMsg {
  double stamp_s = 0.0;
  bool valid = false;         // false: no measurement (dropout) this tick
  bool has_velocity = false;  // velocity_m_s is meaningful
  ObstacleShape shape = ObstacleShape::kSphere;
  Vec3<double> position_m = Vec3<double>::Zero();      // sphere/box centre, capsule segment start
  Vec3<double> velocity_m_s = Vec3<double>::Zero();    // of the whole obstacle
  double radius_m = 0.0;                               // sphere, capsule
  Vec3<double> half_extents_m = Vec3<double>::Zero();  // box (axis-aligned in base frame)
  Vec3<double> segment_end_m = Vec3<double>::Zero();   // capsule segment end
};

// The command the firmware writes every tick.
struct TorqueCommandMsg {
  double stamp_s = 0.0;
  Vec7<double> tau_Nm = Vec7<double>::Zero();
  std::uint32_t status_word = 0;  // controller mode / solver status, see control/fault_flags.hpp
  std::uint32_t fault_flags = 0;  // bit set of named faults, see control/fault_flags.hpp
};

}  // namespace lwr::hal
