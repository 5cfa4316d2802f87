// Controller set-ups shared by the on-target controller programs: the configuration of
// the paper's scenarios C and E (docs/scenarios.md §3: E_safe, k, d_safe, d_max), a
// way-point rectangle around a comfortable posture, and a plant that integrates
// M(q) qdd = tau - b(q, qd) with the project's own model (semi-implicit Euler, 1 ms) so
// that the controller runs closed-loop on the board without the host simulator.
#pragma once

#include "lwr/control/controller.hpp"
#include "lwr/model/algorithms.hpp"
#include "lwr/model/model.hpp"

namespace lwr::targets {

inline Mat3<double> rotationAbout(const Vec3<double>& axis, double angle_rad) {
  return Eigen::AngleAxis<double>(angle_rad, axis).toRotationMatrix();
}

// Elbow and wrist bent: away from limits and singularities.
inline Vec7<double> homePosture() {
  Vec7<double> q;
  q << 0.1, 0.6, -0.1, -1.3, 0.1, 0.8, 0.0;
  return q;
}

// Energy parameters of the paper's scenarios (docs/scenarios.md §3).
inline control::EnergyParams scenarioEnergy(char scenario) {
  control::EnergyParams e;
  e.variant = control::EnergyVariant::kSignedDirectional;
  e.k_N = 0.44;
  e.d_max_m = 1.5;
  if (scenario == 'E') {
    e.E_safe_J = 0.0;
    e.d_safe_m = 0.2;
  } else {  // C and D
    e.E_safe_J = 0.01;
    e.d_safe_m = 0.8;
  }
  return e;
}

// A 20 cm x 15 cm rectangle in the y-z plane from the pose `start`, with orientation
// changes of up to 0.3 rad; 1.2 s per move, 0.2 s dwell.
inline control::TrajectoryParams rectangleCycle(const Pose<double>& start) {
  control::TrajectoryParams p;
  p.num_waypoints = 4;
  p.position_m[0] = start.p;
  p.position_m[1] = start.p + Vec3<double>(0.0, 0.20, 0.0);
  p.position_m[2] = start.p + Vec3<double>(0.0, 0.20, -0.15);
  p.position_m[3] = start.p + Vec3<double>(0.0, 0.0, -0.15);
  p.rotation[0] = start.R;
  p.rotation[1] = start.R * rotationAbout(Vec3<double>::UnitZ(), 0.3);
  p.rotation[2] = start.R * rotationAbout(Vec3<double>::UnitX(), 0.2);
  p.rotation[3] = start.R * rotationAbout(Vec3<double>::UnitY(), -0.2);
  for (int i = 0; i < 4; ++i) p.segment_duration_s[i] = 1.2;
  p.dwell_s = 0.2;
  p.approach_duration_s = 0.5;
  return p;
}

// Rigid-body plant integrated with the firmware's own model.
struct ModelPlant {
  Model<double> model = makeLwr4Model<double>();
  Data<double> data;
  Vec7<double> q = Vec7<double>::Zero();
  Vec7<double> qd = Vec7<double>::Zero();

  // One 1 ms step under `tau` (clamped to the joint limits like the real drives).
  bool advance(const Vec7<double>& tau, double dt_s) {
    if (!ok(updateModel(model, data, q, qd))) return false;
    Vec7<double> qdd;
    solveMassMatrix(data, Vec7<double>(tau - data.b), qdd);
    qd += dt_s * qdd;
    q += dt_s * qd;
    for (int i = 0; i < kDof; ++i) {  // mechanical stops
      if (q(i) > model.q_max_rad(i)) {
        q(i) = model.q_max_rad(i);
        qd(i) = qd(i) > 0.0 ? 0.0 : qd(i);
      } else if (q(i) < model.q_min_rad(i)) {
        q(i) = model.q_min_rad(i);
        qd(i) = qd(i) < 0.0 ? 0.0 : qd(i);
      }
    }
    return true;
  }

  Pose<double> eePose() {
    (void)forwardKinematics(model, data, q);
    Pose<double> X = data.body_pose[model.ee_body];
    X.p += X.R * model.tool_offset_m;
    return X;
  }
};

inline hal::JointStateMsg jointState(const Vec7<double>& q, const Vec7<double>& qd, double t_s) {
  hal::JointStateMsg js;
  js.stamp_s = t_s;
  js.q_rad = q;
  js.qd_rad_s = qd;
  js.valid = true;
  return js;
}

inline hal::ObstacleMsg sphereObstacle(const Vec3<double>& p, double radius_m, double t_s,
                                       const Vec3<double>& v = Vec3<double>::Zero()) {
  hal::ObstacleMsg ob;
  ob.stamp_s = t_s;
  ob.valid = true;
  ob.has_velocity = true;
  ob.shape = hal::ObstacleShape::kSphere;
  ob.position_m = p;
  ob.velocity_m_s = v;
  ob.radius_m = radius_m;
  return ob;
}

}  // namespace lwr::targets
