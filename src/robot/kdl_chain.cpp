#include "apple/robot/kdl_chain.hpp"

#include <urdf_parser/urdf_parser.h>

#include <vector>

#include "apple/robot/model.hpp"

namespace apple::robot {
namespace {

KDL::Frame to_kdl(const urdf::Pose& pose) {
  return {KDL::Rotation::Quaternion(pose.rotation.x, pose.rotation.y, pose.rotation.z, pose.rotation.w),
          KDL::Vector(pose.position.x, pose.position.y, pose.position.z)};
}

/// One URDF joint as a KDL segment. URDF: T_child = T_parent * origin * motion(q). KDL: T_child =
/// T_parent * joint(q) * f_tip. With the joint axis expressed in the parent frame (origin.M * axis)
/// through origin.p, and f_tip = origin, the two agree.
KDL::Segment to_segment(const urdf::Joint& joint, const std::string& child) {
  const KDL::Frame origin = to_kdl(joint.parent_to_joint_origin_transform);
  const KDL::Vector axis = origin.M * KDL::Vector(joint.axis.x, joint.axis.y, joint.axis.z);
  switch (joint.type) {
    case urdf::Joint::REVOLUTE:
    case urdf::Joint::CONTINUOUS:
      return KDL::Segment(child, KDL::Joint(joint.name, origin.p, axis, KDL::Joint::RotAxis), origin);
    case urdf::Joint::PRISMATIC:
      return KDL::Segment(child, KDL::Joint(joint.name, origin.p, axis, KDL::Joint::TransAxis), origin);
    default:
      return KDL::Segment(child, KDL::Joint(joint.name, KDL::Joint::Fixed), origin);
  }
}

}  // namespace

KDL::Chain kdl_chain_from_urdf(const std::string& xml, const std::string& root, const std::string& tip) {
  const auto urdf = urdf::parseURDF(xml);
  if (!urdf) throw ModelError("kdl_chain_from_urdf: malformed URDF");
  auto link = urdf->getLink(tip);
  if (!link) throw ModelError("kdl_chain_from_urdf: no link '" + tip + "'");
  if (!urdf->getLink(root)) throw ModelError("kdl_chain_from_urdf: no link '" + root + "'");

  std::vector<KDL::Segment> reversed;
  while (link->name != root) {
    const auto parent = link->getParent();
    if (!parent) throw ModelError("kdl_chain_from_urdf: '" + tip + "' does not descend from '" + root + "'");
    reversed.push_back(to_segment(*link->parent_joint, link->name));
    link = parent;
  }
  KDL::Chain chain;
  for (auto it = reversed.rbegin(); it != reversed.rend(); ++it) chain.addSegment(*it);
  return chain;
}

}  // namespace apple::robot
