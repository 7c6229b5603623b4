#pragma once
// Signed distances between geometric primitives, each with its gradient with respect to a small
// rigid motion of the moving primitive A (the first argument); B (the second) is fixed.
// All inputs and outputs are in one common frame (the frame of the primitives, usually world or the
// arm base), lengths in m. The math, conventions and degenerate cases are in docs/geometry.md.
//
// Closed form, no allocation, no exceptions: meant for every control tick on tens of pairs.
// Degenerate inputs (coincident centres, parallel or zero-length segments, a point on an axis or at a
// box centre) give a finite value, a deterministic unit normal and a gradient consistent with it,
// never NaN. Direction vectors in the primitives must be unit (see geometry.hpp); radii, heights and
// half extents must be >= 0. Violating that is a caller bug and is not checked here.

#include "apple/core/geometry.hpp"

namespace apple {

/// Result of a signed distance between a moving primitive A and a fixed primitive B.
struct Distance {
  double value = 0.0;  // m, signed: negative when A and B overlap (minus the penetration depth)
  /// Witness points on A and on B (world); value = normal·(point_a - point_b). For a separated
  /// pair they are the closest points; for an overlapping pair the deepest points along `normal`.
  Vec3 point_a = Vec3::Zero();
  Vec3 point_b = Vec3::Zero();
  /// Unit, from B towards A: translating A along +normal increases value at rate 1.
  Vec3 normal = Vec3::UnitZ();
  /// d value / d(δt, δθ) (6): derivative w.r.t. a small rigid motion of A,
  /// x -> x + δt + δθ × (x - reference_point(A)), all in world coordinates. head<3>() is the
  /// translational part (= normal), tail<3>() the rotational part (= (point_a - reference_point(A))
  /// × normal). A task Jacobian (1 x n) follows by the chain rule:
  /// J_d = gradient.head<3>()ᵀ J_v(reference point) + gradient.tail<3>()ᵀ J_ω.
  Vector6 gradient = Vector6::Zero();
};

/// The point a primitive's gradient rotations are taken about (world, m).
[[nodiscard]] Vec3 reference_point(const Point& point) noexcept;        // the point itself
[[nodiscard]] Vec3 reference_point(const Sphere& sphere) noexcept;      // centre
[[nodiscard]] Vec3 reference_point(const Capsule& capsule) noexcept;    // segment midpoint
[[nodiscard]] Vec3 reference_point(const Box& box) noexcept;            // box centre
[[nodiscard]] Vec3 reference_point(const Cylinder& cylinder) noexcept;  // base centre

/// Point `a` (moving) to the half-space below plane `b` (fixed): value = b.normal·p - b.offset.
/// normal = plane normal, point_b = projection of p on the plane, gradient = (normal, 0).
[[nodiscard]] Distance distance(const Point& a, const Plane& b) noexcept;

/// Sphere `a` (moving) to the half-space below plane `b` (fixed): plane distance of the centre minus
/// the radius. point_a = the sphere's lowest point along the plane normal; gradient = (normal, 0).
[[nodiscard]] Distance distance(const Sphere& a, const Plane& b) noexcept;

/// Sphere `a` (moving) to sphere `b` (fixed): |c_a - c_b| - r_a - r_b; gradient = (normal, 0).
/// Coincident centres (closer than 1e-12 m): normal = +z.
[[nodiscard]] Distance distance(const Sphere& a, const Sphere& b) noexcept;

/// Capsule `a` (moving) to capsule `b` (fixed): distance between the two segments minus both radii
/// (exact, also as penetration depth). Parallel segments whose projections overlap use the middle of
/// the overlap as witness (the rotational gradient is then the mean of the one-sided ones); crossing
/// segments use the common perpendicular as normal; zero-length segments are points.
[[nodiscard]] Distance distance(const Capsule& a, const Capsule& b) noexcept;

/// Capsule `a` (moving) to sphere `b` (fixed): distance from the centre of b to the segment of a,
/// minus both radii. A centre on the segment gets a normal perpendicular to the segment.
[[nodiscard]] Distance distance(const Capsule& a, const Sphere& b) noexcept;

/// Sphere `a` (moving) to capsule `b` (fixed): the same distance as distance(b, a), seen from the
/// sphere: normal from the capsule towards the sphere, gradient = (normal, 0).
[[nodiscard]] Distance distance(const Sphere& a, const Capsule& b) noexcept;

/// Capsule `a` (moving) to the half-space below plane `b` (fixed): the lower endpoint's plane
/// distance minus the radius. A capsule parallel to the plane (endpoint distances within 1e-12 m)
/// uses the segment midpoint as witness, so its rotational gradient is zero (the mean of the two
/// one-sided gradients of this kink).
[[nodiscard]] Distance distance(const Capsule& a, const Plane& b) noexcept;

/// Sphere `a` (moving) to solid box `b` (fixed): the box's signed distance at the centre minus the
/// radius. A centre inside the box exits through the nearest face; ties go to the lowest box axis
/// and to its + face, so the box centre exits through the + face of the smallest half extent.
[[nodiscard]] Distance distance(const Sphere& a, const Box& b) noexcept;

/// Point `a` (moving) to the finite solid cylinder `b` (fixed): signed distance to its boundary
/// (lateral surface, caps or rim circles); negative inside. Inside ties between side and cap go to
/// the cap; a point on the axis uses b.axis.unitOrthogonal() as radial direction.
[[nodiscard]] Distance distance(const Point& a, const Cylinder& b) noexcept;

/// Point `a` (moving) to the infinite cylinder of b's axis and radius (a grasp shell; b.height is
/// ignored): distance to the axis minus the radius. normal = the radial unit vector (on the axis:
/// b.axis.unitOrthogonal()); point_b = the foot on the infinite lateral surface; gradient = (normal, 0).
[[nodiscard]] Distance radial_distance(const Point& a, const Cylinder& b) noexcept;

/// Axial coordinate of point `a` (moving) along cylinder `b` (fixed): b.axis·(p - b.base), m.
/// normal = b.axis, point_b = p projected on the base plane, gradient = (b.axis, 0).
[[nodiscard]] Distance axial_coordinate(const Point& a, const Cylinder& b) noexcept;

}  // namespace apple
