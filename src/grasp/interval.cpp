#include "apple/grasp/interval.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "apple/control/task_library.hpp"

namespace apple::grasp {
namespace {

using control::LinkAxis;
using control::LinkPoint;

/// The two inward normals of the planes through the axis that bound a sector.
std::pair<Eigen::Vector3d, Eigen::Vector3d> sector_normals(const Sector& sector, const Eigen::Vector3d& axis) {
  const Eigen::Vector3d d = (sector.direction - sector.direction.dot(axis) * axis).normalized();
  const Eigen::Vector3d t = axis.cross(d);
  const double s = std::sin(sector.half_angle), c = std::cos(sector.half_angle);
  return {s * d - c * t, s * d + c * t};
}

double angle_between(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(a.dot(b), -1.0, 1.0));
}

/// Collects named margins (>= 0 when met) and keeps the worst.
class Margins {
 public:
  void add(double margin, const char* name) {
    if (margin < worst_.worst_margin || worst_.worst[0] == '\0') {
      worst_.worst_margin = margin;
      worst_.worst = name;
    }
  }
  Membership result() {
    worst_.inside = worst_.worst_margin >= 0.0;
    return worst_;
  }

 private:
  Membership worst_;
};

Membership check_cylinder(const CylinderInterval& interval, const Palm& palm, const Eigen::Isometry3d& T) {
  const Eigen::Vector3d& a = interval.object.axis;
  const Eigen::Vector3d d = T.translation() - interval.object.base;
  const Eigen::Vector3d radial = d - d.dot(a) * a;
  const double rho = radial.norm();
  Margins margins;
  margins.add(rho - interval.inner_radius, "outside inner radius");
  margins.add(interval.outer_radius - rho, "inside outer radius");
  margins.add(d.dot(a) - interval.axial_low, "above lower plane");
  margins.add(interval.axial_high - d.dot(a), "below upper plane");
  const Eigen::Vector3d towards_axis = rho > 1e-9 ? Eigen::Vector3d(-radial / rho) : a.unitOrthogonal();
  margins.add(interval.approach_half_angle - angle_between(T.linear() * palm.approach_axis, towards_axis), "approach cone");
  margins.add(interval.vertical_half_angle - angle_between(T.linear() * palm.vertical_axis, a), "vertical cone");
  if (interval.sector) {
    const auto [n1, n2] = sector_normals(*interval.sector, a);
    margins.add(n1.dot(d), "sector side 1");
    margins.add(n2.dot(d), "sector side 2");
  }
  return margins.result();
}

Membership check_sphere(const SphereInterval& interval, const Palm& palm, const Eigen::Isometry3d& T) {
  const Eigen::Vector3d to_centre = interval.object.center - T.translation();
  const double distance = to_centre.norm();
  Margins margins;
  margins.add(distance - interval.inner_radius, "outside inner sphere");
  margins.add(interval.outer_radius - distance, "inside outer sphere");
  margins.add(interval.approach_half_angle - angle_between(T.linear() * palm.approach_axis, to_centre / distance),
              "approach cone");
  return margins.result();
}

/// Box face frame: outward normal n of the approached face, the two in-face axes, and the face centre.
struct Face {
  Eigen::Vector3d normal, vertical, lateral, centre;
  double vertical_half, lateral_half;
};

Face face_of(const BoxInterval& interval) {
  const auto& R = interval.object.T_frame_box.linear();
  const int k = interval.face_axis;
  const int v = interval.vertical_box_axis;
  const int l = 3 - k - v;
  return {.normal = R.col(k),
          .vertical = R.col(v),
          .lateral = R.col(l),
          .centre = interval.object.T_frame_box.translation() + interval.object.half_extents[k] * R.col(k),
          .vertical_half = interval.object.half_extents[v],
          .lateral_half = interval.object.half_extents[l]};
}

Membership check_box(const BoxInterval& interval, const Palm& palm, const Eigen::Isometry3d& T) {
  const Face face = face_of(interval);
  const Eigen::Vector3d d = T.translation() - face.centre;
  Margins margins;
  margins.add(face.normal.dot(d) - interval.near, "beyond near slab side");
  margins.add(interval.far - face.normal.dot(d), "within far slab side");
  margins.add(interval.lateral_slack - std::abs(face.lateral.dot(d)), "lateral offset");
  margins.add(interval.lateral_slack - std::abs(face.vertical.dot(d)), "vertical offset");
  margins.add(interval.approach_half_angle - angle_between(T.linear() * palm.approach_axis, -face.normal), "approach cone");
  margins.add(interval.vertical_half_angle - angle_between(T.linear() * palm.vertical_axis, face.vertical), "vertical cone");
  return margins.result();
}

Membership check_placement(const PlacementInterval& interval, const Eigen::Isometry3d& T) {
  const Eigen::Vector3d d = T * interval.object_base_in_palm - interval.slot;
  const double height = d.dot(interval.up);
  Margins margins;
  margins.add(interval.radius - (d - height * interval.up).norm(), "base over slot");
  margins.add(height - interval.low, "base above low");
  margins.add(interval.high - height, "base below high");
  margins.add(interval.vertical_half_angle - angle_between(T.linear() * interval.object_axis_in_palm, interval.up),
              "object vertical");
  return margins.result();
}

}  // namespace

CylinderInterval make_cylinder_interval(const Cylinder& object, double lateral_variance,
                                        const CylinderIntervalConfig& config) {
  if (std::abs(object.axis.norm() - 1.0) > 1e-6) throw std::invalid_argument("make_cylinder_interval: object axis is not a unit vector");
  if (!(object.height > 0.0)) {
    throw std::invalid_argument("make_cylinder_interval: object height " + std::to_string(object.height) + " m is not positive");
  }
  if (!(lateral_variance >= 0.0) || !std::isfinite(lateral_variance)) {
    throw std::invalid_argument("make_cylinder_interval: lateral variance " + std::to_string(lateral_variance) + " m^2 is invalid");
  }
  if (!(0.0 <= config.low_fraction && config.low_fraction < config.high_fraction && config.high_fraction <= 1.0)) {
    throw std::invalid_argument("make_cylinder_interval: need 0 <= low_fraction < high_fraction <= 1");
  }
  if (!(config.shell_width > 0.0)) throw std::invalid_argument("make_cylinder_interval: shell_width must be positive");
  if (config.sector && !(config.sector->half_angle > 0.0 && config.sector->half_angle <= M_PI / 2)) {
    throw std::invalid_argument("make_cylinder_interval: sector half angle " + std::to_string(config.sector->half_angle) +
                                " rad is not in (0, pi/2]");
  }
  CylinderInterval interval;
  interval.object = object;
  interval.inner_radius = config.sigma_factor * std::sqrt(lateral_variance) + config.clearance;
  interval.outer_radius = interval.inner_radius + config.shell_width;
  interval.axial_low = config.low_fraction * object.height;
  interval.axial_high = config.high_fraction * object.height;
  interval.approach_half_angle = config.approach_half_angle;
  interval.vertical_half_angle = config.vertical_half_angle;
  interval.sector = config.sector;
  return interval;
}

Membership check(const Interval& interval, const Palm& palm, const Eigen::Isometry3d& T_root_palm) {
  return std::visit(
      [&](const auto& i) -> Membership {
        using T = std::decay_t<decltype(i)>;
        if constexpr (std::is_same_v<T, CylinderInterval>) return check_cylinder(i, palm, T_root_palm);
        else if constexpr (std::is_same_v<T, SphereInterval>) return check_sphere(i, palm, T_root_palm);
        else if constexpr (std::is_same_v<T, BoxInterval>) return check_box(i, palm, T_root_palm);
        else return check_placement(i, T_root_palm);
      },
      interval);
}

namespace {

struct TaskAdder {
  const Palm& palm;
  int level;
  const control::TaskDynamics& dynamics;
  const Aim& aim;
  control::TaskStack stack;

  template <typename TaskType, typename... Args>
  void add(Args&&... args) {
    stack.add(std::make_unique<TaskType>(std::forward<Args>(args)...), level, dynamics);
  }
  [[nodiscard]] LinkPoint origin() const { return {palm.link, Eigen::Vector3d::Zero()}; }
  [[nodiscard]] LinkAxis approach() const { return {palm.link, palm.approach_axis}; }
  [[nodiscard]] LinkAxis vertical() const { return {palm.link, palm.vertical_axis}; }

  void operator()(const CylinderInterval& i) {
    using control::CylinderRelation;
    Cylinder inner = i.object, outer = i.object;
    inner.radius = i.inner_radius + aim.inside;
    outer.radius = i.outer_radius - aim.inside;
    const double base_offset = i.object.axis.dot(i.object.base);
    add<control::PointCylinder>(origin(), inner, CylinderRelation::kOutside);
    add<control::PointCylinder>(origin(), outer, CylinderRelation::kInside);
    add<control::PointBetweenPlanes>(origin(), i.object.axis, base_offset + i.axial_low + aim.inside,
                                     base_offset + i.axial_high - aim.inside);
    add<control::AxisTowardsLine>(approach(), origin(), Line{i.object.base, i.object.axis},
                                  i.approach_half_angle - aim.inside_angle);
    add<control::AxisInCone>(vertical(), i.object.axis, i.vertical_half_angle - aim.inside_angle);
    if (i.sector) {
      const auto [n1, n2] = sector_normals(*i.sector, i.object.axis);
      add<control::PointPlane>(origin(), Plane::through(i.object.base, n1), control::PlaneRelation::kAbove, aim.inside);
      add<control::PointPlane>(origin(), Plane::through(i.object.base, n2), control::PlaneRelation::kAbove, aim.inside);
    }
  }

  void operator()(const SphereInterval& i) {
    using control::SphereRelation;
    add<control::PointSphere>(origin(), Sphere{i.object.center, i.inner_radius + aim.inside}, SphereRelation::kOutside);
    add<control::PointSphere>(origin(), Sphere{i.object.center, i.outer_radius - aim.inside}, SphereRelation::kInside);
    add<control::AxisTowardsPoint>(approach(), origin(), i.object.center, i.approach_half_angle - aim.inside_angle);
  }

  void operator()(const BoxInterval& i) {
    const Face face = face_of(i);
    const double slack = std::max(0.0, i.lateral_slack - aim.inside);
    add<control::PointBetweenPlanes>(origin(), face.normal, face.normal.dot(face.centre) + i.near + aim.inside,
                                     face.normal.dot(face.centre) + i.far - aim.inside);
    add<control::PointBetweenPlanes>(origin(), face.lateral, face.lateral.dot(face.centre) - slack,
                                     face.lateral.dot(face.centre) + slack);
    add<control::PointBetweenPlanes>(origin(), face.vertical, face.vertical.dot(face.centre) - slack,
                                     face.vertical.dot(face.centre) + slack);
    add<control::AxisInCone>(approach(), -face.normal, i.approach_half_angle - aim.inside_angle);
    add<control::AxisInCone>(vertical(), face.vertical, i.vertical_half_angle - aim.inside_angle);
  }

  void operator()(const PlacementInterval& i) {
    const LinkPoint base{palm.link, i.object_base_in_palm};
    const Cylinder slot_axis{.base = i.slot, .axis = i.up, .radius = std::max(0.0, i.radius - aim.inside), .height = 0.0};
    add<control::PointCylinder>(base, slot_axis, control::CylinderRelation::kInside);
    add<control::PointBetweenPlanes>(base, i.up, i.up.dot(i.slot) + i.low + aim.inside, i.up.dot(i.slot) + i.high - aim.inside);
    add<control::AxisInCone>(LinkAxis{palm.link, i.object_axis_in_palm}, i.up, i.vertical_half_angle - aim.inside_angle);
  }
};

}  // namespace

control::TaskStack interval_tasks(const Interval& interval, const Palm& palm, int level, const control::TaskDynamics& dynamics,
                                  const Aim& aim) {
  TaskAdder adder{palm, level, dynamics, aim, {}};
  std::visit(adder, interval);
  return std::move(adder.stack);
}

}  // namespace apple::grasp
