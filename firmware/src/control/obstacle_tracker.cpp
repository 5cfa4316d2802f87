// The obstacle tracker (obstacle_tracker.hpp).
#include "lwr/control/obstacle_tracker.hpp"

#include <cmath>

#include "lwr/common/status.hpp"
#include "lwr/control/fault_flags.hpp"
#include "lwr/math/finite.hpp"

namespace lwr::control {

namespace {

constexpr double kMaxCoord_m = 100.0;  // anything farther is not a measurement

bool lengthPlausible(double x_m) { return std::isfinite(x_m) && x_m >= 0.0 && x_m < kMaxCoord_m; }

bool shapePlausible(const hal::ObstacleMsg& o) {
  switch (o.shape) {
    case hal::ObstacleShape::kSphere:
      return lengthPlausible(o.radius_m);
    case hal::ObstacleShape::kCapsule:
      return lengthPlausible(o.radius_m) && lwr::allFinite(o.segment_end_m) &&
             o.segment_end_m.cwiseAbs().maxCoeff() < kMaxCoord_m;
    case hal::ObstacleShape::kBox:
      return lwr::allFinite(o.half_extents_m) && (o.half_extents_m.array() >= 0.0).all() &&
             o.half_extents_m.maxCoeff() < kMaxCoord_m;
  }
  return false;
}

}  // namespace

bool obstacleContentPlausible(const hal::ObstacleMsg& o, double max_speed_m_s) {
  if (!std::isfinite(o.stamp_s) || !lwr::allFinite(o.position_m)) return false;
  if (o.has_velocity && !lwr::allFinite(o.velocity_m_s)) return false;
  if (!(o.position_m.cwiseAbs().maxCoeff() < kMaxCoord_m)) return false;
  if (o.has_velocity && !(o.velocity_m_s.norm() <= max_speed_m_s)) return false;
  return shapePlausible(o);
}

void ObstacleTracker::configure(const ObstacleTrackerParams& params) {
  params_ = params;
  reset();
}

void ObstacleTracker::reset() {
  known_ = false;
  last_stamp_s_ = 0.0;
  stamp_s_ = 0.0;
  fresh_at_s_ = 0.0;
  geometry_ = ObstacleGeom{};
  velocity_m_s_.setZero();
  resetObstacleFilter(filter_);
  freeze_ = ObstacleFreezeState{};
}

ObstacleReading ObstacleTracker::read(const hal::ObstacleMsg& msg, double now_s) {
  ObstacleReading r;
  if (!msg.valid) return r;
  if (!obstacleContentPlausible(msg, params_.max_plausible_speed_m_s)) {
    r.faults = kObstacleInvalid;
    return r;
  }
  if (known_ && !(msg.stamp_s > last_stamp_s_)) return r;
  switch (repeatCheck(msg, now_s)) {
    case Repeat::kNo:
      break;
    case Repeat::kRepeated:
      last_stamp_s_ = msg.stamp_s;
      return r;  // no new position: stale from the last change
    case Repeat::kFrozen:
      last_stamp_s_ = msg.stamp_s;
      r.faults = kObstacleFrozen;
      return r;
  }
  take(msg, now_s);
  r.fresh = true;
  return r;
}

// The frozen-obstacle rule (frozen_sensor.hpp). A message that reports a speed of at least
// min_speed_m_s but repeats the position of the message at which it last changed (within
// tolerance_m) carries no new position: it is not taken, and the data in use is that
// message's (stamp, arrival time), so the age -- the worst-case shrink of d, then the
// timeout -- counts from the last change from the first repeat on. Repeated for detect_s of
// stamps: frozen (kObstacleFrozen). A message that moves (or reports no / a low speed)
// restarts the rule and is taken.
ObstacleTracker::Repeat ObstacleTracker::repeatCheck(const hal::ObstacleMsg& msg, double now_s) {
  const ObstacleFreezeParams& p = params_.freeze;
  if (!p.enabled) return Repeat::kNo;
  ObstacleFreezeState& s = freeze_;
  const bool moving = msg.has_velocity && msg.velocity_m_s.norm() >= p.min_speed_m_s;
  const bool still =
      s.have_ref && (msg.position_m - s.ref_position_m).cwiseAbs().maxCoeff() <= p.tolerance_m;
  if (!(moving && still && known_)) {
    s.have_ref = true;
    s.frozen = false;
    s.ref_stamp_s = msg.stamp_s;
    s.ref_at_s = now_s;
    s.ref_position_m = msg.position_m;
    return Repeat::kNo;
  }
  stamp_s_ = s.ref_stamp_s;
  fresh_at_s_ = s.ref_at_s;
  s.frozen = s.frozen || msg.stamp_s - s.ref_stamp_s >= p.detect_s;
  return s.frozen ? Repeat::kFrozen : Repeat::kRepeated;
}

void ObstacleTracker::take(const hal::ObstacleMsg& msg, double now_s) {
  const bool capsule = msg.shape == hal::ObstacleShape::kCapsule;
  const bool box = msg.shape == hal::ObstacleShape::kBox;
  known_ = true;
  last_stamp_s_ = msg.stamp_s;
  stamp_s_ = msg.stamp_s;
  fresh_at_s_ = now_s;
  geometry_.shape = msg.shape;
  geometry_.p0 = msg.position_m;
  geometry_.p1 = capsule ? msg.segment_end_m : msg.position_m;
  geometry_.radius_m = box ? 0.0 : msg.radius_m;
  geometry_.half_extents_m = box ? msg.half_extents_m : Vec3<double>::Zero();
  velocity_m_s_ = msg.has_velocity ? msg.velocity_m_s : Vec3<double>::Zero();
  if (!params_.filter_on) return;
  // Filtered geometry: C and n then follow the smoothed position instead of jumping with
  // the sensor noise every tick; the controller's distance margin covers the filtered
  // noise and the lag. Reinitialised after a gap longer than reinit_after_s.
  if (!ok(updateObstacleFilter(params_.filter, filter_, msg))) {
    // Cannot happen for plausible content with an advancing stamp; if it does, restart
    // from this measurement (full sigma, no lag).
    resetObstacleFilter(filter_);
    (void)updateObstacleFilter(params_.filter, filter_, msg);
  }
  geometry_.p0 = filter_.p0_m;
  geometry_.p1 = filter_.p1_m;
}

}  // namespace lwr::control
