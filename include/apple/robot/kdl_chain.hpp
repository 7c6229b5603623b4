#pragma once
// Adapter to orocos-kdl, the reference of our kinematics tests and benchmark. The chain is built
// from urdfdom's parse of the URDF directly, not from apple::robot::Model, so the comparison checks
// our loader too.

#include <kdl/chain.hpp>

#include <string>

namespace apple::robot {

/// The KDL chain from link `root` to link `tip` of the URDF text `xml`; throws ModelError naming
/// the link when either is missing or `tip` does not descend from `root`.
[[nodiscard]] KDL::Chain kdl_chain_from_urdf(const std::string& xml, const std::string& root,
                                             const std::string& tip);

}  // namespace apple::robot
