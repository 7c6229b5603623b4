#pragma once
// Grasp intervals (section III-B of the paper): instead of one gripper pose, a region of palm poses
// from which the underactuated Velvet Fingers grasp an object robustly. Each interval is plain data
// (so it can be checked, logged and drawn) and becomes a handful of control tasks, returned as a
// control::TaskStack value (grasp knows tasks, not the controller), which leave the arm's redundancy
// free for obstacle avoidance and posture.
//
// All geometry is in the controller's root frame (the truck base). The palm frame convention is the
// gripper's: x is the approach axis, z the vertical axis (see Palm).

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cmath>
#include <numbers>
#include <optional>
#include <variant>
#include <string>
#include <vector>

#include "apple/control/task_stack.hpp"
#include "apple/core/fields.hpp"
#include "apple/core/geometry.hpp"

namespace apple::grasp {

/// The palm of the gripper: its link in the model and its axes in the palm frame.
struct Palm {
  int link = -1;
  Eigen::Vector3d approach_axis = Eigen::Vector3d::UnitX();
  Eigen::Vector3d vertical_axis = Eigen::Vector3d::UnitZ();
};

/// An angular sector around an object's axis: the side the palm may approach from. `direction` is
/// perpendicular to the axis and points from the axis into the allowed side.
struct Sector {
  Eigen::Vector3d direction = Eigen::Vector3d::UnitX();
  double half_angle = 0.5 * 1.5707963267948966;  // rad, in (0, pi/2]
};

template <typename V>
void visit_fields(V& v, Sector& s) {
  v.field("direction", s.direction, "unit, from the object's axis into the allowed side (perpendicular to the axis)",
          Check{[](const Eigen::Vector3d& d) { return std::abs(d.norm() - 1.0) <= 1e-3; }, "a unit vector (|norm - 1| <= 1e-3)"});
  v.field("half_angle", s.half_angle, "rad, half width of the sector", Positive{}, Range{0.0, std::numbers::pi / 2});
}

/// The palm-origin shell of an upright cylinder (the paper's Fig. 2), optionally truncated to a
/// sector (Fig. 3). Defaults are the APPLE demo's (shared/FACTS.md).
struct CylinderIntervalConfig {
  double sigma_factor = 3.0;   // inner radius = sigma_factor * sqrt(λ₂) + clearance
  double clearance = 0.07;     // m
  double shell_width = 0.04;   // m, outer radius - inner radius
  double low_fraction = 0.3;   // bounding planes along the axis, as fractions of the height
  double high_fraction = 0.7;
  double approach_half_angle = 0.05;  // rad: approach axis around the normal from o to the axis
  double vertical_half_angle = 0.05;  // rad: vertical axis around the object axis
  std::optional<Sector> sector{};     // none: all round (the initializer keeps designated initializers warning-free)
};

template <typename V>
void visit_fields(V& v, CylinderIntervalConfig& c) {
  v.field("sigma_factor", c.sigma_factor, "inner radius = sigma_factor * sqrt(lambda2) + clearance", NonNegative{});
  v.field("clearance", c.clearance, "m, added to the inner radius", NonNegative{});
  v.field("shell_width", c.shell_width, "m, outer radius - inner radius", Positive{});
  v.field("low_fraction", c.low_fraction, "lower bounding plane along the axis, as a fraction of the height", Range{0.0, 1.0});
  v.field("high_fraction", c.high_fraction, "upper bounding plane along the axis, as a fraction of the height", Range{0.0, 1.0});
  v.field("approach_half_angle", c.approach_half_angle, "rad, approach axis around the normal from the palm to the axis",
          Positive{}, Range{0.0, std::numbers::pi});
  v.field("vertical_half_angle", c.vertical_half_angle, "rad, vertical axis around the object axis", Positive{},
          Range{0.0, std::numbers::pi});
  v.field("sector", c.sector, "the side the palm may approach from; null: all round");
  v.check(c.low_fraction < c.high_fraction, "low_fraction < high_fraction");
}

struct CylinderInterval {
  Cylinder object;             // base, unit axis (pointing up the object), radius, height
  double inner_radius = 0.0;   // m, palm origin distance from the axis
  double outer_radius = 0.0;
  double axial_low = 0.0;      // m, palm origin along the axis, measured from the base
  double axial_high = 0.0;
  double approach_half_angle = 0.0;
  double vertical_half_angle = 0.0;
  std::optional<Sector> sector;
};

/// `lateral_variance` is λ₂, the second eigenvalue of the object points' covariance (m²). Throws
/// std::invalid_argument naming the value when the object or the configuration is degenerate
/// (non-unit axis, non-positive height, inverted fractions, a sector of zero width).
[[nodiscard]] CylinderInterval make_cylinder_interval(const Cylinder& object, double lateral_variance,
                                                      const CylinderIntervalConfig& config = {});

/// The palm-origin shell around a sphere (a ball or a round fruit), approach axis towards the centre.
struct SphereInterval {
  Sphere object;
  double inner_radius = 0.0;  // m, palm origin distance from the centre
  double outer_radius = 0.0;
  double approach_half_angle = 0.05;
};

/// A box grasped across two opposite faces: the palm origin in a slab in front of face `face_axis`
/// (0, 1, 2 for the box's x, y, z; approached against that axis' + side), centred over the face,
/// the approach axis against the face normal, the vertical axis along box axis `vertical_box_axis`.
struct BoxInterval {
  Box object;
  int face_axis = 0;
  int vertical_box_axis = 2;
  double near = 0.0;           // m, palm origin distance in front of the face
  double far = 0.0;
  double lateral_slack = 0.0;  // m, palm origin offset allowed from the face centre, each way
  double approach_half_angle = 0.05;
  double vertical_half_angle = 0.05;
};

/// Putting a held object down: its base point (fixed on the palm, measured when it was grasped)
/// inside a small vertical cylinder above a slot, between `low` and `high` above the slot's
/// surface, and its axis (fixed on the palm) within `vertical_half_angle` of vertical.
struct PlacementInterval {
  Eigen::Vector3d slot = Eigen::Vector3d::Zero();  // root frame, on the surface
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  double radius = 0.01;  // m
  double low = 0.005;    // m
  double high = 0.03;    // m
  double vertical_half_angle = 0.05;
  Eigen::Vector3d object_base_in_palm = Eigen::Vector3d::Zero();
  Eigen::Vector3d object_axis_in_palm = Eigen::Vector3d::UnitZ();
};

using Interval = std::variant<CylinderInterval, SphereInterval, BoxInterval, PlacementInterval>;

/// Which constraint of an interval a pose violates most, and by how much.
struct Membership {
  bool inside = false;
  double worst_margin = 0.0;  // m or rad; >= 0 inside, < 0 outside: the most violated constraint
  const char* worst = "";     // its name (static text: checking allocates nothing)
};

/// Whether the palm pose T_root_palm lies in the interval.
[[nodiscard]] Membership check(const Interval& interval, const Palm& palm, const Eigen::Isometry3d& T_root_palm);

/// How far inside its own interval the controller aims, so exponential convergence ends inside.
struct Aim {
  double inside = 0.004;       // m
  double inside_angle = 0.01;  // rad
};

template <typename V>
void visit_fields(V& v, Aim& a) {
  v.field("inside", a.inside, "m, how far inside its interval the controller aims", NonNegative{});
  v.field("inside_angle", a.inside_angle, "rad, how far inside its angular limits the controller aims", NonNegative{});
}

/// The interval's tasks at `level`, all with `dynamics`.
[[nodiscard]] control::TaskStack interval_tasks(const Interval& interval, const Palm& palm, int level,
                                                const control::TaskDynamics& dynamics, const Aim& aim = {});

}  // namespace apple::grasp
