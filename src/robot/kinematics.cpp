#include "apple/robot/kinematics.hpp"

#include <cassert>
#include <cmath>

namespace apple::robot {
namespace {

/// R <- R * Rot(e_k, angle): only the two columns orthogonal to the axis change.
void rotate_about_unit_axis(Eigen::Matrix3d& R, int k, double angle) {
  const double c = std::cos(angle);
  const double s = std::sin(angle);
  const int i = (k + 1) % 3;
  const int j = (k + 2) % 3;
  const Eigen::Vector3d col_i = R.col(i);
  R.col(i) = c * col_i + s * R.col(j);
  R.col(j) = c * R.col(j) - s * col_i;
}

}  // namespace

KinematicsData::KinematicsData(const Model& model)
    : T_root_link(static_cast<std::size_t>(model.num_links()), Eigen::Isometry3d::Identity()),
      axis_in_root(static_cast<std::size_t>(model.dof()), Eigen::Vector3d::UnitZ()),
      origin_in_root(static_cast<std::size_t>(model.dof()), Eigen::Vector3d::Zero()) {}

void forward_kinematics(const Model& model, const JointVector& q, KinematicsData& data) {
  assert(q.size() == model.dof());
  const auto& links = model.links();
  for (std::size_t index = 0; index < links.size(); ++index) {
    const Link& link = links[index];
    Eigen::Isometry3d& T = data.T_root_link[index];
    if (link.parent < 0) {
      T.setIdentity();
      continue;
    }
    const Eigen::Isometry3d& T_parent = data.T_root_link[static_cast<std::size_t>(link.parent)];
    Eigen::Matrix3d R = link.origin_rotates ? Eigen::Matrix3d(T_parent.linear() * link.T_parent_joint.linear())
                                            : Eigen::Matrix3d(T_parent.linear());
    Eigen::Vector3d p = T_parent.translation() + T_parent.linear() * link.T_parent_joint.translation();

    if (link.joint_index >= 0) {
      const double value = q[link.joint_index];
      const auto joint = static_cast<std::size_t>(link.joint_index);
      const Eigen::Vector3d axis = R * link.axis;
      data.axis_in_root[joint] = axis;
      data.origin_in_root[joint] = p;
      if (link.joint_type == JointType::kPrismatic) {
        p += value * axis;
      } else if (link.unit_axis >= 0) {
        rotate_about_unit_axis(R, link.unit_axis, link.unit_axis_sign * value);
      } else {
        R = R * Eigen::AngleAxisd(value, link.axis).toRotationMatrix();
      }
    }
    T.linear() = R;
    T.translation() = p;
  }
}

void point_jacobian_in_root(const Model& model, const KinematicsData& data, int link,
                            const Eigen::Vector3d& p_root, Jacobian& J) {
  J.setZero(6, model.dof());
  const unsigned mask = model.ancestor_joint_mask(link);
  for (int j = 0; j < model.dof(); ++j) {
    if (((mask >> j) & 1U) == 0U) continue;
    const auto joint = static_cast<std::size_t>(j);
    const Eigen::Vector3d& axis = data.axis_in_root[joint];
    if (model.link(model.joint_link(j)).joint_type == JointType::kPrismatic) {
      J.col(j).head<3>() = axis;
    } else {
      J.col(j).head<3>() = axis.cross(p_root - data.origin_in_root[joint]);
      J.col(j).tail<3>() = axis;
    }
  }
}

void frame_jacobian(const Model& model, const KinematicsData& data, int link, Jacobian& J) {
  point_jacobian_in_root(model, data, link, data.T_root_link[static_cast<std::size_t>(link)].translation(), J);
}

void point_jacobian(const Model& model, const KinematicsData& data, int link,
                    const Eigen::Vector3d& p_link, Jacobian& J) {
  point_jacobian_in_root(model, data, link, data.T_root_link[static_cast<std::size_t>(link)] * p_link, J);
}

Capsule capsule_in_root(const Model& model, const KinematicsData& data, int index) {
  assert(index >= 0 && index < static_cast<int>(model.capsules().size()));
  const LinkCapsule& capsule = model.capsules()[static_cast<std::size_t>(index)];
  const Eigen::Isometry3d& T = data.T_root_link[static_cast<std::size_t>(capsule.link)];
  return {.a = T * capsule.a_link, .b = T * capsule.b_link, .radius = capsule.radius};
}

}  // namespace apple::robot
