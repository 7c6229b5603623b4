#pragma once
// The task definitions the paper's grasp intervals and obstacle avoidance need. All geometry is in
// the model's root frame (the truck base for the APPLE arm); points and axes on the robot are
// given in their link frame and move with it. Each task documents e, its allowed set, and units.

#include <Eigen/Core>

#include <string>
#include <variant>

#include "apple/control/task.hpp"
#include "apple/core/geometry.hpp"

namespace apple::control {

/// A point fixed on a link: `p_link` in the frame of link `link`.
struct LinkPoint {
  int link = -1;
  Eigen::Vector3d p_link = Eigen::Vector3d::Zero();
};

/// A unit direction fixed on a link (the palm's approach axis x, its vertical axis z, ...).
struct LinkAxis {
  int link = -1;
  Eigen::Vector3d u_link = Eigen::Vector3d::UnitX();
};

/// A sphere fixed on a link.
struct LinkSphere {
  int link = -1;
  Eigen::Vector3d center_link = Eigen::Vector3d::Zero();
  double radius = 0.0;
};

/// Position of a point: e = p - target (3 rows, m), equality.
class PointPosition final : public Task {
 public:
  PointPosition(LinkPoint point, Eigen::Vector3d target) : point_(point), target_(std::move(target)) {}
  void set_target(const Eigen::Vector3d& target) { target_ = target; }
  [[nodiscard]] int rows() const override { return 3; }
  void evaluate(const TaskContext& context, TaskRows& out) const override;
  [[nodiscard]] std::string name() const override { return "point position"; }

 private:
  LinkPoint point_;
  Eigen::Vector3d target_;
};

/// Orientation of a link frame: e = log(R_root_link · R_root_targetᵀ) (3 rows, rad), equality,
/// with the exact Jacobian J_l⁻¹(e) J_ω (not the small-error approximation J_ω).
class FrameOrientation final : public Task {
 public:
  FrameOrientation(int link, Eigen::Matrix3d R_root_target) : link_(link), R_root_target_(std::move(R_root_target)) {}
  [[nodiscard]] int rows() const override { return 3; }
  void evaluate(const TaskContext& context, TaskRows& out) const override;
  [[nodiscard]] std::string name() const override { return "frame orientation"; }

 private:
  int link_;
  Eigen::Matrix3d R_root_target_;
};

/// Posture: e = q - q_ref (dof rows, rad), equality. The usual last level, which resolves the
/// arm's redundancy towards a comfortable configuration.
class Posture final : public Task {
 public:
  explicit Posture(JointVector q_ref) : q_ref_(std::move(q_ref)) {}
  [[nodiscard]] int rows() const override { return static_cast<int>(q_ref_.size()); }
  void evaluate(const TaskContext& context, TaskRows& out) const override;
  void check_model(const robot::Model& model) const override;
  [[nodiscard]] std::string name() const override { return "posture"; }

 private:
  JointVector q_ref_;
};

enum class PlaneRelation {
  kOn,     // e = 0
  kAbove,  // e >= margin
  kBelow,  // e <= -margin
};

/// Point and plane: e = n·p - offset (1 row, m), the signed height above the plane.
class PointPlane final : public Task {
 public:
  PointPlane(LinkPoint point, Plane plane, PlaneRelation relation, double margin = 0.0)
      : point_(point), plane_(plane), relation_(relation), margin_(margin) {}
  [[nodiscard]] int rows() const override { return 1; }
  void evaluate(const TaskContext& context, TaskRows& out) const override;
  [[nodiscard]] std::string name() const override;

 private:
  LinkPoint point_;
  Plane plane_;
  PlaneRelation relation_;
  double margin_;
};

/// Point between two parallel planes normal to unit `normal`: e = normal·p (1 row, m) within
/// [lower, upper]. With the object axis as normal it bounds a grasp shell along the axis.
class PointBetweenPlanes final : public Task {
 public:
  PointBetweenPlanes(LinkPoint point, Eigen::Vector3d normal, double lower, double upper);
  [[nodiscard]] int rows() const override { return 1; }
  void evaluate(const TaskContext& context, TaskRows& out) const override;
  [[nodiscard]] std::string name() const override { return "point between planes"; }

 private:
  LinkPoint point_;
  Eigen::Vector3d normal_;
  double lower_;
  double upper_;
};

enum class CylinderRelation { kInside, kOutside };

/// Point and the infinite cylinder of `cylinder`'s axis and radius: e = ρ - r (1 row, m), the
/// distance to the axis minus the radius; inside e <= 0, outside e >= 0. An inside task with the
/// outer radius and an outside task with the inner one make the grasp shell.
class PointCylinder final : public Task {
 public:
  PointCylinder(LinkPoint point, Cylinder cylinder, CylinderRelation relation)
      : point_(point), cylinder_(cylinder), relation_(relation) {}
  [[nodiscard]] int rows() const override { return 1; }
  void evaluate(const TaskContext& context, TaskRows& out) const override;
  [[nodiscard]] std::string name() const override;

 private:
  LinkPoint point_;
  Cylinder cylinder_;
  CylinderRelation relation_;
};

enum class SphereRelation { kInside, kOutside };

/// Point and sphere: e = |p - c| - r (1 row, m); inside e <= 0, outside e >= 0. Two of these make
/// the shell of a sphere grasp interval. At the centre the gradient direction is +z.
class PointSphere final : public Task {
 public:
  PointSphere(LinkPoint point, Sphere sphere, SphereRelation relation)
      : point_(point), sphere_(sphere), relation_(relation) {}
  [[nodiscard]] int rows() const override { return 1; }
  void evaluate(const TaskContext& context, TaskRows& out) const override;
  [[nodiscard]] std::string name() const override;

 private:
  LinkPoint point_;
  Sphere sphere_;
  SphereRelation relation_;
};

/// A link axis u inside the cone of `half_angle` around the fixed unit axis c:
/// e = u·c (1 row, cosine) >= cos(half_angle). The gradient vanishes only at u = -c.
class AxisInCone final : public Task {
 public:
  AxisInCone(LinkAxis axis, Eigen::Vector3d cone_axis, double half_angle);
  [[nodiscard]] int rows() const override { return 1; }
  void evaluate(const TaskContext& context, TaskRows& out) const override;
  [[nodiscard]] std::string name() const override { return "axis in cone"; }

 private:
  LinkAxis axis_;
  Eigen::Vector3d cone_axis_;
  double cos_half_angle_;
};

/// A link axis u inside the cone of `half_angle` around the direction c(p) from a link point p
/// straight towards a fixed line (perpendicular to it): the paper's approach-axis cone, whose axis
/// is "the normal connecting axis a and point o". e = u·c(p) (1 row) >= cos(half_angle); the
/// Jacobian includes how c turns as p moves.
class AxisTowardsLine final : public Task {
 public:
  AxisTowardsLine(LinkAxis axis, LinkPoint point, Line line, double half_angle);
  [[nodiscard]] int rows() const override { return 1; }
  void evaluate(const TaskContext& context, TaskRows& out) const override;
  [[nodiscard]] std::string name() const override { return "axis towards line"; }

 private:
  LinkAxis axis_;
  LinkPoint point_;
  Line line_;
  double cos_half_angle_;
};

/// A link axis u inside the cone of `half_angle` around the direction c(p) from a link point p to a
/// fixed point s (a sphere's centre): e = u·c(p) (1 row) >= cos(half_angle), c = (s - p)/|s - p|.
class AxisTowardsPoint final : public Task {
 public:
  AxisTowardsPoint(LinkAxis axis, LinkPoint point, Eigen::Vector3d target, double half_angle);
  [[nodiscard]] int rows() const override { return 1; }
  void evaluate(const TaskContext& context, TaskRows& out) const override;
  [[nodiscard]] std::string name() const override { return "axis towards point"; }

 private:
  LinkAxis axis_;
  LinkPoint point_;
  Eigen::Vector3d target_;
  double cos_half_angle_;
};

/// The line through link point p along link axis u coplanar with a fixed line (l0, w):
/// e = (u × w)·(p - l0) (1 row, m), equality 0.
class AxisCoplanarWithLine final : public Task {
 public:
  AxisCoplanarWithLine(LinkAxis axis, LinkPoint point, Line line) : axis_(axis), point_(point), line_(line) {}
  [[nodiscard]] int rows() const override { return 1; }
  void evaluate(const TaskContext& context, TaskRows& out) const override;
  [[nodiscard]] std::string name() const override { return "axis coplanar with line"; }

 private:
  LinkAxis axis_;
  LinkPoint point_;
  Line line_;
};

/// A primitive on the robot: a point, a sphere, one of the model's collision capsules (index into
/// robot::Model::capsules()), or a capsule fixed on a link that the model does not carry (a held
/// object).
struct ModelCapsule {
  int index = -1;
};
using RobotPrimitive = std::variant<LinkPoint, LinkSphere, ModelCapsule, robot::LinkCapsule>;
/// A fixed obstacle, in the root frame.
using Obstacle = std::variant<Plane, Sphere, Capsule, Box>;

/// Keeps a robot primitive at least `min_distance` from an obstacle: e = signed distance (1 row, m)
/// >= min_distance. Supported pairs: point–plane, sphere–{plane, sphere, capsule, box},
/// capsule–{plane, sphere, capsule}; the constructor throws std::invalid_argument for the others.
/// J = nᵀ J_v(witness point on the robot), by the envelope theorem.
class ObstacleDistance final : public Task {
 public:
  ObstacleDistance(RobotPrimitive robot, Obstacle obstacle, double min_distance);
  void set_obstacle(const Obstacle& obstacle);
  [[nodiscard]] int rows() const override { return 1; }
  void evaluate(const TaskContext& context, TaskRows& out) const override;
  /// "obstacle distance (capsule 8 to box)", "obstacle distance (sphere on link 9 to capsule)".
  [[nodiscard]] std::string name() const override;

 private:
  RobotPrimitive robot_;
  Obstacle obstacle_;
  double min_distance_;
};

/// A capsule moving with the robot: one of the model's, or one fixed on a link that the model does
/// not carry (a held object).
using RobotCapsule = std::variant<ModelCapsule, robot::LinkCapsule>;

/// Keeps two capsules on the robot at least `min_distance` apart (self-collision, or a held object
/// against the arm's links): e = signed distance (1 row, m) >= min_distance,
/// J = nᵀ (J_v,a(p_a) - J_v,b(p_b)).
class CapsuleSeparation final : public Task {
 public:
  CapsuleSeparation(RobotCapsule a, RobotCapsule b, double min_distance) : a_(a), b_(b), min_distance_(min_distance) {}
  [[nodiscard]] int rows() const override { return 1; }
  void evaluate(const TaskContext& context, TaskRows& out) const override;
  [[nodiscard]] std::string name() const override { return "capsule separation"; }

 private:
  RobotCapsule a_, b_;
  double min_distance_;
};

/// Joint position limits as velocity bounds that tighten near the limit: inside
/// [lower + margin, upper - margin] a joint may approach a limit at most at gain × (distance to the
/// margin), so it slows exponentially and stops at the margin; outside, it is pulled back. Clipped
/// to the velocity limits, and never lets a step of dt cross a limit.
class JointPositionLimits final : public JointVelocityBounds {
 public:
  explicit JointPositionLimits(double margin = 0.05, double gain = 10.0) : margin_(margin), gain_(gain) {}
  void evaluate(const TaskContext& context, double dt, Eigen::Ref<Eigen::VectorXd> lower,
                Eigen::Ref<Eigen::VectorXd> upper) const override;
  [[nodiscard]] std::string name() const override { return "joint position limits"; }

 private:
  double margin_;  // rad
  double gain_;    // 1/s
};

/// Joint velocity limits of the model, scaled by `scale` in (0, 1].
class JointVelocityLimits final : public JointVelocityBounds {
 public:
  explicit JointVelocityLimits(double scale = 1.0) : scale_(scale) {}
  void evaluate(const TaskContext& context, double dt, Eigen::Ref<Eigen::VectorXd> lower,
                Eigen::Ref<Eigen::VectorXd> upper) const override;
  [[nodiscard]] std::string name() const override { return "joint velocity limits"; }

 private:
  double scale_;
};

}  // namespace apple::control
