#pragma once
// Geometric primitives, all expressed in one common frame (usually the world or the arm base).
// Plain aggregates: build them with designated initialisers, e.g. Sphere{.center = c, .radius = 0.05}.
// Directions and normals are unit vectors; the constructors of the distance functions assume so.

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace apple {

using Vec3 = Eigen::Vector3d;
using Vector6 = Eigen::Matrix<double, 6, 1>;

struct Point {
  Vec3 position = Vec3::Zero();
};

/// Infinite line through `point` along unit `direction`.
struct Line {
  Vec3 point = Vec3::Zero();
  Vec3 direction = Vec3::UnitZ();
};

/// Plane {x : normal·x = offset}; the side normal points to is "above" (positive distance).
struct Plane {
  Vec3 normal = Vec3::UnitZ();
  double offset = 0.0;  // m

  [[nodiscard]] static Plane through(const Vec3& point, const Vec3& unit_normal) {
    return {.normal = unit_normal, .offset = unit_normal.dot(point)};
  }
  [[nodiscard]] double signed_distance(const Vec3& x) const { return normal.dot(x) - offset; }
};

struct Sphere {
  Vec3 center = Vec3::Zero();
  double radius = 0.0;  // m
};

/// All points within `radius` of the segment a–b.
struct Capsule {
  Vec3 a = Vec3::Zero();
  Vec3 b = Vec3::Zero();
  double radius = 0.0;  // m
};

/// Solid cylinder: the disc of `radius` at `base`, swept `height` along unit `axis`.
struct Cylinder {
  Vec3 base = Vec3::Zero();
  Vec3 axis = Vec3::UnitZ();
  double radius = 0.0;  // m
  double height = 0.0;  // m
};

/// Solid box of half-sizes `half_extents` along the axes of `T_frame_box`, centred at its origin.
struct Box {
  Eigen::Isometry3d T_frame_box = Eigen::Isometry3d::Identity();
  Vec3 half_extents = Vec3::Zero();  // m
};

/// Solid cone of directions (or of points) within `half_angle` of unit `axis` around `apex`.
struct Cone {
  Vec3 apex = Vec3::Zero();
  Vec3 axis = Vec3::UnitZ();
  double half_angle = 0.0;  // rad, in [0, pi/2)
};

}  // namespace apple
