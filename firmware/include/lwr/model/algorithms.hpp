// Rigid-body algorithms on Model<S>/Data<S> (docs/api_contracts.md "Model").
//
// Formulation: every quantity is in WORLD (= base) coordinates, spatial vectors
// taken at the world origin (Featherstone, "Rigid Body Dynamics Algorithms", 2008,
// ch. 2 spatial vectors, ch. 5 RNEA, ch. 6 CRBA, written in absolute coordinates). With that
// choice:
//   - a joint motion axis is S_j = (z_j, o_j x z_j), z_j the world axis, o_j its origin;
//   - velocities and accelerations propagate without frame transforms:
//     v_j = v_{j-1} + S_j q̇_j,  a_j = a_{j-1} + S_j q̈_j + v_j x S_j q̇_j  (Ṡ_j = v_j x S_j);
//   - composite inertias are plain sums of link inertias (no frame transforms), so CRBA
//     reduces to M_ij = S_i . (I^c_j S_j) for i <= j (RBDA ch. 6);
//   - g_j = S_j . (I^c_j a_g) with a_g = (0, -gravity) (RBDA ch. 5, gravity as a base
//     acceleration), computed from the composites without a second recursion.
// The 7-DOF chain, the single-axis joints and the pure-translation origins make the
// forward kinematics two column updates of R per joint (see model.hpp).
//
// All loops are bounded by kDof at compile time. No heap, no exceptions.
// Failing inputs (non-finite, out of the sanity bounds, bad body index) return a
// Status and leave the outputs untouched (so they stay finite).
#pragma once

#include <cmath>

#include "lwr/linalg/cholesky.hpp"
#include "lwr/math/finite.hpp"
#include "lwr/math/portable_math.hpp"
#include "lwr/model/model.hpp"

namespace lwr {

// Non-deduced parameter: the Scalar is taken from Model/Data only, so Eigen expressions
// (e.g. Vec7<double>::Zero()) can be passed where a vector is expected.
template <typename T>
struct NoDeduceT {
  using type = T;
};
template <typename T>
using NoDeduce = typename NoDeduceT<T>::type;

namespace detail {

template <typename Derived>
[[nodiscard]] bool allFinite(const Eigen::MatrixBase<Derived>& x) {
  return lwr::allFinite(x);
}

// q within the model's sanity bound (finite and |q| <= q_abs_max_rad).
// Also rejects a model whose end-effector body index is out of range (kInvalidArgument).
template <typename S>
[[nodiscard]] Status checkPositions(const Model<S>& model, const Vec7<S>& q) {
  if (model.ee_body < 0 || model.ee_body > kDof) return Status::kInvalidArgument;
  if (!allFinite(q)) return Status::kNonFiniteInput;
  for (int j = 0; j < kDof; ++j) {
    if (std::abs(q(j)) > model.q_abs_max_rad) return Status::kOutOfRange;
  }
  return Status::kOk;
}

template <typename S>
[[nodiscard]] Status checkVelocities(const Model<S>& model, const Vec7<S>& qd) {
  if (!allFinite(qd)) return Status::kNonFiniteInput;
  for (int j = 0; j < kDof; ++j) {
    if (std::abs(qd(j)) > model.qd_abs_max_rad_s) return Status::kOutOfRange;
  }
  return Status::kOk;
}

// Forward kinematics: body_pose[0..7], world axes z_j, S_lin_j = o_j x z_j, ee_pose.
// R_{j+1} = R_j Rot(e_k, s q_j): only the two columns orthogonal to the axis change.
template <typename S>
void kinematicsPass(const Model<S>& model, Data<S>& data, const Vec7<S>& q) {
  data.body_pose[0].R.setIdentity();
  data.body_pose[0].p.setZero();
  for (int j = 0; j < kDof; ++j) {
    const Pose<S>& parent = data.body_pose[j];
    Pose<S>& child = data.body_pose[j + 1];
    child.p = parent.p + parent.R * model.joint_origin_m[j];
    const int k = model.axis_index[j];
    const int a = (k + 1) % 3;  // e_k x e_a = e_b: Rot(e_k, t) e_a = c e_a + s e_b
    const int b = (k + 2) % 3;
    // Portable sin/cos: the same bits on every target (lwr/math/portable_math.hpp).
    const auto rotation = math::sinCosRad(q(j));
    const S s = model.axis_sign[j] * rotation.sin;
    const S c = rotation.cos;
    child.R.col(k) = parent.R.col(k);
    child.R.col(a) = c * parent.R.col(a) + s * parent.R.col(b);
    child.R.col(b) = c * parent.R.col(b) - s * parent.R.col(a);
    data.axis_w[j] = model.axis_sign[j] * child.R.col(k);
    data.S_lin[j] = child.p.cross(data.axis_w[j]);
  }
  const Pose<S>& ee_body = data.body_pose[model.ee_body];
  data.ee_pose.R = ee_body.R;
  data.ee_pose.p = ee_body.p + ee_body.R * model.tool_offset_m;
}

// Spatial inertia of body j+1 about the world origin (needs kinematicsPass).
// I_O = R I_c R^T + m ([c]x^T [c]x) = R I_c R^T + m (c.c 1 - c c^T)  (parallel axis).
template <typename S>
void linkInertiaWorld(const Model<S>& model, const Data<S>& data, int j, SpatialInertia<S>& out) {
  const Pose<S>& X = data.body_pose[j + 1];
  const S m = model.mass_kg[j];
  const Vec3<S> c = X.p + X.R * model.com_m[j];
  const Mat3<S> RI = X.R * model.inertia_com_kgm2[j];
  out.I.noalias() = RI * X.R.transpose();
  out.I.noalias() -= (m * c) * c.transpose();
  const S cc = m * c.squaredNorm();
  out.I.diagonal().array() += cc;
  out.m = m;
  out.h = m * c;
}

// f = I (w, v): n = I_O w + h x v, f = m v - h x w  (RBDA ch. 2, spatial inertia at the origin).
template <typename S>
void inertiaTimesMotion(const SpatialInertia<S>& I, const Vec3<S>& w, const Vec3<S>& v, Vec3<S>& n,
                        Vec3<S>& f) {
  n = I.I * w + I.h.cross(v);
  f = I.m * v - I.h.cross(w);
}

// RNEA in world coordinates (RBDA ch. 5, absolute form): velocities, the
// acceleration a_j = a_{j-1} + S_j q̈_j + v_j x S_j q̇_j from a base acceleration
// (a0_w, a0_o), link forces f_j = I_j a_j + v_j x* I_j v_j, and tau_j = S_j . sum_{k>=j} f_k.
// Stores v, a (as propagated), f in data. Needs kinematicsPass.
template <typename S>
void rneaPass(const Model<S>& model, Data<S>& data, const Vec7<S>& qd, const Vec7<S>* qdd,
              const Vec3<S>& a0_o, Vec7<S>& tau) {
  Vec3<S> vw = Vec3<S>::Zero(), vo = Vec3<S>::Zero();
  Vec3<S> aw = Vec3<S>::Zero(), ao = a0_o;
  for (int j = 0; j < kDof; ++j) {
    const Vec3<S> sw = data.axis_w[j] * qd(j);
    const Vec3<S> so = data.S_lin[j] * qd(j);
    vw += sw;
    vo += so;
    // Motion cross product v x (S q̇) = (w x sw, w x so + v x sw).
    aw += vw.cross(sw);
    ao += vw.cross(so) + vo.cross(sw);
    if (qdd != nullptr) {
      aw += data.axis_w[j] * (*qdd)(j);
      ao += data.S_lin[j] * (*qdd)(j);
    }
    data.v_w[j] = vw;
    data.v_o[j] = vo;
    data.a_w[j] = aw;
    data.a_o[j] = ao;
    SpatialInertia<S> I;
    linkInertiaWorld(model, data, j, I);
    Vec3<S> hn, hf, an, af;
    inertiaTimesMotion(I, vw, vo, hn, hf);  // momentum
    inertiaTimesMotion(I, aw, ao, an, af);
    // Force cross product v x* h = (w x hn + v x hf, w x hf).
    data.f_n[j] = an + vw.cross(hn) + vo.cross(hf);
    data.f_f[j] = af + vw.cross(hf);
  }
  Vec3<S> Fn = Vec3<S>::Zero(), Ff = Vec3<S>::Zero();
  for (int j = kDof - 1; j >= 0; --j) {
    Fn += data.f_n[j];
    Ff += data.f_f[j];
    tau(j) = data.axis_w[j].dot(Fn) + data.S_lin[j].dot(Ff);
  }
}

// Composite inertias Ic[j] = sum_{k >= j} I_k (world origin, so a plain sum).
template <typename S>
void compositeInertias(const Model<S>& model, Data<S>& data) {
  for (int j = kDof - 1; j >= 0; --j) {
    linkInertiaWorld(model, data, j, data.Ic[j]);
    if (j + 1 < kDof) {
      data.Ic[j].m += data.Ic[j + 1].m;
      data.Ic[j].h += data.Ic[j + 1].h;
      data.Ic[j].I += data.Ic[j + 1].I;
    }
  }
}

// Column j of the CRBA from composite j: F_j = Ic_j S_j, M_ij = M_ji = S_i . F_j, i <= j
// (RBDA ch. 6).
template <typename S>
void massColumnFromComposite(Data<S>& data, int j) {
  Vec3<S> n, f;
  inertiaTimesMotion(data.Ic[j], data.axis_w[j], data.S_lin[j], n, f);
  for (int i = 0; i <= j; ++i) {
    const S v = data.axis_w[i].dot(n) + data.S_lin[i].dot(f);
    data.M(i, j) = v;
    data.M(j, i) = v;
  }
}

// g_j = S_j . (Ic_j a_g), a_g = (0, -gravity): n = h x (-g), f = -m g.
template <typename S>
S gravityFromComposite(const Data<S>& data, int j, const Vec3<S>& a_g) {
  const SpatialInertia<S>& I = data.Ic[j];
  return data.axis_w[j].dot(I.h.cross(a_g)) + data.S_lin[j].dot(I.m * a_g);
}

template <typename S>
void massFromComposites(Data<S>& data) {
  for (int j = 0; j < kDof; ++j) massColumnFromComposite(data, j);
}

template <typename S>
void gravityFromComposites(const Model<S>& model, Data<S>& data) {
  const Vec3<S> a_g = -model.gravity_m_s2;
  for (int j = 0; j < kDof; ++j) data.g(j) = gravityFromComposite(data, j, a_g);
}

// updateModel, forward pass: the velocity-product RNEA, C(q, q̇) q̇ with q̈ = 0 and no
// gravity (velocities, bias accelerations and link forces into data; needs
// kinematicsPass and data.I_link).
template <typename S>
void velocityProductForwardPass(Data<S>& data, const Vec7<S>& qd) {
  Vec3<S> vw = Vec3<S>::Zero(), vo = Vec3<S>::Zero();
  Vec3<S> aw = Vec3<S>::Zero(), ao = Vec3<S>::Zero();
  for (int j = 0; j < kDof; ++j) {
    const Vec3<S> sw = data.axis_w[j] * qd(j);
    const Vec3<S> so = data.S_lin[j] * qd(j);
    vw += sw;
    vo += so;
    aw += vw.cross(sw);
    ao += vw.cross(so) + vo.cross(sw);
    data.v_w[j] = vw;
    data.v_o[j] = vo;
    data.a_w[j] = aw;
    data.a_o[j] = ao;
    Vec3<S> hn, hf, an, af;
    inertiaTimesMotion(data.I_link[j], vw, vo, hn, hf);
    inertiaTimesMotion(data.I_link[j], aw, ao, an, af);
    data.f_n[j] = an + vw.cross(hn) + vo.cross(hf);
    data.f_f[j] = af + vw.cross(hf);
  }
}

// updateModel, backward sweep: composites (CRBA), C q̇ and g together; b = C q̇ + g.
template <typename S>
void compositeBackwardSweep(const Model<S>& model, Data<S>& data) {
  const Vec3<S> a_g = -model.gravity_m_s2;
  Vec3<S> Fn = Vec3<S>::Zero(), Ff = Vec3<S>::Zero();
  for (int j = kDof - 1; j >= 0; --j) {
    data.Ic[j] = data.I_link[j];
    if (j + 1 < kDof) {
      data.Ic[j].m += data.Ic[j + 1].m;
      data.Ic[j].h += data.Ic[j + 1].h;
      data.Ic[j].I += data.Ic[j + 1].I;
    }
    Fn += data.f_n[j];
    Ff += data.f_f[j];
    const S gj = gravityFromComposite(data, j, a_g);
    data.g(j) = gj;
    data.b(j) = data.axis_w[j].dot(Fn) + data.S_lin[j].dot(Ff) + gj;
    massColumnFromComposite(data, j);
  }
}

// updateModel, end-effector Jacobian and bias acceleration (spatial -> classical at the
// tool point: p̈ = a_o + ẇ x p + w x (v_o + w x p), RBDA ch. 2 spatial vs classical
// acceleration, q̈ = 0).
template <typename S>
void endEffectorTerms(const Model<S>& model, Data<S>& data) {
  const int eb = model.ee_body;
  const Vec3<S>& p = data.ee_pose.p;
  data.J_ee.setZero();
  for (int j = 0; j < eb; ++j) {
    const Vec3<S>& z = data.axis_w[j];
    data.J_ee.template block<3, 1>(0, j) = z.cross(p - data.body_pose[j + 1].p);
    data.J_ee.template block<3, 1>(3, j) = z;
  }
  if (eb > 0) {
    const Vec3<S>& w = data.v_w[eb - 1];
    const Vec3<S> vp = data.v_o[eb - 1] + w.cross(p);
    data.Jdot_qd_ee.template head<3>() = data.a_o[eb - 1] + data.a_w[eb - 1].cross(p) + w.cross(vp);
    data.Jdot_qd_ee.template tail<3>() = data.a_w[eb - 1];
  } else {
    data.Jdot_qd_ee.setZero();
  }
}

}  // namespace detail

// ---------------------------------------------------------------------------------------
// Public API
// ---------------------------------------------------------------------------------------

// data.body_pose[0..7] and data.ee_pose (plus the world joint axes used by the Jacobians).
template <typename S>
[[nodiscard]] Status forwardKinematics(const Model<S>& model, Data<S>& data,
                                       const NoDeduce<Vec7<S>>& q) {
  const Status st = detail::checkPositions(model, q);
  if (!ok(st)) return st;
  detail::kinematicsPass(model, data, q);
  return Status::kOk;
}

// Geometric Jacobian (6x7, linear rows first, base frame) of the point p_body (m, in
// body `body`'s frame, body in 0..7) on body `body`. Needs forwardKinematics.
// Column j (j < body): (z_j x (p - o_j); z_j); columns of joints not moving the body are 0.
template <typename S>
[[nodiscard]] Status pointJacobian(const Model<S>& model, const Data<S>& data, int body,
                                   const NoDeduce<Vec3<S>>& p_body, NoDeduce<Mat6x7<S>>& J) {
  (void)model;
  if (body < 0 || body > kDof) return Status::kInvalidArgument;
  if (!detail::allFinite(p_body)) return Status::kNonFiniteInput;
  const Pose<S>& X = data.body_pose[body];
  const Vec3<S> p = X.p + X.R * p_body;
  J.setZero();
  for (int j = 0; j < body; ++j) {
    const Vec3<S>& z = data.axis_w[j];
    J.template block<3, 1>(0, j) = z.cross(p - data.body_pose[j + 1].p);
    J.template block<3, 1>(3, j) = z;
  }
  return Status::kOk;
}

// The linear rows of pointJacobian alone (3x7, base frame), with the same operations: the
// whole-arm pairs and their robust mass bound need no angular rows, and not forming them
// (nor zeroing a 6x7 first) is a tenth of a pair's cost on the M7.
template <typename S>
[[nodiscard]] Status pointLinearJacobian(const Model<S>& model, const Data<S>& data, int body,
                                         const NoDeduce<Vec3<S>>& p_body,
                                         NoDeduce<Mat3x7<S>>& J_v) {
  (void)model;
  if (body < 0 || body > kDof) return Status::kInvalidArgument;
  if (!detail::allFinite(p_body)) return Status::kNonFiniteInput;
  const Pose<S>& X = data.body_pose[body];
  const Vec3<S> p = X.p + X.R * p_body;
  for (int j = 0; j < kDof; ++j) {
    if (j < body)
      J_v.col(j) = data.axis_w[j].cross(p - data.body_pose[j + 1].p);
    else
      J_v.col(j).setZero();
  }
  return Status::kOk;
}

// The classical recursion of pointJdotQdot below, carried once along the whole chain:
// for every body k (0..7) the angular velocity w_k, the angular acceleration wd_k and the
// acceleration a_k of its origin for q̈ = 0. Several points on several bodies in one tick
// (the whole-arm pairs) then cost O(1) each instead of O(k).
template <typename S>
struct PointBiasChain {
  Vec3<S> w[kNumBodies], wd[kNumBodies], a[kNumBodies];
};

// Needs forwardKinematics. Deliberately a separate, classical (non-spatial) recursion
// from the one in updateModel, so each checks the other:
//   w_{j+1} = w_j + z_j q̇_j,  ẇ_{j+1} = ẇ_j + w_j x z_j q̇_j   (ż_j = w_j x z_j),
//   a_{j+1} = a_j + ẇ_j x r_j + w_j x (w_j x r_j),  r_j = o_{j+1} - o_j (fixed in body j).
template <typename S>
[[nodiscard]] Status pointBiasChain(const Model<S>& model, const Data<S>& data,
                                    const NoDeduce<Vec7<S>>& qd, PointBiasChain<S>& out) {
  const Status st = detail::checkVelocities(model, qd);
  if (!ok(st)) return st;
  Vec3<S> w = Vec3<S>::Zero(), wd = Vec3<S>::Zero(), a = Vec3<S>::Zero();
  for (int j = 0; j <= kDof; ++j) {
    out.w[j] = w;
    out.wd[j] = wd;
    out.a[j] = a;
    if (j == kDof) break;
    const Vec3<S> r = data.body_pose[j + 1].p - data.body_pose[j].p;
    a += wd.cross(r) + w.cross(w.cross(r));
    const Vec3<S> zq = data.axis_w[j] * qd(j);
    wd += w.cross(zq);
    w += zq;
  }
  return Status::kOk;
}

// J̇ q̇ (linear first, base frame) of the point p_body on body `body` from the chain: the
// classical acceleration of that point and the angular acceleration of the body for q̈ = 0.
template <typename S>
[[nodiscard]] Status pointJdotQdot(const Data<S>& data, const PointBiasChain<S>& chain, int body,
                                   const NoDeduce<Vec3<S>>& p_body, NoDeduce<Vec6<S>>& out) {
  if (body < 0 || body > kDof) return Status::kInvalidArgument;
  if (!detail::allFinite(p_body)) return Status::kNonFiniteInput;
  const Vec3<S>& w = chain.w[body];
  const Vec3<S>& wd = chain.wd[body];
  const Vec3<S> r = data.body_pose[body].R * p_body;
  out.template head<3>() = chain.a[body] + wd.cross(r) + w.cross(w.cross(r));
  out.template tail<3>() = wd;
  return Status::kOk;
}

// J̇ q̇ of one point (pointBiasChain, then the point). Needs forwardKinematics.
template <typename S>
[[nodiscard]] Status pointJdotQdot(const Model<S>& model, const Data<S>& data, int body,
                                   const NoDeduce<Vec3<S>>& p_body, const NoDeduce<Vec7<S>>& qd,
                                   NoDeduce<Vec6<S>>& out) {
  if (body < 0 || body > kDof) return Status::kInvalidArgument;
  if (!detail::allFinite(p_body)) return Status::kNonFiniteInput;
  PointBiasChain<S> chain;
  const Status st = pointBiasChain(model, data, qd, chain);
  if (!ok(st)) return st;
  return pointJdotQdot(data, chain, body, p_body, out);
}

namespace detail {
// Checks q, then refreshes the kinematics and the composite inertias at q.
template <typename S>
[[nodiscard]] Status compositesAt(const Model<S>& model, Data<S>& data, const Vec7<S>& q) {
  const Status st = checkPositions(model, q);
  if (!ok(st)) return st;
  kinematicsPass(model, data, q);
  compositeInertias(model, data);
  return Status::kOk;
}
}  // namespace detail

// data.M by CRBA (also refreshes the kinematics).
template <typename S>
[[nodiscard]] Status computeMassMatrix(const Model<S>& model, Data<S>& data,
                                       const NoDeduce<Vec7<S>>& q) {
  const Status st = detail::compositesAt(model, data, q);
  if (ok(st)) detail::massFromComposites(data);
  return st;
}

// data.g = g(q) (also refreshes the kinematics and composites).
template <typename S>
[[nodiscard]] Status computeGravity(const Model<S>& model, Data<S>& data,
                                    const NoDeduce<Vec7<S>>& q) {
  const Status st = detail::compositesAt(model, data, q);
  if (ok(st)) detail::gravityFromComposites(model, data);
  return st;
}

// data.b = C(q, q̇) q̇ + g(q): RNEA with q̈ = 0 and the base accelerating at -gravity.
template <typename S>
[[nodiscard]] Status nonLinearEffects(const Model<S>& model, Data<S>& data,
                                      const NoDeduce<Vec7<S>>& q, const NoDeduce<Vec7<S>>& qd) {
  Status st = detail::checkPositions(model, q);
  if (!ok(st)) return st;
  st = detail::checkVelocities(model, qd);
  if (!ok(st)) return st;
  detail::kinematicsPass(model, data, q);
  detail::rneaPass(model, data, qd, static_cast<const Vec7<S>*>(nullptr),
                   Vec3<S>(-model.gravity_m_s2), data.b);
  return Status::kOk;
}

// Inverse dynamics tau = M(q) q̈ + C(q, q̇) q̇ + g(q) by RNEA.
template <typename S>
[[nodiscard]] Status rnea(const Model<S>& model, Data<S>& data, const NoDeduce<Vec7<S>>& q,
                          const NoDeduce<Vec7<S>>& qd, const NoDeduce<Vec7<S>>& qdd,
                          NoDeduce<Vec7<S>>& tau) {
  Status st = detail::checkPositions(model, q);
  if (!ok(st)) return st;
  st = detail::checkVelocities(model, qd);
  if (!ok(st)) return st;
  if (!detail::allFinite(qdd)) return Status::kNonFiniteInput;
  detail::kinematicsPass(model, data, q);
  detail::rneaPass(model, data, qd, &qdd, Vec3<S>(-model.gravity_m_s2), tau);
  return Status::kOk;
}

// data.L, lower Cholesky factor of data.M (lower triangle of M is read). Fixed 7x7
// loops. A non-positive or non-finite pivot returns kNotPositiveDefinite, sets
// data.cholesky_ok = false and leaves data.L unchanged. NaN/Inf anywhere in the lower
// triangle reaches some pivot, so it is caught too.
template <typename S>
[[nodiscard]] Status choleskyFactor(Data<S>& data) {
  if (!choleskyLower<S, kDof>(data.M, S(0), data.L)) {
    data.cholesky_ok = false;
    return Status::kNotPositiveDefinite;
  }
  data.cholesky_ok = true;
  return Status::kOk;
}

// out = M^{-1} rhs by forward/back substitution on L (L y = rhs, L^T out = y); e.g. the
// predicted q̈ = M^{-1}(tau - b) of eq. 13.
// Precondition: data.cholesky_ok; otherwise out is set to zero (never garbage).
template <typename S>
void solveMassMatrix(const Data<S>& data, const NoDeduce<Vec7<S>>& rhs, NoDeduce<Vec7<S>>& out) {
  if (!data.cholesky_ok) {
    out.setZero();
    return;
  }
  const Mat7<S>& L = data.L;
  Vec7<S> y;
  for (int i = 0; i < kDof; ++i) {
    S v = rhs(i);
    for (int k = 0; k < i; ++k) v -= L(i, k) * y(k);
    y(i) = v / L(i, i);
  }
  for (int i = kDof - 1; i >= 0; --i) {
    S v = y(i);
    for (int k = i + 1; k < kDof; ++k) v -= L(k, i) * out(k);
    out(i) = v / L(i, i);
  }
}

// Equivalent mass along J_c (eq. 2): m_eq = 1 / (J_c M^{-1} J_c^T), computed as
// 1 / |L^{-1} J_c^T|^2 (one forward substitution, always >= 0 by construction).
// Errors (m_eq unchanged): kNotPositiveDefinite if L is not valid, kNonFiniteInput if
// J_c is not finite, kOutOfRange if J_c M^{-1} J_c^T is zero or so small that m_eq
// overflows (J_c ~ 0: the point cannot move along n, m_eq unbounded).
template <typename S>
[[nodiscard]] Status equivalentMass(const Data<S>& data, const NoDeduce<Row7<S>>& J_c,
                                    NoDeduce<S>& m_eq) {
  if (!data.cholesky_ok) return Status::kNotPositiveDefinite;
  if (!detail::allFinite(J_c)) return Status::kNonFiniteInput;
  const Mat7<S>& L = data.L;
  Vec7<S> y;
  S inv_m = S(0);
  for (int i = 0; i < kDof; ++i) {
    S v = J_c(i);
    for (int k = 0; k < i; ++k) v -= L(i, k) * y(k);
    y(i) = v / L(i, i);
    inv_m += y(i) * y(i);
  }
  if (!std::isfinite(inv_m)) return Status::kNonFiniteInput;
  if (!(inv_m > S(0))) return Status::kOutOfRange;
  const S m = S(1) / inv_m;
  if (!std::isfinite(m)) return Status::kOutOfRange;
  m_eq = m;
  return Status::kOk;
}

// One tick: FK (body_pose, ee_pose), J_ee, Jdot_qd_ee, M (CRBA), L, b, g in a single
// kinematic pass. The velocity-product RNEA (no gravity) gives both C q̇ and the spatial
// bias acceleration of the end-effector body; g comes from the CRBA composites; b = C q̇ + g.
// Non-finite q/q̇ -> kNonFiniteInput, beyond the sanity bounds -> kOutOfRange; in both cases
// Data is untouched. kNotPositiveDefinite if the Cholesky factorisation fails.
template <typename S>
[[nodiscard]] Status updateModel(const Model<S>& model, Data<S>& data, const NoDeduce<Vec7<S>>& q,
                                 const NoDeduce<Vec7<S>>& qd) {
  Status st = detail::checkPositions(model, q);
  if (!ok(st)) return st;
  st = detail::checkVelocities(model, qd);
  if (!ok(st)) return st;

  detail::kinematicsPass(model, data, q);

  // Link inertias about the world origin, shared by the RNEA and the CRBA composites
  // (kept in Data, not on the stack: small-RAM targets).
  for (int j = 0; j < kDof; ++j) detail::linkInertiaWorld(model, data, j, data.I_link[j]);
  detail::velocityProductForwardPass(data, qd);
  detail::compositeBackwardSweep(model, data);
  detail::endEffectorTerms(model, data);
  return choleskyFactor(data);
}

}  // namespace lwr
