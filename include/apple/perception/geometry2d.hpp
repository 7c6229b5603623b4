#pragma once
// Planar geometry used by the detector, in the 2D coordinates of a plane's frame: convex hull,
// minimum-area enclosing rectangle (rotating calipers) and circle fits.

#include <Eigen/Core>
#include <Eigen/StdVector>

#include <array>
#include <span>
#include <vector>

namespace apple::perception {

using Vec2 = Eigen::Vector2d;

/// Rectangle centred at `center` with sides along unit `axis_u` and its left normal
/// axis_v = (-axis_u.y, axis_u.x); `half_extents` along u and v (m).
struct Rectangle2 {
  Vec2 center = Vec2::Zero();
  Vec2 axis_u = Vec2::UnitX();
  Vec2 half_extents = Vec2::Zero();

  [[nodiscard]] Vec2 axis_v() const { return {-axis_u.y(), axis_u.x()}; }
  [[nodiscard]] double area() const { return 4.0 * half_extents.x() * half_extents.y(); }
  /// True when `p` is inside the rectangle grown by `margin` on every side.
  [[nodiscard]] bool contains(const Vec2& p, double margin = 0.0) const;
  /// Corners counter-clockwise, starting at center - hu*u - hv*v.
  [[nodiscard]] std::array<Vec2, 4> corners() const;
};

struct Circle2 {
  Vec2 center = Vec2::Zero();
  double radius = 0.0;    // m
  double rms_error = 0.0; // RMS of |p - center| - radius over the fitted points, m
};

/// Convex hull (Andrew's monotone chain), counter-clockwise, without collinear points; O(n log n).
/// Fewer than three distinct points give those points.
[[nodiscard]] std::vector<Vec2> convex_hull(std::span<const Vec2> points);

/// Minimum-area rectangle enclosing `points`: rotating calipers over the convex hull, using that
/// one side of the optimal rectangle lies on a hull edge (Freeman & Shapira 1975); O(n log n).
/// Throws std::invalid_argument for an empty input; one point gives a zero-size rectangle.
[[nodiscard]] Rectangle2 min_area_rectangle(std::span<const Vec2> points);

/// Rotating calipers on an already convex, counter-clockwise polygon (convex_hull's output); O(h).
[[nodiscard]] Rectangle2 min_area_rectangle_of_hull(std::span<const Vec2> hull);

/// Algebraic (Kasa) circle fit: least squares of x^2 + y^2 + D x + E y + F. Needs three points not
/// on a line; returns a zero-radius circle at the centroid otherwise.
[[nodiscard]] Circle2 fit_circle_algebraic(std::span<const Vec2> points);

/// Geometric circle fit: Gauss-Newton on sum (|p_i - c| - r)^2 over the `rim` points, plus the
/// one-sided residual max(0, |q_j - c| - r) for `interior` points that must lie inside the circle
/// (the seen top disc of a cylinder). Starts from `initial`; `rms_error` is over the rim points.
[[nodiscard]] Circle2 fit_circle_geometric(std::span<const Vec2> rim, std::span<const Vec2> interior,
                                           const Circle2& initial, int iterations = 10);

/// How much of `circle` the `rim` points show, and how well they fix its centre.
struct CircleSupport {
  double arc_rad = 0.0;         // the angle covered by the rim points (10 deg sectors holding at
                                // least min_sector_points each, 0 to 2 pi)
  double center_sigma_m = 0.0;  // the centre's standard error along its worst direction, from the
                                // fit's Gauss-Newton normal matrix scaled by its RMS error (infinite
                                // for fewer than four points or a degenerate rim)
};
[[nodiscard]] CircleSupport circle_support(std::span<const Vec2> rim, const Circle2& circle, int min_sector_points = 1);

}  // namespace apple::perception
