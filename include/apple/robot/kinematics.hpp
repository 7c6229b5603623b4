#pragma once
// Forward kinematics and geometric Jacobians of a robot::Model, Pinocchio style: the Model is
// immutable, KinematicsData is the preallocated workspace a tick writes, and the algorithms are
// free functions of both. Nothing here allocates after KinematicsData is built.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <vector>

#include "apple/core/geometry.hpp"
#include "apple/robot/model.hpp"

namespace apple::robot {

struct KinematicsData {
  explicit KinematicsData(const Model& model);

  std::vector<Eigen::Isometry3d> T_root_link;  // (num_links) pose of every link in the root frame
  std::vector<Eigen::Vector3d> axis_in_root;   // (dof) unit axis of each actuated joint
  std::vector<Eigen::Vector3d> origin_in_root; // (dof) a point on each joint axis
};

/// Poses of all links at joint positions q (dof x 1). Precondition (asserted): q.size() == dof.
void forward_kinematics(const Model& model, const JointVector& q, KinematicsData& data);

/// Geometric Jacobian (6 x dof) of the origin of `link`, in the root frame: [v; ω] = J q̇.
/// Uses the poses of the last forward_kinematics call.
void frame_jacobian(const Model& model, const KinematicsData& data, int link, Jacobian& J);

/// Geometric Jacobian of the point `p_link` fixed on `link` (given in the link frame).
void point_jacobian(const Model& model, const KinematicsData& data, int link,
                    const Eigen::Vector3d& p_link, Jacobian& J);

/// Same, with the point given in the root frame (it moves with `link`).
void point_jacobian_in_root(const Model& model, const KinematicsData& data, int link,
                            const Eigen::Vector3d& p_root, Jacobian& J);

/// Collision capsule `index` of model.capsules(), in the root frame.
[[nodiscard]] Capsule capsule_in_root(const Model& model, const KinematicsData& data, int index);

}  // namespace apple::robot
