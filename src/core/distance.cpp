#include "apple/core/distance.hpp"

#include <algorithm>
#include <cmath>

namespace apple {
namespace {

// Below this a length is rounding noise for inputs of metre scale: a direction computed from it
// would be arbitrary, so the deterministic fallback normal is used instead (m).
constexpr double kTinyLength = 1e-12;
constexpr double kTinyLengthSquared = kTinyLength * kTinyLength;  // m^2

// Two segments are treated as parallel when sin^2 of their angle is below this. The cross-term
// a*c - b^2 = a*c*sin^2 carries a relative rounding error of a few 1e-16, so 1e-14 is just above
// noise; treating a segment pair within 1e-7 rad of parallel as parallel moves its distance by at
// most 1e-7 * overlap length / 2.
constexpr double kParallelSineSquared = 1e-14;

double clamp01(double x) { return std::clamp(x, 0.0, 1.0); }

// Builds the result from "core" witnesses (the centre or segment point of A, the closest point of
// B's core), their signed distance along `unit_normal`, and the radii that inflate each core.
// Every distance here is of this form, so the envelope-theorem gradient is computed in one place:
// moving A moves core_a rigidly, so d value = normal·(δt + δθ × (core_a - ref_a)).
Distance inflated(const Vec3& core_a, const Vec3& core_b, double core_distance, double radius_a,
                  double radius_b, const Vec3& unit_normal, const Vec3& reference_a) {
  Distance result;
  result.value = core_distance - radius_a - radius_b;
  result.point_a = core_a - radius_a * unit_normal;
  result.point_b = core_b + radius_b * unit_normal;
  result.normal = unit_normal;
  result.gradient.head<3>() = unit_normal;
  result.gradient.tail<3>() = (core_a - reference_a).cross(unit_normal);
  return result;
}

// Normal for cores that touch (no direction between them): perpendicular to both segment directions
// when they span a plane (the direction of least penetration of crossing segments), else
// perpendicular to the longer one (a point on a segment, collinear segments), else +z (two
// points). The sign is arbitrary: every such direction is a valid way out.
Vec3 touching_normal(const Vec3& direction_a, const Vec3& direction_b) {
  const Vec3 cross = direction_a.cross(direction_b);
  const double length_product_squared = direction_a.squaredNorm() * direction_b.squaredNorm();
  if (length_product_squared > kTinyLengthSquared * kTinyLengthSquared &&
      cross.squaredNorm() > kParallelSineSquared * length_product_squared) {
    return cross.normalized();
  }
  const Vec3& longer =
      direction_a.squaredNorm() >= direction_b.squaredNorm() ? direction_a : direction_b;
  return longer.squaredNorm() > kTinyLengthSquared ? Vec3(longer.unitOrthogonal()) : Vec3::UnitZ();
}

struct SegmentClosestPoints {
  Vec3 on_p;  // closest point on segment p0–p1
  Vec3 on_q;  // closest point on segment q0–q1
};

// Closest points of segments P(s) = p0 + s u and Q(t) = q0 + t v, s, t in [0, 1]: the minimiser of
// the convex quadratic |P(s) - Q(t)|^2 over the unit square (Ericson, Real-Time Collision Detection,
// 5.1.9), with explicit branches for points and for parallel segments. Parallel segments whose
// projections overlap have a whole interval of minimisers; the middle of it is returned so the
// result is deterministic and symmetric.
SegmentClosestPoints closest_points(const Vec3& p0, const Vec3& p1, const Vec3& q0, const Vec3& q1) {
  const Vec3 u = p1 - p0;
  const Vec3 v = q1 - q0;
  const Vec3 w = p0 - q0;
  const double a = u.squaredNorm();
  const double b = u.dot(v);
  const double c = v.squaredNorm();
  const double d = u.dot(w);
  const double e = v.dot(w);

  double s = 0.0;
  double t = 0.0;
  if (a <= kTinyLengthSquared && c <= kTinyLengthSquared) {
    // Two points.
  } else if (a <= kTinyLengthSquared) {
    t = clamp01(e / c);
  } else if (c <= kTinyLengthSquared) {
    s = clamp01(-d / a);
  } else {
    const double denominator = a * c - b * b;  // a c sin^2(angle) >= 0
    if (denominator <= kParallelSineSquared * a * c) {
      // Q's endpoints in P's parameter; overlap of [0, 1] with them.
      const double s_q0 = -d / a;
      const double s_q1 = (b - d) / a;
      const double low = std::max(0.0, std::min(s_q0, s_q1));
      const double high = std::min(1.0, std::max(s_q0, s_q1));
      if (low <= high) {
        s = 0.5 * (low + high);
        t = clamp01((b * s + e) / c);
      } else {
        // Disjoint projections: the closest pair is the facing endpoints. From P's first endpoint,
        // the nearest point of Q is Q's facing endpoint, and the nearest point of P to that is P's.
        t = clamp01(e / c);
        s = clamp01((b * t - d) / a);
      }
    } else {
      s = clamp01((b * e - c * d) / denominator);
      t = (b * s + e) / c;
      if (t < 0.0) {
        t = 0.0;
        s = clamp01(-d / a);
      } else if (t > 1.0) {
        t = 1.0;
        s = clamp01((b - d) / a);
      }
    }
  }
  return {.on_p = p0 + s * u, .on_q = q0 + t * v};
}

// Closest point of segment p0–p1 to x.
Vec3 closest_point_on_segment(const Vec3& p0, const Vec3& p1, const Vec3& x) {
  const Vec3 u = p1 - p0;
  const double length_squared = u.squaredNorm();
  if (length_squared <= kTinyLengthSquared) return p0;
  return p0 + clamp01(u.dot(x - p0) / length_squared) * u;
}

// Cylindrical coordinates of a point about a cylinder's axis.
struct RadialFrame {
  double axial = 0.0;   // m, axis·(x - base)
  double radial = 0.0;  // m, distance from the axis
  // Unit, perpendicular to the axis, from the axis towards x; on the axis a fixed perpendicular
  // (axis.unitOrthogonal()) so the result stays deterministic.
  Vec3 direction = Vec3::UnitX();
};

RadialFrame radial_frame(const Vec3& x, const Cylinder& cylinder) {
  const Vec3 offset = x - cylinder.base;
  const double axial = cylinder.axis.dot(offset);
  const Vec3 radial_vector = offset - axial * cylinder.axis;
  const double radial = radial_vector.norm();
  return {.axial = axial,
          .radial = radial,
          .direction = radial > kTinyLength ? Vec3(radial_vector / radial)
                                            : Vec3(cylinder.axis.unitOrthogonal())};
}

}  // namespace

Vec3 reference_point(const Point& point) noexcept { return point.position; }
Vec3 reference_point(const Sphere& sphere) noexcept { return sphere.center; }
Vec3 reference_point(const Capsule& capsule) noexcept { return 0.5 * (capsule.a + capsule.b); }
Vec3 reference_point(const Box& box) noexcept { return box.T_frame_box.translation(); }
Vec3 reference_point(const Cylinder& cylinder) noexcept { return cylinder.base; }

Distance distance(const Point& a, const Plane& b) noexcept {
  const double height = b.signed_distance(a.position);
  return inflated(a.position, a.position - height * b.normal, height, 0.0, 0.0, b.normal,
                  a.position);
}

Distance distance(const Sphere& a, const Plane& b) noexcept {
  const double height = b.signed_distance(a.center);
  return inflated(a.center, a.center - height * b.normal, height, a.radius, 0.0, b.normal, a.center);
}

Distance distance(const Sphere& a, const Sphere& b) noexcept {
  const Vec3 delta = a.center - b.center;
  const double centre_distance = delta.norm();
  const Vec3 normal = centre_distance > kTinyLength ? Vec3(delta / centre_distance) : Vec3::UnitZ();
  return inflated(a.center, b.center, centre_distance, a.radius, b.radius, normal, a.center);
}

Distance distance(const Capsule& a, const Capsule& b) noexcept {
  const SegmentClosestPoints closest = closest_points(a.a, a.b, b.a, b.b);
  const Vec3 delta = closest.on_p - closest.on_q;
  const double segment_distance = delta.norm();
  const Vec3 reference_a = reference_point(a);
  const Vec3 normal = segment_distance > kTinyLength
                          ? Vec3(delta / segment_distance)
                          : touching_normal(a.b - a.a, b.b - b.a);
  return inflated(closest.on_p, closest.on_q, segment_distance, a.radius, b.radius, normal,
                  reference_a);
}

Distance distance(const Capsule& a, const Sphere& b) noexcept {
  const Vec3 on_segment = closest_point_on_segment(a.a, a.b, b.center);
  const Vec3 delta = on_segment - b.center;
  const double core_distance = delta.norm();
  const Vec3 reference_a = reference_point(a);
  const Vec3 normal = core_distance > kTinyLength
                          ? Vec3(delta / core_distance)
                          : touching_normal(a.b - a.a, Vec3::Zero());
  return inflated(on_segment, b.center, core_distance, a.radius, b.radius, normal, reference_a);
}

Distance distance(const Sphere& a, const Capsule& b) noexcept {
  const Distance seen_from_capsule = distance(b, a);
  Distance result;
  result.value = seen_from_capsule.value;
  result.point_a = seen_from_capsule.point_b;
  result.point_b = seen_from_capsule.point_a;
  result.normal = -seen_from_capsule.normal;
  result.gradient.head<3>() = result.normal;  // a sphere turning about its centre keeps its distance
  result.gradient.tail<3>().setZero();
  return result;
}

Distance distance(const Capsule& a, const Plane& b) noexcept {
  const double height_a = b.signed_distance(a.a);
  const double height_b = b.signed_distance(a.b);
  const Vec3 reference_a = reference_point(a);
  Vec3 lowest = reference_a;
  double height = 0.5 * (height_a + height_b);
  if (height_a < height_b - kTinyLength) {
    lowest = a.a;
    height = height_a;
  } else if (height_b < height_a - kTinyLength) {
    lowest = a.b;
    height = height_b;
  }
  return inflated(lowest, lowest - height * b.normal, height, a.radius, 0.0, b.normal, reference_a);
}

Distance distance(const Sphere& a, const Box& b) noexcept {
  const Eigen::Matrix3d& R_frame_box = b.T_frame_box.linear();
  const Vec3 center_in_box = R_frame_box.transpose() * (a.center - b.T_frame_box.translation());
  const Vec3 closest_in_box = center_in_box.cwiseMax(-b.half_extents).cwiseMin(b.half_extents);
  const Vec3 outside_in_box = center_in_box - closest_in_box;
  const double outside_distance = outside_in_box.norm();
  if (outside_distance > kTinyLength) {
    return inflated(a.center, b.T_frame_box * closest_in_box, outside_distance, a.radius, 0.0,
                    R_frame_box * (outside_in_box / outside_distance), a.center);
  }
  // Inside (or on the surface): exit through the face with the smallest gap.
  const Vec3 gap = b.half_extents - center_in_box.cwiseAbs();  // m, >= 0 per axis (up to rounding)
  int axis = 0;
  for (int i = 1; i < 3; ++i) {
    if (gap[i] < gap[axis]) axis = i;
  }
  const double side = center_in_box[axis] >= 0.0 ? 1.0 : -1.0;
  Vec3 face_point_in_box = center_in_box;
  face_point_in_box[axis] = side * b.half_extents[axis];
  return inflated(a.center, b.T_frame_box * face_point_in_box, -gap[axis], a.radius, 0.0,
                  side * R_frame_box.col(axis), a.center);
}

Distance distance(const Point& a, const Cylinder& b) noexcept {
  const Vec3& p = a.position;
  const RadialFrame frame = radial_frame(p, b);
  const bool nearer_top = frame.axial >= 0.5 * b.height;
  const Vec3 cap_normal = nearer_top ? Vec3(b.axis) : Vec3(-b.axis);
  const double beyond_side = frame.radial - b.radius;                            // m
  const double beyond_cap = nearer_top ? frame.axial - b.height : -frame.axial;  // m
  const double outside_side = std::max(beyond_side, 0.0);
  const double outside_cap = std::max(beyond_cap, 0.0);
  const double outside_distance = std::sqrt(outside_side * outside_side + outside_cap * outside_cap);
  if (outside_distance > kTinyLength) {
    if (beyond_cap <= 0.0) {
      return inflated(p, p - beyond_side * frame.direction, beyond_side, 0.0, 0.0, frame.direction,
                      p);
    }
    if (beyond_side <= 0.0) {
      return inflated(p, p - beyond_cap * cap_normal, beyond_cap, 0.0, 0.0, cap_normal, p);
    }
    const Vec3 on_rim = b.base + (nearer_top ? b.height : 0.0) * b.axis + b.radius * frame.direction;
    // p - on_rim = beyond_side * direction + beyond_cap * cap_normal, two orthogonal unit vectors.
    const Vec3 normal =
        (beyond_side * frame.direction + beyond_cap * cap_normal) / outside_distance;
    return inflated(p, on_rim, outside_distance, 0.0, 0.0, normal, p);
  }
  // Inside (or on the surface): exit through the nearer of side and cap.
  if (beyond_side > beyond_cap) {
    return inflated(p, p - beyond_side * frame.direction, beyond_side, 0.0, 0.0, frame.direction,
                    p);
  }
  return inflated(p, p - beyond_cap * cap_normal, beyond_cap, 0.0, 0.0, cap_normal, p);
}

Distance radial_distance(const Point& a, const Cylinder& b) noexcept {
  const RadialFrame frame = radial_frame(a.position, b);
  const double beyond_side = frame.radial - b.radius;
  return inflated(a.position, a.position - beyond_side * frame.direction, beyond_side, 0.0, 0.0,
                  frame.direction, a.position);
}

Distance axial_coordinate(const Point& a, const Cylinder& b) noexcept {
  const double axial = b.axis.dot(a.position - b.base);
  return inflated(a.position, a.position - axial * b.axis, axial, 0.0, 0.0, b.axis, a.position);
}

}  // namespace apple
