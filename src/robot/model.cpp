#include "apple/robot/model.hpp"

#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

#include <cmath>
#include <fstream>
#include <sstream>

namespace apple::robot {
namespace {

/// Keeps what urdfdom reports through console_bridge while it parses, so our error names the
/// element it complained about instead of printing to the console.
class CapturedParserMessages final : public console_bridge::OutputHandler {
 public:
  CapturedParserMessages() { console_bridge::useOutputHandler(this); }
  ~CapturedParserMessages() override { console_bridge::restorePreviousOutputHandler(); }
  CapturedParserMessages(const CapturedParserMessages&) = delete;
  CapturedParserMessages& operator=(const CapturedParserMessages&) = delete;

  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN) messages += (messages.empty() ? "" : "; ") + text;
  }
  std::string messages;
};

Eigen::Isometry3d to_isometry(const urdf::Pose& pose) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Quaterniond(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z)
                   .normalized()
                   .toRotationMatrix();
  T.translation() = Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z);
  return T;
}

}  // namespace

/// Turns urdfdom's tree into our flat, validated model. Every check throws before the model is
/// handed out, so no caller ever sees a partial model.
class ModelBuilder {
 public:
  ModelBuilder(const urdf::ModelInterface& urdf, std::string source) : urdf_(urdf), source_(std::move(source)) {}

  Model build(const ModelOptions& options) {
    model_.name_ = urdf_.getName();
    const auto root = urdf_.getRoot();
    if (!root) fail("the model has no root link");
    add_link(*root, -1);
    check_expected_joints(options);
    return std::move(model_);
  }

 private:
  [[noreturn]] void fail(const std::string& what) const { throw ModelError(source_ + ": " + what); }

  void add_link(const urdf::Link& urdf_link, int parent) {
    const int index = model_.num_links();
    Link link;
    link.name = urdf_link.name;
    link.parent = parent;
    unsigned mask = parent >= 0 ? model_.ancestor_joint_mask_[static_cast<std::size_t>(parent)] : 0U;

    if (const auto& joint = urdf_link.parent_joint) {
      link.joint_name = joint->name;
      link.T_parent_joint = to_isometry(joint->parent_to_joint_origin_transform);
      if (!link.T_parent_joint.matrix().allFinite()) fail("joint '" + joint->name + "': origin is not finite");
      link.origin_rotates = !link.T_parent_joint.linear().isIdentity(1e-15);
      switch (joint->type) {
        case urdf::Joint::FIXED: break;
        case urdf::Joint::REVOLUTE:
        case urdf::Joint::CONTINUOUS: link.joint_type = JointType::kRevolute; break;
        case urdf::Joint::PRISMATIC: link.joint_type = JointType::kPrismatic; break;
        default: fail("joint '" + joint->name + "': only fixed, revolute, continuous and prismatic joints are supported");
      }
      if (link.joint_type != JointType::kFixed) {
        link.joint_index = model_.dof();
        if (link.joint_index >= kMaxDof) {
          fail("joint '" + joint->name + "': more than " + std::to_string(kMaxDof) + " actuated joints");
        }
        link.axis = Eigen::Vector3d(joint->axis.x, joint->axis.y, joint->axis.z);
        if (!link.axis.allFinite() || link.axis.norm() < 1e-9) fail("joint '" + joint->name + "': axis is zero or not finite");
        link.axis.normalize();
        for (int k = 0; k < 3; ++k) {
          if (std::abs(std::abs(link.axis[k]) - 1.0) < 1e-12) {
            link.unit_axis = k;
            link.unit_axis_sign = link.axis[k] > 0.0 ? 1.0 : -1.0;
          }
        }
        model_.limits_.push_back(read_limits(*joint));
        model_.joint_links_.push_back(index);
        mask |= 1U << link.joint_index;
      }
    }
    model_.links_.push_back(std::move(link));
    model_.ancestor_joint_mask_.push_back(mask);
    add_capsules(urdf_link, index);

    for (const auto& child : urdf_link.child_links) add_link(*child, index);
  }

  JointLimits read_limits(const urdf::Joint& joint) const {
    const auto where = "joint '" + joint.name + "' <limit>";
    if (!joint.limits) fail(where + " is missing");
    JointLimits limits{.lower = joint.limits->lower,
                       .upper = joint.limits->upper,
                       .velocity = joint.limits->velocity,
                       .effort = joint.limits->effort};
    if (joint.type == urdf::Joint::CONTINUOUS) {
      limits.lower = -INFINITY;
      limits.upper = INFINITY;
    } else if (!std::isfinite(limits.lower) || !std::isfinite(limits.upper)) {
      fail(where + ": lower/upper are not finite");
    } else if (limits.lower > limits.upper) {
      fail(where + ": lower " + std::to_string(limits.lower) + " is above upper " + std::to_string(limits.upper));
    }
    if (!std::isfinite(limits.velocity) || limits.velocity <= 0.0) {
      fail(where + ": velocity " + std::to_string(limits.velocity) + " must be finite and positive");
    }
    if (!std::isfinite(limits.effort) || limits.effort < 0.0) {
      fail(where + ": effort " + std::to_string(limits.effort) + " must be finite and not negative");
    }
    return limits;
  }

  void add_capsules(const urdf::Link& urdf_link, int index) {
    for (const auto& collision : urdf_link.collision_array) {
      if (!collision || !collision->geometry || collision->geometry->type != urdf::Geometry::CYLINDER) continue;
      const auto& cylinder = static_cast<const urdf::Cylinder&>(*collision->geometry);
      if (!(cylinder.radius > 0.0) || !(cylinder.length >= 0.0)) {
        fail("link '" + urdf_link.name + "' <collision><cylinder>: radius and length must be positive");
      }
      const Eigen::Isometry3d T_link_cylinder = to_isometry(collision->origin);
      const Eigen::Vector3d half_axis = T_link_cylinder.linear().col(2) * (0.5 * cylinder.length);
      model_.capsules_.push_back({.link = index,
                                  .a_link = T_link_cylinder.translation() - half_axis,
                                  .b_link = T_link_cylinder.translation() + half_axis,
                                  .radius = cylinder.radius});
    }
  }

  void check_expected_joints(const ModelOptions& options) const {
    if (options.expected_joints.empty()) return;
    for (std::size_t i = 0; i < options.expected_joints.size(); ++i) {
      const auto& wanted = options.expected_joints[i];
      if (i >= static_cast<std::size_t>(model_.dof())) fail("missing joint '" + wanted + "'");
      const auto& actual = model_.joint_name(static_cast<int>(i));
      if (actual != wanted) {
        fail("actuated joint " + std::to_string(i + 1) + " is '" + actual + "', expected '" + wanted + "'");
      }
    }
    if (options.expected_joints.size() != static_cast<std::size_t>(model_.dof())) {
      fail("unexpected extra actuated joint '" + model_.joint_name(static_cast<int>(options.expected_joints.size())) + "'");
    }
  }

  const urdf::ModelInterface& urdf_;
  std::string source_;
  Model model_;
};

Model Model::from_urdf_string(const std::string& xml, const std::string& source_name,
                              const ModelOptions& options) {
  urdf::ModelInterfaceSharedPtr urdf;
  {
    CapturedParserMessages messages;
    urdf = urdf::parseURDF(xml);
    if (!urdf) {
      throw ModelError(source_name + ": malformed URDF" +
                       (messages.messages.empty() ? std::string() : ": " + messages.messages));
    }
  }
  return ModelBuilder(*urdf, source_name).build(options);
}

Model Model::from_urdf_file(const std::filesystem::path& path, const ModelOptions& options) {
  std::ifstream in(path);
  if (!in) throw ModelError(path.string() + ": cannot open URDF file");
  std::stringstream xml;
  xml << in.rdbuf();
  return from_urdf_string(xml.str(), path.string(), options);
}

std::optional<int> Model::find_link(std::string_view name) const {
  for (std::size_t i = 0; i < links_.size(); ++i) {
    if (links_[i].name == name) return static_cast<int>(i);
  }
  return std::nullopt;
}

int Model::link_index(std::string_view name) const {
  if (auto index = find_link(name)) return *index;
  throw ModelError("model '" + name_ + "': no link or frame named '" + std::string(name) + "'");
}

const std::string& Model::joint_name(int joint) const { return link(joint_link(joint)).joint_name; }

JointVector Model::lower_limits() const {
  JointVector q(dof());
  for (int i = 0; i < dof(); ++i) q[i] = limits(i).lower;
  return q;
}

JointVector Model::upper_limits() const {
  JointVector q(dof());
  for (int i = 0; i < dof(); ++i) q[i] = limits(i).upper;
  return q;
}

JointVector Model::velocity_limits() const {
  JointVector q(dof());
  for (int i = 0; i < dof(); ++i) q[i] = limits(i).velocity;
  return q;
}

std::vector<int> capsules_on_links(const Model& model, const std::vector<std::string>& links) {
  std::vector<int> indices;
  for (const std::string& name : links) {
    const int link = model.link_index(name);
    const std::size_t before = indices.size();
    for (std::size_t c = 0; c < model.capsules().size(); ++c) {
      if (model.capsules()[c].link == link) indices.push_back(static_cast<int>(c));
    }
    if (indices.size() == before) throw ModelError(model.name() + ": link '" + name + "' has no collision capsule");
  }
  return indices;
}

}  // namespace apple::robot
