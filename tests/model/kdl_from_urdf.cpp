#include "kdl_from_urdf.hpp"

#include <tinyxml2.h>

#include <cstdio>
#include <kdl/frames.hpp>
#include <kdl/joint.hpp>
#include <kdl/rigidbodyinertia.hpp>
#include <kdl/rotationalinertia.hpp>
#include <kdl/segment.hpp>
#include <map>
#include <sstream>
#include <vector>

namespace lwr::test {
namespace {

bool parseTriple(const char* text, double v[3]) {
  if (text == nullptr) return false;
  std::istringstream in(text);
  return static_cast<bool>(in >> v[0] >> v[1] >> v[2]);
}

// <origin xyz rpy> -> KDL frame; missing element or attribute = identity part (URDF rule).
KDL::Frame parseOrigin(const tinyxml2::XMLElement* origin) {
  double xyz[3] = {0, 0, 0}, rpy[3] = {0, 0, 0};
  if (origin != nullptr) {
    if (origin->Attribute("xyz")) parseTriple(origin->Attribute("xyz"), xyz);
    if (origin->Attribute("rpy")) parseTriple(origin->Attribute("rpy"), rpy);
  }
  return KDL::Frame(KDL::Rotation::RPY(rpy[0], rpy[1], rpy[2]),
                    KDL::Vector(xyz[0], xyz[1], xyz[2]));
}

struct UrdfJoint {
  std::string name, type, parent, child;
  KDL::Frame origin;
  KDL::Vector axis{1, 0, 0};
};

}  // namespace

bool kdlChainFromUrdf(const std::string& urdf_path, const std::string& root, const std::string& tip,
                      KDL::Chain& chain, std::string* error) {
  auto fail = [&](const std::string& msg) {
    if (error) *error = msg;
    return false;
  };
  tinyxml2::XMLDocument doc;
  if (doc.LoadFile(urdf_path.c_str()) != tinyxml2::XML_SUCCESS) {
    return fail("cannot parse " + urdf_path);
  }
  const tinyxml2::XMLElement* robot = doc.FirstChildElement("robot");
  if (robot == nullptr) return fail("no <robot>");

  std::map<std::string, KDL::RigidBodyInertia> inertia;
  for (const auto* l = robot->FirstChildElement("link"); l; l = l->NextSiblingElement("link")) {
    KDL::RigidBodyInertia I = KDL::RigidBodyInertia::Zero();
    if (const auto* in = l->FirstChildElement("inertial")) {
      const auto* m = in->FirstChildElement("mass");
      const auto* t = in->FirstChildElement("inertia");
      if (m == nullptr || t == nullptr) return fail("incomplete inertial");
      const KDL::Frame T = parseOrigin(in->FirstChildElement("origin"));
      // Inertia tensor about the COM in the inertial frame; move it to the link frame.
      const KDL::RotationalInertia Ic(t->DoubleAttribute("ixx"), t->DoubleAttribute("iyy"),
                                      t->DoubleAttribute("izz"), t->DoubleAttribute("ixy"),
                                      t->DoubleAttribute("ixz"), t->DoubleAttribute("iyz"));
      I = T * KDL::RigidBodyInertia(m->DoubleAttribute("value"), KDL::Vector::Zero(), Ic);
    }
    inertia[l->Attribute("name")] = I;
  }

  std::map<std::string, UrdfJoint> joint_by_child;
  for (const auto* j = robot->FirstChildElement("joint"); j; j = j->NextSiblingElement("joint")) {
    UrdfJoint uj;
    uj.name = j->Attribute("name");
    uj.type = j->Attribute("type");
    uj.parent = j->FirstChildElement("parent")->Attribute("link");
    uj.child = j->FirstChildElement("child")->Attribute("link");
    uj.origin = parseOrigin(j->FirstChildElement("origin"));
    if (const auto* a = j->FirstChildElement("axis")) {
      double v[3];
      if (!parseTriple(a->Attribute("xyz"), v)) return fail("bad axis in " + uj.name);
      uj.axis = KDL::Vector(v[0], v[1], v[2]);
    }
    joint_by_child[uj.child] = uj;
  }

  // Walk from tip up to root, then build root -> tip.
  std::vector<UrdfJoint> path;
  std::string link = tip;
  while (link != root) {
    auto it = joint_by_child.find(link);
    if (it == joint_by_child.end()) return fail("no path from " + root + " to " + tip);
    path.insert(path.begin(), it->second);
    link = it->second.parent;
  }
  chain = KDL::Chain();
  for (const UrdfJoint& uj : path) {
    KDL::Joint joint;
    if (uj.type == "revolute" || uj.type == "continuous") {
      joint = KDL::Joint(uj.name, uj.origin.p, uj.origin.M * uj.axis, KDL::Joint::RotAxis);
    } else if (uj.type == "fixed") {
      joint = KDL::Joint(uj.name, KDL::Joint::Fixed);
    } else {
      return fail("unsupported joint type " + uj.type);
    }
    chain.addSegment(KDL::Segment(uj.child, joint, uj.origin, inertia[uj.child]));
  }
  return true;
}

}  // namespace lwr::test
