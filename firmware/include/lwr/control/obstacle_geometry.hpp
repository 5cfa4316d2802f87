// Closest points between the end-effector geometry and the obstacle (docs/method.md §5:
// C, n, d of eq. 2, 3). The end effector is a capsule (segment a-b swept by a radius;
// a sphere when a = b) rigidly attached to link_7. Obstacles: sphere, capsule, or
// axis-aligned box (hal::ObstacleMsg).
//
// Conventions: C is the point of the robot surface closest to the obstacle, P the point
// of the obstacle surface closest to the robot, n the unit vector from C towards the
// obstacle and d the signed surface distance (d < 0: penetration, then C and P are the
// deepest points and n the direction along which the robot is inside the obstacle, so
// moving along -n reduces the penetration fastest). n = -grad(signed distance) at the
// robot's core point.
// Sphere / capsule obstacles: exact closest points between segments (Ericson, Real-Time
// Collision Detection 5.1.9). Box: signed distance to the box is convex along the
// robot's segment, so a golden-section search with a fixed iteration count
// (kBoxSearchIterations, interval shrink 0.618^48 ~ 1e-10) finds the segment point.
// Degenerate case: when the two cores coincide (distance < 1e-9 m) n is undefined; the
// caller's fallback direction (e.g. last tick's n) is used and `degenerate` is set.
#pragma once

#include <cmath>

#include "lwr/common/status.hpp"
#include "lwr/common/types.hpp"
#include "lwr/hal/messages.hpp"

namespace lwr::control {

inline constexpr int kBoxSearchIterations = 48;
inline constexpr double kDegenerateDistance_m = 1e-9;

struct CapsuleGeom {  // base frame
  Vec3<double> a = Vec3<double>::Zero(), b = Vec3<double>::Zero();
  double radius_m = 0.0;
};

struct ObstacleGeom {  // base frame
  hal::ObstacleShape shape = hal::ObstacleShape::kSphere;
  Vec3<double> p0 = Vec3<double>::Zero();  // sphere/box centre, capsule start
  Vec3<double> p1 = Vec3<double>::Zero();  // capsule end
  Vec3<double> half_extents_m = Vec3<double>::Zero();
  double radius_m = 0.0;
};

struct ClosestPoints {
  Vec3<double> c = Vec3<double>::Zero();     // robot surface point (base frame)
  Vec3<double> p = Vec3<double>::Zero();     // obstacle surface point
  Vec3<double> n = Vec3<double>::UnitX();    // unit, C -> obstacle
  Vec3<double> core = Vec3<double>::Zero();  // point on the robot's segment
  double d_m = 0.0;                          // signed surface distance
  bool degenerate = false;
};

inline double clamp01(double x) { return x < 0.0 ? 0.0 : (x > 1.0 ? 1.0 : x); }

inline Vec3<double> closestOnSegment(const Vec3<double>& a, const Vec3<double>& b,
                                     const Vec3<double>& x) {
  const Vec3<double> ab = b - a;
  const double l2 = ab.squaredNorm();
  if (!(l2 > 1e-18)) return a;
  return a + clamp01((x - a).dot(ab) / l2) * ab;
}

// Closest points s1 on [p1,q1] and s2 on [p2,q2] (Ericson 5.1.9).
inline void closestSegmentSegment(const Vec3<double>& p1, const Vec3<double>& q1,
                                  const Vec3<double>& p2, const Vec3<double>& q2, Vec3<double>& s1,
                                  Vec3<double>& s2) {
  const Vec3<double> d1 = q1 - p1, d2 = q2 - p2, r = p1 - p2;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  constexpr double eps = 1e-18;
  double s = 0.0, t = 0.0;
  if (a <= eps && e <= eps) {
    s = t = 0.0;
  } else if (a <= eps) {
    s = 0.0;
    t = clamp01(f / e);
  } else {
    const double c = d1.dot(r);
    if (e <= eps) {
      t = 0.0;
      s = clamp01(-c / a);
    } else {
      const double bb = d1.dot(d2), denom = a * e - bb * bb;
      s = denom > eps * a * e ? clamp01((bb * f - c * e) / denom) : 0.0;
      t = (bb * s + f) / e;
      if (t < 0.0) {
        t = 0.0;
        s = clamp01(-c / a);
      } else if (t > 1.0) {
        t = 1.0;
        s = clamp01((bb - c) / a);
      }
    }
  }
  s1 = p1 + s * d1;
  s2 = p2 + t * d2;
}

// Signed distance from x to an axis-aligned box, with the closest surface point and the
// outward direction (unit) at x.
inline double boxSignedDistance(const Vec3<double>& center, const Vec3<double>& half,
                                const Vec3<double>& x, Vec3<double>& surface,
                                Vec3<double>& outward) {
  const Vec3<double> rel = x - center;
  const Vec3<double> qv = rel.cwiseAbs() - half;
  if ((qv.array() > 0.0).any()) {
    surface = center + rel.cwiseMax(-half).cwiseMin(half);
    const Vec3<double> diff = x - surface;
    const double dist = diff.norm();
    outward = dist > 0.0 ? Vec3<double>(diff / dist) : Vec3<double>::UnitX();
    return dist;
  }
  int axis = 0;
  for (int i = 1; i < 3; ++i)
    if (qv(i) > qv(axis)) axis = i;
  const double sgn = rel(axis) >= 0.0 ? 1.0 : -1.0;
  surface = x;
  surface(axis) = center(axis) + sgn * half(axis);
  outward = Vec3<double>::Zero();
  outward(axis) = sgn;
  return qv(axis);  // <= 0
}

// boxSignedDistance's value alone, by the same operations (the same bits): what the search
// along the segment compares, without the surface point and the direction it does not use.
inline double boxSignedDistanceValue(const Vec3<double>& center, const Vec3<double>& half,
                                     const Vec3<double>& x) {
  const Vec3<double> rel = x - center;
  const Vec3<double> qv = rel.cwiseAbs() - half;
  if ((qv.array() > 0.0).any()) {
    const Vec3<double> surface = center + rel.cwiseMax(-half).cwiseMin(half);
    return (x - surface).norm();
  }
  return qv.maxCoeff();
}

// The end-effector capsule (in base frame) against one obstacle.
[[nodiscard]] inline Status closestPoints(const CapsuleGeom& robot, const ObstacleGeom& obs,
                                          const Vec3<double>& n_fallback, ClosestPoints& out) {
  if (!robot.a.allFinite() || !robot.b.allFinite() || !std::isfinite(robot.radius_m) ||
      !obs.p0.allFinite() || !obs.p1.allFinite() || !obs.half_extents_m.allFinite() ||
      !std::isfinite(obs.radius_m))
    return Status::kNonFiniteInput;
  if (robot.radius_m < 0.0 || obs.radius_m < 0.0 || (obs.half_extents_m.array() < 0.0).any())
    return Status::kOutOfRange;
  out.degenerate = false;
  Vec3<double> fb = n_fallback;
  if (!fb.allFinite() || !(fb.norm() > 0.5)) fb = Vec3<double>::UnitX();
  fb.normalize();

  if (obs.shape == hal::ObstacleShape::kBox) {
    const Vec3<double> ab = robot.b - robot.a;
    auto sd = [&](double t) {
      return boxSignedDistanceValue(obs.p0, obs.half_extents_m, Vec3<double>(robot.a + t * ab));
    };
    // Golden-section search for the minimum of the convex function sd(t), t in [0, 1].
    constexpr double kInvPhi = 0.6180339887498949;
    double lo = 0.0, hi = 1.0;
    double x1 = hi - kInvPhi * (hi - lo), x2 = lo + kInvPhi * (hi - lo);
    double f1 = sd(x1), f2 = sd(x2);
    for (int it = 0; it < kBoxSearchIterations; ++it) {
      if (f1 <= f2) {
        hi = x2;
        x2 = x1;
        f2 = f1;
        x1 = hi - kInvPhi * (hi - lo);
        f1 = sd(x1);
      } else {
        lo = x1;
        x1 = x2;
        f1 = f2;
        x2 = lo + kInvPhi * (hi - lo);
        f2 = sd(x2);
      }
    }
    double t = 0.5 * (lo + hi);
    if (sd(0.0) <= sd(t)) t = 0.0;  // the ends are candidates too (plateaus, ties)
    if (sd(1.0) < sd(t)) t = 1.0;
    out.core = robot.a + t * ab;
    Vec3<double> surface, outward;
    const double sdist = boxSignedDistance(obs.p0, obs.half_extents_m, out.core, surface, outward);
    out.n = -outward;
    if (sdist >= 0.0 && sdist < kDegenerateDistance_m) {
      out.degenerate = true;
      out.n = fb;
    }
    out.d_m = sdist - robot.radius_m;
    out.c = out.core + robot.radius_m * out.n;
    out.p = surface;
    return Status::kOk;
  }

  // Sphere (a point core) or capsule (a segment core).
  Vec3<double> core_obs;
  if (obs.shape == hal::ObstacleShape::kSphere) {
    out.core = closestOnSegment(robot.a, robot.b, obs.p0);
    core_obs = obs.p0;
  } else if (obs.shape == hal::ObstacleShape::kCapsule) {
    closestSegmentSegment(robot.a, robot.b, obs.p0, obs.p1, out.core, core_obs);
  } else {
    return Status::kInvalidArgument;
  }
  const Vec3<double> diff = core_obs - out.core;
  const double dist = diff.norm();
  if (dist < kDegenerateDistance_m) {
    out.degenerate = true;
    out.n = fb;
  } else {
    out.n = diff / dist;
  }
  out.d_m = dist - robot.radius_m - obs.radius_m;
  out.c = out.core + robot.radius_m * out.n;
  out.p = core_obs - obs.radius_m * out.n;
  return Status::kOk;
}

}  // namespace lwr::control
