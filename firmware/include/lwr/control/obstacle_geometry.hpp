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
// Collision Detection 5.1.9). Box: the signed distance to the box is convex along the
// robot's segment and its minimum is found exactly, in a fixed number of steps
// (closestOnSegmentToBox): outside the box as the root of the derivative of the squared
// distance (piecewise linear in t, at most 6 breakpoints), inside it among the crossings of
// the 6 face distances (a one-dimensional linear programme).
// Degenerate case: when the two cores coincide (distance < 1e-9 m) n is undefined; the
// caller's fallback direction (e.g. last tick's n) is used and `degenerate` is set.
#pragma once

#include <cmath>

#include "lwr/common/status.hpp"
#include "lwr/common/types.hpp"
#include "lwr/hal/messages.hpp"
#include "lwr/math/finite.hpp"

namespace lwr::control {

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

namespace detail {

// Half the derivative of the squared distance from a + t u to the box, with r0 = a - centre:
// sum_i u_i (x_i - clamp(x_i, -h_i, h_i)), x_i = r0_i + t u_i. Each term is non-decreasing in
// t (the squared distance to a convex set is convex and C1), the sum piecewise linear.
inline double boxDistanceSlope(const Vec3<double>& r0, const Vec3<double>& u,
                               const Vec3<double>& half, double t) {
  double slope = 0.0;
  for (int i = 0; i < 3; ++i) {
    const double x = r0(i) + t * u(i);
    const double inside = x < -half(i) ? -half(i) : (x > half(i) ? half(i) : x);
    slope += u(i) * (x - inside);
  }
  return slope;
}

// The t in [0, 1] where the squared distance from a + t u to the box is smallest: 0 or 1 if
// the slope does not change sign, else the root of the slope, linear between the sorted
// breakpoints where a coordinate crosses a face plane (x_i = +-h_i). On a plateau (the
// segment touching the box, or parallel to a face) the first t of it.
inline double outsideMinimum(const Vec3<double>& r0, const Vec3<double>& u,
                             const Vec3<double>& half) {
  double slope_lo = boxDistanceSlope(r0, u, half, 0.0);
  if (!(slope_lo < 0.0)) return 0.0;
  if (!(boxDistanceSlope(r0, u, half, 1.0) > 0.0)) return 1.0;
  double breaks[7];
  int n = 0;
  for (int i = 0; i < 3; ++i) {
    if (u(i) == 0.0) continue;
    for (const double face : {-half(i), half(i)}) {
      const double t = (face - r0(i)) / u(i);
      if (!(t > 0.0 && t < 1.0)) continue;
      int k = n++;  // insertion: breaks[0..n) ascending
      for (; k > 0 && breaks[k - 1] > t; --k) breaks[k] = breaks[k - 1];
      breaks[k] = t;
    }
  }
  breaks[n++] = 1.0;
  double t_lo = 0.0;
  for (int k = 0; k < n; ++k) {
    const double slope_hi = boxDistanceSlope(r0, u, half, breaks[k]);
    if (slope_hi >= 0.0) return t_lo + (breaks[k] - t_lo) * (-slope_lo / (slope_hi - slope_lo));
    t_lo = breaks[k];
    slope_lo = slope_hi;
  }
  return 1.0;  // not reached: the slope at 1 is > 0
}

}  // namespace detail

// The point a + t (b - a) of the segment where the signed distance to the axis-aligned box
// (centre, half extents) is smallest, t in [0, 1]. Outside the box the minimiser of the
// squared distance (detail::outsideMinimum) is exact. If the segment reaches the box, the
// signed distance is max over the 6 faces of s x_i(t) - h_i inside it, linear in t: its
// minimum over [0, 1] is at 0, 1 or a crossing of two of those lines (15 pairs), so the
// smallest value among them and the outside minimiser is the minimum (ties: the first in
// that order). A fixed number of steps; 1 to 22 evaluations of the signed distance.
inline double closestOnSegmentToBox(const Vec3<double>& a, const Vec3<double>& b,
                                    const Vec3<double>& center, const Vec3<double>& half) {
  const Vec3<double> u = b - a, r0 = a - center;
  const double t_out = detail::outsideMinimum(r0, u, half);
  const double d_out = boxSignedDistanceValue(center, half, Vec3<double>(a + t_out * u));
  // Clearly outside: exact. Within rounding of the surface (an entry point of a segment
  // through the box can evaluate to +1e-17) the segment may reach inside: the scan decides.
  if (d_out > kDegenerateDistance_m) return t_out;
  double best_t = t_out, best_d = d_out;
  const auto consider = [&](double t) {
    if (!(t >= 0.0 && t <= 1.0)) return;
    const double d = boxSignedDistanceValue(center, half, Vec3<double>(a + t * u));
    if (d < best_d) {
      best_d = d;
      best_t = t;
    }
  };
  consider(0.0);
  consider(1.0);
  // Face line (i, s): s (r0_i + t u_i) - h_i. Two lines cross where their slopes differ.
  for (int l = 0; l < 6; ++l) {
    const int i = l / 2;
    const double si = (l % 2 == 0) ? 1.0 : -1.0;
    for (int m = l + 1; m < 6; ++m) {
      const int j = m / 2;
      const double sj = (m % 2 == 0) ? 1.0 : -1.0;
      const double dslope = si * u(i) - sj * u(j);
      if (dslope == 0.0) continue;
      consider(((sj * r0(j) - half(j)) - (si * r0(i) - half(i))) / dslope);
    }
  }
  return best_t;
}

// The end-effector capsule (in base frame) against one obstacle.
[[nodiscard]] inline Status closestPoints(const CapsuleGeom& robot, const ObstacleGeom& obs,
                                          const Vec3<double>& n_fallback, ClosestPoints& out) {
  if (!lwr::allFinite(robot.a) || !lwr::allFinite(robot.b) || !std::isfinite(robot.radius_m) ||
      !lwr::allFinite(obs.p0) || !lwr::allFinite(obs.p1) || !lwr::allFinite(obs.half_extents_m) ||
      !std::isfinite(obs.radius_m))
    return Status::kNonFiniteInput;
  if (robot.radius_m < 0.0 || obs.radius_m < 0.0 || (obs.half_extents_m.array() < 0.0).any())
    return Status::kOutOfRange;
  out.degenerate = false;
  Vec3<double> fb = n_fallback;
  if (!lwr::allFinite(fb) || !(fb.norm() > 0.5)) fb = Vec3<double>::UnitX();
  fb.normalize();

  if (obs.shape == hal::ObstacleShape::kBox) {
    const Vec3<double> ab = robot.b - robot.a;
    const double t = closestOnSegmentToBox(robot.a, robot.b, obs.p0, obs.half_extents_m);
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
