// Rigid-body model of the KUKA LWR4: immutable Model<S> and per-tick Data<S>
// (the Pinocchio model/data split, docs/architecture.md §2). Header-only, fixed-size,
// no heap, no exceptions. Names are binding: docs/api_contracts.md "Model".
//
// Kinematic structure exploited by the algorithms (checked at compile time in
// makeLwr4Model): joint origins are pure translations (URDF rpy = 0) and every
// joint axis is a signed coordinate axis (+-x, +-y or +-z) of its joint frame.
//
// Frames: body k = link_k frame, k = 0 (fixed base, = world) .. 7 (flange).
// Joint j (0..6) moves body j+1 relative to body j; the URDF child link frame is
// the joint frame, so joint j's origin is body j+1's origin.
#pragma once

#include <cmath>

#include "lwr/common/status.hpp"
#include "lwr/common/types.hpp"
#include "lwr/model/robot_params.hpp"

namespace lwr {

inline constexpr int kNumBodies = kDof + 1;  // link_0 .. link_7
static_assert(kDof == robot_params::kNumJoints, "robot_params and kDof disagree");

// Spatial inertia of a rigid body about the WORLD origin, world axes
// (Featherstone, RBDA 2008, ch. 2, with c = COM): m, h = m c, I_O = I_c + m [c]x^T [c]x.
// In this representation composite inertias are plain sums (CRBA, RBDA ch. 6).
template <typename S = double>
struct SpatialInertia {
  S m = S(0);
  Vec3<S> h = Vec3<S>::Zero();
  Mat3<S> I = Mat3<S>::Zero();
};

template <typename S = double>
struct Model {
  // Joint j: origin of body j+1 in body j (m), axis = axis_sign[j] * e_{axis_index[j]}.
  Vec3<S> joint_origin_m[kDof];
  int axis_index[kDof];  // 0 = x, 1 = y, 2 = z
  S axis_sign[kDof];     // +1 or -1
  // Inertials of bodies 1..7 (index j = body j+1): mass (kg), COM in the link frame (m),
  // inertia about the COM in link axes (kg m^2).
  S mass_kg[kDof];
  Vec3<S> com_m[kDof];
  Mat3<S> inertia_com_kgm2[kDof];
  // Limits.
  Vec7<S> q_min_rad, q_max_rad, qd_max_rad_s, tau_max_Nm;
  // Gravity in the base (= world) frame.
  Vec3<S> gravity_m_s2;
  // End effector: a point fixed in body ee_body (7 = flange), offset in that body's frame.
  int ee_body = kDof;
  Vec3<S> tool_offset_m = Vec3<S>::Zero();
  // Sanity bounds on the input state (finite but physically impossible beyond these):
  // updateModel returns kOutOfRange and leaves Data untouched. They keep every output
  // finite (no overflow in q̇^2 terms) while being far outside any real motion.
  S q_abs_max_rad = S(100);
  S qd_abs_max_rad_s = S(1000);
};

template <typename S = double>
struct Data {
  Pose<S> body_pose[kNumBodies];       // link_k frame in base frame; 0 = link_0 (fixed), 7 = flange
  Mat7<S> M = Mat7<S>::Identity();     // joint-space inertia (CRBA), kg m^2
  Mat7<S> L = Mat7<S>::Identity();     // lower Cholesky factor, M = L L^T
  Vec7<S> b = Vec7<S>::Zero();         // C(q,qd) qd + g(q), N m
  Vec7<S> g = Vec7<S>::Zero();         // g(q), N m
  Pose<S> ee_pose;                     // tool point frame in base
  Mat6x7<S> J_ee = Mat6x7<S>::Zero();  // geometric Jacobian at the tool point, linear rows first
  Vec6<S> Jdot_qd_ee = Vec6<S>::Zero();  // J̇ q̇ at the tool point (linear first), m/s^2, rad/s^2
  bool cholesky_ok = true;               // L is a valid factor of M (identity/identity initially)

  // ---- internal workspace (valid after the call that fills it) ----
  Vec3<S> axis_w[kDof];            // joint axes in world (unit)
  Vec3<S> S_lin[kDof];             // o_j x z_j: linear part of joint motion axis at world origin
  SpatialInertia<S> I_link[kDof];  // inertia of body j+1 about the world origin
  SpatialInertia<S> Ic[kDof];      // composite inertia of bodies j+1..7 about world origin
  Vec3<S> v_w[kDof], v_o[kDof];    // body j+1 spatial velocity (angular, linear at world origin)
  Vec3<S> a_w[kDof], a_o[kDof];    // body j+1 spatial velocity-product acceleration (q̈ = 0, no g)
  Vec3<S> f_n[kDof], f_f[kDof];    // spatial forces (moment at world origin, force)

  Data() {
    for (int k = 0; k < kNumBodies; ++k) body_pose[k] = Pose<S>{};
    for (int j = 0; j < kDof; ++j) {
      axis_w[j].setZero();
      S_lin[j].setZero();
      v_w[j].setZero();
      v_o[j].setZero();
      a_w[j].setZero();
      a_o[j].setZero();
      f_n[j].setZero();
      f_f[j].setZero();
    }
  }
};

namespace detail {

// True when a is a signed coordinate axis; sets index and sign. constexpr so that
// makeLwr4Model can reject, at compile time, a URDF the fast algorithms do not support.
constexpr bool coordinateAxis(const double (&a)[3], int& index, double& sign) {
  int nonzero = 0;
  for (int k = 0; k < 3; ++k) {
    if (a[k] != 0.0) {
      ++nonzero;
      index = k;
      sign = a[k];
    }
  }
  return nonzero == 1 && (sign == 1.0 || sign == -1.0);
}

constexpr bool allAxesAreCoordinateAxes() {
  for (int j = 0; j < robot_params::kNumJoints; ++j) {
    int i = 0;
    double s = 0.0;
    if (!coordinateAxis(robot_params::joints[j].axis, i, s)) return false;
  }
  return true;
}

}  // namespace detail

// The LWR4 model from the generated parameter table (robot/lwr4.urdf is the source).
template <typename S = double>
Model<S> makeLwr4Model() {
  static_assert(detail::allAxesAreCoordinateAxes(),
                "robot_params: every joint axis must be +-x, +-y or +-z (fast algorithms)");
  namespace rp = robot_params;
  Model<S> m;
  for (int j = 0; j < kDof; ++j) {
    const rp::JointParams& jp = rp::joints[j];
    const rp::LinkInertial& li = rp::links[j];
    m.joint_origin_m[j] =
        Vec3<S>(S(jp.origin_xyz_m[0]), S(jp.origin_xyz_m[1]), S(jp.origin_xyz_m[2]));
    int idx = 0;
    double sgn = 1.0;
    (void)detail::coordinateAxis(jp.axis, idx, sgn);  // true: static_assert above
    m.axis_index[j] = idx;
    m.axis_sign[j] = S(sgn);
    m.q_min_rad(j) = S(jp.position_min_rad);
    m.q_max_rad(j) = S(jp.position_max_rad);
    m.qd_max_rad_s(j) = S(jp.velocity_max_rad_s);
    m.tau_max_Nm(j) = S(jp.torque_max_Nm);
    m.mass_kg[j] = S(li.mass_kg);
    m.com_m[j] = Vec3<S>(S(li.com_m[0]), S(li.com_m[1]), S(li.com_m[2]));
    const double* t = li.inertia_kgm2;  // ixx, ixy, ixz, iyy, iyz, izz
    Mat3<S>& I = m.inertia_com_kgm2[j];
    I << S(t[0]), S(t[1]), S(t[2]),  //
        S(t[1]), S(t[3]), S(t[4]),   //
        S(t[2]), S(t[4]), S(t[5]);
  }
  m.gravity_m_s2 = Vec3<S>(S(rp::gravity_m_s2[0]), S(rp::gravity_m_s2[1]), S(rp::gravity_m_s2[2]));
  m.ee_body = kDof;
  m.tool_offset_m.setZero();
  return m;
}

}  // namespace lwr
