#include "lwr/sim/urdf.hpp"

#include <tinyxml2.h>

#include <cstdio>
#include <map>
#include <sstream>

namespace lwr::sim {

Eigen::Matrix3d rpyToMatrix(double roll, double pitch, double yaw) {
  // URDF convention: R = Rz(yaw) Ry(pitch) Rx(roll).
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

namespace {

bool parseVec3(const char* s, Eigen::Vector3d& v) {
  if (s == nullptr) return false;
  std::istringstream is(s);
  is >> v.x() >> v.y() >> v.z();
  return !is.fail();
}

bool parseOrigin(const tinyxml2::XMLElement* e, Eigen::Vector3d& xyz, Eigen::Matrix3d& R) {
  xyz.setZero();
  R.setIdentity();
  if (e == nullptr) return true;  // URDF default: identity
  if (const char* s = e->Attribute("xyz"); s != nullptr && !parseVec3(s, xyz)) return false;
  Eigen::Vector3d rpy = Eigen::Vector3d::Zero();
  if (const char* s = e->Attribute("rpy"); s != nullptr && !parseVec3(s, rpy)) return false;
  R = rpyToMatrix(rpy.x(), rpy.y(), rpy.z());
  return true;
}

}  // namespace

bool loadUrdfChain(const std::string& path, UrdfChain& out, std::string& err) {
  tinyxml2::XMLDocument doc;
  if (doc.LoadFile(path.c_str()) != tinyxml2::XML_SUCCESS) {
    err = path + ": cannot read URDF (" + doc.ErrorStr() + ")";
    return false;
  }
  const tinyxml2::XMLElement* robot = doc.FirstChildElement("robot");
  if (robot == nullptr) {
    err = path + ": no <robot>";
    return false;
  }
  std::map<std::string, UrdfInertial> inertials;
  for (auto* l = robot->FirstChildElement("link"); l; l = l->NextSiblingElement("link")) {
    UrdfInertial in;
    if (auto* ie = l->FirstChildElement("inertial")) {
      if (!parseOrigin(ie->FirstChildElement("origin"), in.com_m, in.com_R)) {
        err = path + ": bad inertial origin in link " + l->Attribute("name");
        return false;
      }
      auto* m = ie->FirstChildElement("mass");
      auto* I = ie->FirstChildElement("inertia");
      if (m == nullptr || I == nullptr) {
        err = path + ": link " + std::string(l->Attribute("name")) + " lacks mass/inertia";
        return false;
      }
      in.mass_kg = m->DoubleAttribute("value");
      const double ixx = I->DoubleAttribute("ixx"), ixy = I->DoubleAttribute("ixy"),
                   ixz = I->DoubleAttribute("ixz"), iyy = I->DoubleAttribute("iyy"),
                   iyz = I->DoubleAttribute("iyz"), izz = I->DoubleAttribute("izz");
      in.inertia_kgm2 << ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz;
    }
    inertials[l->Attribute("name")] = in;
  }
  std::map<std::string, UrdfJoint> by_parent;  // serial chain: one moving child per link
  std::string root;
  for (auto* j = robot->FirstChildElement("joint"); j; j = j->NextSiblingElement("joint")) {
    const char* type = j->Attribute("type");
    auto* pe = j->FirstChildElement("parent");
    auto* ce = j->FirstChildElement("child");
    if (type == nullptr || pe == nullptr || ce == nullptr) {
      err = path + ": malformed joint";
      return false;
    }
    const std::string parent = pe->Attribute("link"), child = ce->Attribute("link");
    if (std::string(type) == "fixed") {
      if (parent == "world") root = child;
      continue;
    }
    if (std::string(type) != "revolute") {
      err = path + ": joint " + j->Attribute("name") + ": only revolute/fixed supported";
      return false;
    }
    UrdfJoint uj;
    uj.name = j->Attribute("name");
    uj.parent = parent;
    uj.child = child;
    if (!parseOrigin(j->FirstChildElement("origin"), uj.origin_xyz_m, uj.origin_R)) {
      err = path + ": bad origin in joint " + uj.name;
      return false;
    }
    if (auto* a = j->FirstChildElement("axis")) {
      if (!parseVec3(a->Attribute("xyz"), uj.axis)) {
        err = path + ": bad axis in joint " + uj.name;
        return false;
      }
      uj.axis.normalize();
    }
    auto* lim = j->FirstChildElement("limit");
    if (lim == nullptr) {
      err = path + ": joint " + uj.name + " has no <limit>";
      return false;
    }
    uj.lower_rad = lim->DoubleAttribute("lower");
    uj.upper_rad = lim->DoubleAttribute("upper");
    uj.velocity_rad_s = lim->DoubleAttribute("velocity");
    uj.effort_Nm = lim->DoubleAttribute("effort");
    by_parent[parent] = uj;
  }
  if (root.empty()) {
    err = path + ": no fixed joint from world";
    return false;
  }
  out = UrdfChain{};
  std::string link = root;
  for (int guard = 0; guard < 64; ++guard) {
    out.link_names.push_back(link);
    out.inertials.push_back(inertials[link]);
    auto it = by_parent.find(link);
    if (it == by_parent.end()) break;
    out.joints.push_back(it->second);
    link = it->second.child;
  }
  if (out.joints.empty()) {
    err = path + ": no revolute chain";
    return false;
  }
  return true;
}

}  // namespace lwr::sim
