// The terms of eq. 2, 3 and 14 at the closest point C of one robot body to an obstacle:
// a capsule fixed to a body is placed in the base frame, its closest points to the
// obstacle give C and n (obstacle_geometry.hpp), and C, as a material point of that body,
// gives the point Jacobian J_v(C), J_C = n^T J_v (eq. 2, 3), the equivalent mass
// m_eq = 1 / (J_C M^-1 J_C^T) (eq. 2) and Jdot_v qd at C (the velocity-product
// acceleration of C in the one-step prediction, eq. 14). Written once here for the
// controller (link_7's tool capsule) and for the plant-side meters (any link).
// Needs updateModel (body poses, joint axes, Cholesky factor of M) on `data`.
#pragma once

#include "lwr/common/status.hpp"
#include "lwr/common/types.hpp"
#include "lwr/control/obstacle_geometry.hpp"
#include "lwr/math/finite.hpp"
#include "lwr/model/algorithms.hpp"
#include "lwr/model/model.hpp"

namespace lwr::control {

// A capsule rigidly attached to a body: segment a-b in the body frame, swept by a radius.
struct BodyCapsule {
  Vec3<double> a_m = Vec3<double>::Zero();
  Vec3<double> b_m = Vec3<double>::Zero();
  double radius_m = 0.0;
};

// The capsule in the base frame at the pose data.body_pose[body] (body in 0..7).
inline CapsuleGeom bodyCapsuleInBase(const Data<double>& data, int body, const BodyCapsule& cap) {
  const Pose<double>& X = data.body_pose[body];
  CapsuleGeom c;
  c.a = X.p + X.R * cap.a_m;
  c.b = X.p + X.R * cap.b_m;
  c.radius_m = cap.radius_m;
  return c;
}

// The vectors are written by contactPointTerms, not by the constructor: zeroing them first
// was a twentieth of a whole-arm pair's cost on the M7 (the pairs declare one per pair).
struct ContactPointTerms {
  Vec3<double> c_body_m;        // C in the body frame (fixed in the tick)
  Mat3x7<double> J_v;           // linear point Jacobian at C, base frame
  Row7<double> J_C;             // n^T J_v (eq. 2, 3)
  Vec3<double> jdot_qd_m_s2;    // Jdot_v qd at C (eq. 14)
  double jdot_qd_n_m_s2 = 0.0;  // n^T Jdot_v qd (eq. 14)
  double m_eq_kg = 0.0;         // eq. 2; valid only if m_eq_ok
  bool m_eq_ok = false;         // false: J_C ~ 0, C cannot move along n (m_eq unbounded)
};

// J_v, J_C, Jdot_v qd and m_eq at the base-frame point c_m on body `body` (0..7) along the
// unit normal n. Errors: those of pointJacobian / pointJdotQdot (bad body, non-finite
// point or velocity); `out` is then unspecified. m_eq failing is not an error: m_eq_ok
// says whether it is defined, the caller picks its fallback (a huge mass in the
// controller, zero in a plant meter).
// `chain`: pointBiasChain at the tick's qd (one per tick, shared by every point).
[[nodiscard]] inline Status contactPointTerms(const Model<double>& model, const Data<double>& data,
                                              const PointBiasChain<double>& chain, int body,
                                              const Vec3<double>& c_m, const Vec3<double>& n,
                                              ContactPointTerms& out) {
  if (body < 0 || body > kDof) return Status::kInvalidArgument;
  const Pose<double>& X = data.body_pose[body];
  out.c_body_m = X.R.transpose() * (c_m - X.p);
  Vec6<double> jdqd6;
  Status st = pointLinearJacobian(model, data, body, out.c_body_m, out.J_v);
  if (!ok(st)) return st;
  st = pointJdotQdot(data, chain, body, out.c_body_m, jdqd6);
  if (!ok(st)) return st;
  out.J_C = n.transpose() * out.J_v;
  out.jdot_qd_m_s2 = jdqd6.head<3>();
  out.jdot_qd_n_m_s2 = n.dot(out.jdot_qd_m_s2);
  out.m_eq_ok = ok(equivalentMass(data, out.J_C, out.m_eq_kg));
  if (!out.m_eq_ok) out.m_eq_kg = 0.0;
  return Status::kOk;
}

// The same for one point at qd (its own pointBiasChain).
[[nodiscard]] inline Status contactPointTerms(const Model<double>& model, const Data<double>& data,
                                              int body, const Vec3<double>& c_m,
                                              const Vec3<double>& n, const Vec7<double>& qd,
                                              ContactPointTerms& out) {
  if (body < 0 || body > kDof) return Status::kInvalidArgument;
  if (!lwr::allFinite(c_m)) return Status::kNonFiniteInput;
  PointBiasChain<double> chain;
  const Status st = pointBiasChain(model, data, qd, chain);
  if (!ok(st)) return st;
  return contactPointTerms(model, data, chain, body, c_m, n, out);
}

// The whole chain for one body: its capsule -> closest points to the obstacle (n_fallback
// for coincident cores, see closestPoints) -> contactPointTerms at C along n.
[[nodiscard]] inline Status bodyContactTerms(const Model<double>& model, const Data<double>& data,
                                             int body, const BodyCapsule& cap,
                                             const ObstacleGeom& obstacle,
                                             const Vec3<double>& n_fallback, const Vec7<double>& qd,
                                             ClosestPoints& cp, ContactPointTerms& out) {
  if (body < 0 || body > kDof) return Status::kInvalidArgument;
  const Status st = closestPoints(bodyCapsuleInBase(data, body, cap), obstacle, n_fallback, cp);
  if (!ok(st)) return st;
  return contactPointTerms(model, data, body, cp.c, cp.n, qd, out);
}

}  // namespace lwr::control
