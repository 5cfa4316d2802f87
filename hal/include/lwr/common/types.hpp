// Fixed-size linear-algebra types used across the firmware.
// Everything is statically sized: no Eigen::Dynamic anywhere in firmware/.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace lwr {

inline constexpr int kDof = 7;  // KUKA LWR4: 7 revolute joints

template <typename S = double>
using Vec3 = Eigen::Matrix<S, 3, 1>;
template <typename S = double>
using Vec6 = Eigen::Matrix<S, 6, 1>;
template <typename S = double>
using Vec7 = Eigen::Matrix<S, kDof, 1>;
template <typename S = double>
using Mat3 = Eigen::Matrix<S, 3, 3>;
template <typename S = double>
using Mat7 = Eigen::Matrix<S, kDof, kDof>;
template <typename S = double>
using Mat6x7 = Eigen::Matrix<S, 6, kDof>;
template <typename S = double>
using Mat3x7 = Eigen::Matrix<S, 3, kDof>;
template <typename S = double>
using Row7 = Eigen::Matrix<S, 1, kDof>;

// Rigid transform: rotation R and translation p, x_parent = R x_child + p.
template <typename S = double>
struct Pose {
  Mat3<S> R = Mat3<S>::Identity();
  Vec3<S> p = Vec3<S>::Zero();
};

}  // namespace lwr
