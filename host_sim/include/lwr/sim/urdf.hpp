// Minimal URDF reader for the host simulator (tinyxml2). Reads the serial chain
// link_0 -> link_7 of robot/lwr4.urdf: joint origins (xyz + rpy), axes, limits and the
// link inertials. The URDF is the single source of truth for the plant (docs/robot.md).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

namespace lwr::sim {

struct UrdfInertial {
  double mass_kg = 0.0;
  Eigen::Vector3d com_m = Eigen::Vector3d::Zero();         // in the link frame
  Eigen::Matrix3d com_R = Eigen::Matrix3d::Identity();     // inertial frame in the link frame
  Eigen::Matrix3d inertia_kgm2 = Eigen::Matrix3d::Zero();  // about the COM, inertial-frame axes
};

struct UrdfJoint {
  std::string name, parent, child;
  Eigen::Vector3d origin_xyz_m = Eigen::Vector3d::Zero();  // child joint frame in the parent link
  Eigen::Matrix3d origin_R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  // in the joint (= child link) frame
  double lower_rad = 0.0, upper_rad = 0.0, velocity_rad_s = 0.0, effort_Nm = 0.0;
};

struct UrdfChain {
  std::vector<std::string> link_names;  // link_0 .. link_N (link_0 fixed to the world)
  std::vector<UrdfInertial> inertials;  // one per link in link_names
  std::vector<UrdfJoint> joints;        // joints[i]: link_names[i] -> link_names[i+1]
};

// Parses the revolute serial chain starting at the link fixed to "world". Returns false
// and fills err on any malformed/missing element.
bool loadUrdfChain(const std::string& path, UrdfChain& out, std::string& err);

Eigen::Matrix3d rpyToMatrix(double roll, double pitch, double yaw);

}  // namespace lwr::sim
