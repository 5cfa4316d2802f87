// The obstacle side of the whole-arm energy terms (docs/method.md §11): up to
// kMaxObstaclePrimitives primitives, each a sphere, a capsule or an axis-aligned box
// (hal::ObstacleShape, the shapes of obstacle_geometry.hpp) in the robot base frame, with
// an optional velocity, its stamp, a valid flag and the part of the person it stands for
// (hal::BodyRegion, which selects its energy limit). A firmware type: the HAL still
// delivers one ObstacleMsg; fromObstacleMsg makes a primitive of it.
#pragma once

#include <array>

#include "lwr/common/types.hpp"
#include "lwr/control/obstacle_geometry.hpp"
#include "lwr/hal/body_region.hpp"
#include "lwr/hal/messages.hpp"
#include "lwr/math/finite.hpp"

namespace lwr::control {

inline constexpr int kMaxObstaclePrimitives = 8;

struct ObstaclePrimitive {
  hal::ObstacleShape shape = hal::ObstacleShape::kSphere;
  Vec3<double> position_m = Vec3<double>::Zero();      // sphere/box centre, capsule start
  Vec3<double> segment_end_m = Vec3<double>::Zero();   // capsule end
  double radius_m = 0.0;                               // sphere, capsule
  Vec3<double> half_extents_m = Vec3<double>::Zero();  // box (axis-aligned, base frame)
  bool has_velocity = false;                           // velocity_m_s is meaningful
  Vec3<double> velocity_m_s = Vec3<double>::Zero();    // of the whole primitive
  double stamp_s = 0.0;                                // sampling time (sensor clock)
  bool valid = false;                                  // false: not measured, skipped
  hal::BodyRegion region = hal::BodyRegion::kUnknown;
};

struct ObstacleSet {
  std::array<ObstaclePrimitive, kMaxObstaclePrimitives> primitive{};
  int count = 0;  // primitives 0..count-1 are used (valid or not); clamped to the capacity
};

// The primitive's geometry as closestPoints takes it.
[[nodiscard]] inline ObstacleGeom geometryOf(const ObstaclePrimitive& p) {
  ObstacleGeom g;
  g.shape = p.shape;
  g.p0 = p.position_m;
  g.p1 = p.shape == hal::ObstacleShape::kCapsule ? p.segment_end_m : p.position_m;
  g.half_extents_m = p.half_extents_m;
  g.radius_m = p.radius_m;
  return g;
}

// The velocity the energy terms credit: the measured one, or zero without one.
[[nodiscard]] inline Vec3<double> creditedVelocity(const ObstaclePrimitive& p) {
  return p.has_velocity && lwr::allFinite(p.velocity_m_s) ? p.velocity_m_s : Vec3<double>::Zero();
}

// The HAL's single obstacle as one primitive of the given region.
[[nodiscard]] inline ObstaclePrimitive fromObstacleMsg(const hal::ObstacleMsg& m,
                                                       hal::BodyRegion region) {
  ObstaclePrimitive p;
  p.shape = m.shape;
  p.position_m = m.position_m;
  p.segment_end_m = m.segment_end_m;
  p.radius_m = m.radius_m;
  p.half_extents_m = m.half_extents_m;
  p.has_velocity = m.has_velocity;
  p.velocity_m_s = m.velocity_m_s;
  p.stamp_s = m.stamp_s;
  p.valid = m.valid;
  p.region = region;
  return p;
}

// The number of primitives to look at: count clamped to 0..kMaxObstaclePrimitives.
[[nodiscard]] constexpr int usedPrimitives(const ObstacleSet& s) {
  return s.count < 0 ? 0 : (s.count > kMaxObstaclePrimitives ? kMaxObstaclePrimitives : s.count);
}

}  // namespace lwr::control
