// Shared fixtures for the controller tests: random SPD matrices, a default way-point
// cycle around a comfortable LWR4 posture, and a closed-loop plant that integrates
// M(q) qdd = tau - b(q, qd) with the project's own model (semi-implicit Euler, 1 ms).
#pragma once

#include <cmath>
#include <random>

#include "lwr/common/types.hpp"
#include "lwr/control/tick_dynamics.hpp"
#include "lwr/control/trajectory.hpp"

namespace lwr::control::test {

inline Mat7<double> randomSpd(std::mt19937& rng, double min_eig = 0.05, double max_eig = 3.0) {
  std::uniform_real_distribution<double> u(-1.0, 1.0), e(min_eig, max_eig);
  Mat7<double> A;
  for (int i = 0; i < 7; ++i)
    for (int j = 0; j < 7; ++j) A(i, j) = u(rng);
  // Orthonormal basis from A (Gram-Schmidt), then Q diag Q^T.
  Mat7<double> Q = A;
  for (int j = 0; j < 7; ++j) {
    for (int k = 0; k < j; ++k) Q.col(j) -= Q.col(k).dot(Q.col(j)) * Q.col(k);
    Q.col(j).normalize();
  }
  Vec7<double> d;
  for (int i = 0; i < 7; ++i) d(i) = e(rng);
  Mat7<double> M = Q * d.asDiagonal() * Q.transpose();
  return 0.5 * (M + M.transpose());
}

template <int R, int C>
Eigen::Matrix<double, R, C> randomMatrix(std::mt19937& rng, double scale = 1.0) {
  std::uniform_real_distribution<double> u(-scale, scale);
  Eigen::Matrix<double, R, C> m;
  for (int i = 0; i < R; ++i)
    for (int j = 0; j < C; ++j) m(i, j) = u(rng);
  return m;
}

inline Mat3<double> rotX(double a) {
  return Eigen::AngleAxis<double>(a, Vec3<double>::UnitX()).toRotationMatrix();
}
inline Mat3<double> rotY(double a) {
  return Eigen::AngleAxis<double>(a, Vec3<double>::UnitY()).toRotationMatrix();
}
inline Mat3<double> rotZ(double a) {
  return Eigen::AngleAxis<double>(a, Vec3<double>::UnitZ()).toRotationMatrix();
}

// A rectangle of way-points (20 cm x 15 cm) in the y-z plane starting at `start`,
// with orientation changes of up to 0.3 rad.
inline TrajectoryParams squareCycle(const Pose<double>& start, double move_s = 1.5,
                                    double dwell_s = 0.3, double approach_s = 0.5) {
  TrajectoryParams p;
  p.num_waypoints = 4;
  p.position_m[0] = start.p;
  p.position_m[1] = start.p + Vec3<double>(0.0, 0.20, 0.0);
  p.position_m[2] = start.p + Vec3<double>(0.0, 0.20, -0.15);
  p.position_m[3] = start.p + Vec3<double>(0.0, 0.0, -0.15);
  p.rotation[0] = start.R;
  p.rotation[1] = start.R * rotZ(0.3);
  p.rotation[2] = start.R * rotZ(0.3) * rotX(0.2);
  p.rotation[3] = start.R * rotY(-0.2);
  for (int i = 0; i < 4; ++i) p.segment_duration_s[i] = move_s;
  p.dwell_s = dwell_s;
  p.approach_duration_s = approach_s;
  return p;
}

// A comfortable posture (elbow bent, wrist bent), away from limits and singularities.
inline Vec7<double> homePosture() {
  Vec7<double> q;
  q << 0.1, 0.6, -0.1, -1.3, 0.1, 0.8, 0.0;
  return q;
}

// Owned storage for a TickDynamics view in the building-block tests: fill the quantities a
// block uses, then pass view() (the rest stay identity / zero).
struct DynamicsStorage {
  Vec7<double> q = Vec7<double>::Zero(), qd = Vec7<double>::Zero();
  Mat7<double> M = Mat7<double>::Identity(), L = Mat7<double>::Identity();
  Mat7<double> Minv = Mat7<double>::Identity();
  Vec7<double> b = Vec7<double>::Zero(), g = Vec7<double>::Zero();
  Pose<double> ee_pose{};
  Mat6x7<double> J = Mat6x7<double>::Zero();
  Vec6<double> Jdot_qd = Vec6<double>::Zero();
  double dt_s = 1e-3;
  TickDynamics view() const {
    return TickDynamics{q, qd, M, L, Minv, b, g, ee_pose, J, Jdot_qd, dt_s, 0.0};
  }
};

}  // namespace lwr::control::test
