// Builds a KDL::Chain by parsing the URDF directly with tinyxml2 (host-only test code).
// Deliberately independent of tools/gen_robot_params.py and robot_params.hpp: the oracle
// must not share the parameter path with the code under test.
#pragma once

#include <kdl/chain.hpp>
#include <string>

namespace lwr::test {

// Chain from link `root` to link `tip` (joints followed child by child). Follows the
// kdl_parser convention: each joint becomes a segment whose joint sits at the URDF joint
// origin (axis expressed in the parent frame) and whose tip frame is the child link frame;
// the segment inertia is the child link's inertial, in the child link frame.
// Returns false (and a message in *error) if the file cannot be parsed or the path is missing.
bool kdlChainFromUrdf(const std::string& urdf_path, const std::string& root, const std::string& tip,
                      KDL::Chain& chain, std::string* error);

}  // namespace lwr::test
