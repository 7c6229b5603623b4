#pragma once
// robot::Model: an immutable kinematic tree loaded once from URDF. Links are numbered in
// depth-first order from the root, so a parent always comes before its children; actuated joints
// are numbered in the same order (the arm chain's joint 1 is index 0).

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cassert>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "apple/core/joint_vector.hpp"

namespace apple::robot {

/// Geometric Jacobian (6 x dof): rows 0-2 linear velocity, rows 3-5 angular velocity, both in the
/// model's root frame.
using Jacobian = Eigen::Matrix<double, 6, Eigen::Dynamic, 0, 6, kMaxDof>;

/// A URDF that cannot be used: malformed, incomplete or with invalid values.
class ModelError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class JointType { kFixed, kRevolute, kPrismatic };

struct JointLimits {
  double lower = 0.0;     // rad or m
  double upper = 0.0;     // rad or m
  double velocity = 0.0;  // rad/s or m/s
  double effort = 0.0;    // N m or N
};

struct Link {
  std::string name;
  int parent = -1;                                            // -1 for the root
  std::string joint_name;                                     // the joint from the parent
  JointType joint_type = JointType::kFixed;
  Eigen::Isometry3d T_parent_joint = Eigen::Isometry3d::Identity();  // URDF <origin>
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();            // unit, in the joint frame
  int joint_index = -1;                                       // -1 for fixed joints

  // Derived once at load time so forward kinematics can skip work:
  bool origin_rotates = true;  // T_parent_joint has a rotation part
  int unit_axis = -1;          // 0, 1, 2 when axis is +-x, +-y, +-z; -1 otherwise
  double unit_axis_sign = 1.0;
};

/// Collision capsule fixed on a link: segment a–b in the link frame, radius in m.
struct LinkCapsule {
  int link = -1;
  Eigen::Vector3d a_link = Eigen::Vector3d::Zero();
  Eigen::Vector3d b_link = Eigen::Vector3d::Zero();
  double radius = 0.0;
};

struct ModelOptions {
  /// When not empty, the actuated joints must be exactly these, in this order.
  std::vector<std::string> expected_joints;
};

class Model {
 public:
  /// Throws ModelError naming the file and the element when the URDF cannot be parsed, has a NaN,
  /// infinite or inverted limit, a zero axis, more than kMaxDof actuated joints, or does not match
  /// `options.expected_joints`. Never returns a partial model.
  [[nodiscard]] static Model from_urdf_file(const std::filesystem::path& path,
                                            const ModelOptions& options = {});
  /// `source_name` stands in for the file name in error messages.
  [[nodiscard]] static Model from_urdf_string(const std::string& xml, const std::string& source_name,
                                              const ModelOptions& options = {});

  [[nodiscard]] const std::string& name() const { return name_; }
  [[nodiscard]] int dof() const { return static_cast<int>(joint_links_.size()); }
  [[nodiscard]] int num_links() const { return static_cast<int>(links_.size()); }
  /// 0 <= index < num_links() (asserted).
  [[nodiscard]] const Link& link(int index) const noexcept {
    assert(index >= 0 && index < num_links());
    return links_[static_cast<std::size_t>(index)];
  }
  [[nodiscard]] const std::vector<Link>& links() const { return links_; }

  /// Index of the link (frame) called `name`; throws ModelError naming it when there is none.
  [[nodiscard]] int link_index(std::string_view name) const;
  [[nodiscard]] std::optional<int> find_link(std::string_view name) const;

  /// Link index that actuated joint `joint` moves; 0 <= joint < dof() (asserted).
  [[nodiscard]] int joint_link(int joint) const noexcept {
    assert(joint >= 0 && joint < dof());
    return joint_links_[static_cast<std::size_t>(joint)];
  }
  [[nodiscard]] const std::string& joint_name(int joint) const;
  /// 0 <= joint < dof() (asserted).
  [[nodiscard]] const JointLimits& limits(int joint) const noexcept {
    assert(joint >= 0 && joint < dof());
    return limits_[static_cast<std::size_t>(joint)];
  }
  [[nodiscard]] JointVector lower_limits() const;
  [[nodiscard]] JointVector upper_limits() const;
  [[nodiscard]] JointVector velocity_limits() const;

  /// True when actuated joint `joint` is an ancestor of (or the joint of) link `link`.
  [[nodiscard]] bool joint_moves_link(int joint, int link) const {
    return (ancestor_joint_mask_[static_cast<std::size_t>(link)] >> joint) & 1U;
  }
  /// Bit j set when actuated joint j moves link `link`.
  [[nodiscard]] unsigned ancestor_joint_mask(int link) const {
    return ancestor_joint_mask_[static_cast<std::size_t>(link)];
  }

  [[nodiscard]] const std::vector<LinkCapsule>& capsules() const { return capsules_; }

 private:
  Model() = default;
  friend class ModelBuilder;

  std::string name_;
  std::vector<Link> links_;
  std::vector<int> joint_links_;
  std::vector<JointLimits> limits_;
  std::vector<unsigned> ancestor_joint_mask_;
  std::vector<LinkCapsule> capsules_;
};

/// Indices into model.capsules() of the capsules on `links`, in the order of `links` (a catalogue's
/// capsule group). Throws ModelError naming a link the model does not have or one without a capsule.
[[nodiscard]] std::vector<int> capsules_on_links(const Model& model, const std::vector<std::string>& links);

}  // namespace apple::robot
