// Closed-loop fixture: the controller against a plant that integrates
// M(q) qdd = tau - b(q, qd) with the project's own model (semi-implicit Euler at dt).
#pragma once

#include <gtest/gtest.h>

#include "control_test_helpers.hpp"
#include "lwr/control/controller.hpp"
#include "lwr/model/algorithms.hpp"
#include "lwr/model/model.hpp"

namespace lwr::control::test {

struct Plant {
  Model<double> model = makeLwr4Model<double>();
  Data<double> data;
  Vec7<double> q = homePosture(), qd = Vec7<double>::Zero();
  double t_s = 0.0;

  Pose<double> eePose() {
    EXPECT_EQ(forwardKinematics(model, data, q), Status::kOk);
    return data.ee_pose;
  }
  // One dt of forward dynamics under tau.
  void step(const Vec7<double>& tau, double dt) {
    ASSERT_EQ(updateModel(model, data, q, qd), Status::kOk);
    Vec7<double> qdd;
    solveMassMatrix(data, Vec7<double>(tau - data.b), qdd);
    qd += dt * qdd;
    q += dt * qd;
    t_s += dt;
  }
  hal::JointStateMsg measure() const {
    hal::JointStateMsg m;
    m.stamp_s = t_s;
    m.q_rad = q;
    m.qd_rad_s = qd;
    m.valid = true;
    return m;
  }
};

inline hal::ObstacleMsg sphereObstacle(const Vec3<double>& c, double r, double stamp) {
  hal::ObstacleMsg o;
  o.stamp_s = stamp;
  o.valid = true;
  o.shape = hal::ObstacleShape::kSphere;
  o.position_m = c;
  o.radius_m = r;
  return o;
}

inline hal::ObstacleMsg noObstacle(double stamp) {
  hal::ObstacleMsg o;
  o.stamp_s = stamp;
  o.valid = false;
  return o;
}

inline bool withinLimits(const Vec7<double>& tau, const ControllerConfig& c) {
  return tau.allFinite() && (tau.cwiseAbs().array() <= c.limits.tau_max_Nm.array()).all();
}

}  // namespace lwr::control::test
