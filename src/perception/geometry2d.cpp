#include "apple/perception/geometry2d.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace apple::perception {
namespace {

double cross(const Vec2& o, const Vec2& a, const Vec2& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

}  // namespace

bool Rectangle2::contains(const Vec2& p, double margin) const {
  const Vec2 d = p - center;
  return std::abs(d.dot(axis_u)) <= half_extents.x() + margin &&
         std::abs(d.dot(axis_v())) <= half_extents.y() + margin;
}

std::array<Vec2, 4> Rectangle2::corners() const {
  const Vec2 u = axis_u * half_extents.x();
  const Vec2 v = axis_v() * half_extents.y();
  return {center - u - v, center + u - v, center + u + v, center - u + v};
}

std::vector<Vec2> convex_hull(std::span<const Vec2> points) {
  std::vector<Vec2> sorted(points.begin(), points.end());
  std::sort(sorted.begin(), sorted.end(), [](const Vec2& a, const Vec2& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  sorted.erase(std::unique(sorted.begin(), sorted.end()), sorted.end());
  if (sorted.size() < 3) return sorted;
  std::vector<Vec2> hull(2 * sorted.size());
  std::size_t k = 0;
  for (const Vec2& p : sorted) {  // lower hull
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], p) <= 0.0) --k;
    hull[k++] = p;
  }
  const std::size_t lower = k + 1;
  for (std::size_t i = sorted.size() - 1; i-- > 0;) {  // upper hull
    while (k >= lower && cross(hull[k - 2], hull[k - 1], sorted[i]) <= 0.0) --k;
    hull[k++] = sorted[i];
  }
  hull.resize(k - 1);  // the last point repeats the first
  return hull;
}

Rectangle2 min_area_rectangle_of_hull(std::span<const Vec2> hull) {
  const std::size_t h = hull.size();
  if (h == 0) throw std::invalid_argument("min_area_rectangle: no points");
  if (h == 1) return {.center = hull[0]};
  if (h == 2) {
    const Vec2 d = hull[1] - hull[0];
    return {.center = 0.5 * (hull[0] + hull[1]), .axis_u = d.normalized(),
            .half_extents = {0.5 * d.norm(), 0.0}};
  }
  auto next = [h](std::size_t i) { return (i + 1) % h; };
  Rectangle2 best;
  double best_area = std::numeric_limits<double>::infinity();
  std::size_t right = 0, top = 0, left = 0;  // calipers: max along u, max along v, min along u
  for (std::size_t i = 0; i < h; ++i) {
    const Vec2 u = (hull[next(i)] - hull[i]).normalized();
    const Vec2 v(-u.y(), u.x());  // inward for a counter-clockwise hull
    const Vec2& o = hull[i];
    if (i == 0) right = next(i);
    // Each caliper only ever moves forward, so the whole sweep is O(h).
    while ((hull[next(right)] - o).dot(u) > (hull[right] - o).dot(u)) right = next(right);
    if (i == 0) top = right;
    while ((hull[next(top)] - o).dot(v) > (hull[top] - o).dot(v)) top = next(top);
    if (i == 0) left = top;
    while ((hull[next(left)] - o).dot(u) < (hull[left] - o).dot(u)) left = next(left);
    const double u_max = (hull[right] - o).dot(u);
    const double u_min = (hull[left] - o).dot(u);
    const double v_max = (hull[top] - o).dot(v);
    const double area = (u_max - u_min) * v_max;
    if (area < best_area) {
      best_area = area;
      best.axis_u = u;
      best.half_extents = {0.5 * (u_max - u_min), 0.5 * v_max};
      best.center = o + u * (0.5 * (u_max + u_min)) + v * (0.5 * v_max);
    }
  }
  return best;
}

Rectangle2 min_area_rectangle(std::span<const Vec2> points) {
  if (points.empty()) throw std::invalid_argument("min_area_rectangle: no points");
  const auto hull = convex_hull(points);
  return min_area_rectangle_of_hull(hull);
}

Circle2 fit_circle_algebraic(std::span<const Vec2> points) {
  Circle2 circle;
  if (points.empty()) return circle;
  Vec2 mean = Vec2::Zero();
  for (const Vec2& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  circle.center = mean;
  if (points.size() < 3) return circle;
  // Centred coordinates keep the normal equations well conditioned.
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  for (const Vec2& p : points) {
    const Vec2 q = p - mean;
    const Eigen::Vector3d row(q.x(), q.y(), 1.0);
    A += row * row.transpose();
    b -= row * q.squaredNorm();
  }
  const Eigen::LDLT<Eigen::Matrix3d> ldlt(A);
  if (ldlt.info() != Eigen::Success || std::abs(ldlt.vectorD().minCoeff()) < 1e-14) return circle;
  const Eigen::Vector3d s = ldlt.solve(b);  // D, E, F
  const Vec2 c(-0.5 * s(0), -0.5 * s(1));
  const double r2 = c.squaredNorm() - s(2);
  if (!(r2 > 0.0) || !std::isfinite(r2)) return circle;
  circle.center = mean + c;
  circle.radius = std::sqrt(r2);
  double sum = 0.0;
  for (const Vec2& p : points) {
    const double e = (p - circle.center).norm() - circle.radius;
    sum += e * e;
  }
  circle.rms_error = std::sqrt(sum / static_cast<double>(points.size()));
  return circle;
}

Circle2 fit_circle_geometric(std::span<const Vec2> rim, std::span<const Vec2> interior,
                             const Circle2& initial, int iterations) {
  Eigen::Vector3d x(initial.center.x(), initial.center.y(), initial.radius);  // cx, cy, r
  for (int it = 0; it < iterations; ++it) {
    Eigen::Matrix3d JtJ = Eigen::Matrix3d::Zero();
    Eigen::Vector3d Jte = Eigen::Vector3d::Zero();
    auto add = [&](const Vec2& p, bool one_sided) {
      const Vec2 d = p - x.head<2>();
      const double rho = d.norm();
      if (rho < 1e-9) return;
      const double e = rho - x(2);
      if (one_sided && e <= 0.0) return;
      const Eigen::Vector3d J(-d.x() / rho, -d.y() / rho, -1.0);
      JtJ += J * J.transpose();
      Jte += J * e;
    };
    for (const Vec2& p : rim) add(p, false);
    for (const Vec2& q : interior) add(q, true);
    JtJ.diagonal().array() += 1e-9;  // Levenberg damping: keeps a degenerate rim solvable
    const Eigen::Vector3d step = JtJ.ldlt().solve(-Jte);
    if (!step.allFinite()) break;
    x += step;
    if (step.norm() < 1e-7) break;
  }
  Circle2 circle{.center = x.head<2>(), .radius = std::abs(x(2))};
  double sum = 0.0;
  for (const Vec2& p : rim) {
    const double e = (p - circle.center).norm() - circle.radius;
    sum += e * e;
  }
  circle.rms_error = rim.empty() ? 0.0 : std::sqrt(sum / static_cast<double>(rim.size()));
  return circle;
}

CircleSupport circle_support(std::span<const Vec2> rim, const Circle2& circle, int min_sector_points) {
  constexpr int kSectors = 36;
  std::array<int, kSectors> seen{};
  Eigen::Matrix3d JtJ = Eigen::Matrix3d::Zero();
  for (const Vec2& p : rim) {
    const Vec2 d = p - circle.center;
    const double rho = d.norm();
    if (rho < 1e-9) continue;
    const double angle = std::atan2(d.y(), d.x()) + std::numbers::pi;  // [0, 2 pi]
    ++seen[static_cast<std::size_t>(std::min(kSectors - 1, static_cast<int>(angle / (2.0 * std::numbers::pi) * kSectors)))];
    const Eigen::Vector3d J(-d.x() / rho, -d.y() / rho, -1.0);
    JtJ += J * J.transpose();
  }
  CircleSupport support;
  support.arc_rad = 2.0 * std::numbers::pi * static_cast<double>(std::count_if(seen.begin(), seen.end(), [&](int n) { return n >= min_sector_points; })) / kSectors;
  support.center_sigma_m = std::numeric_limits<double>::infinity();
  if (rim.size() < 4) return support;
  // Covariance of (cx, cy, r): sigma^2 (J^T J)^-1, sigma^2 from the residuals (3 parameters).
  const double variance = circle.rms_error * circle.rms_error * static_cast<double>(rim.size()) / static_cast<double>(rim.size() - 3);
  const Eigen::FullPivLU<Eigen::Matrix3d> lu(JtJ);
  if (!lu.isInvertible()) return support;
  const Eigen::Matrix2d center = (variance * lu.inverse()).topLeftCorner<2, 2>();
  const double worst = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(center, Eigen::EigenvaluesOnly).eigenvalues().maxCoeff();
  support.center_sigma_m = std::sqrt(std::max(0.0, worst));
  return support;
}

}  // namespace apple::perception
