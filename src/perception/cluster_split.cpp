// split_cluster (cluster_split.hpp): touching goods split into their cylinders.

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <numbers>
#include <cmath>
#include <limits>
#include <optional>
#include <random>

#include "apple/core/statistics.hpp"
#include "apple/perception/detector.hpp"
#include "apple/perception/geometry2d.hpp"

namespace apple::perception {
namespace {

constexpr std::uint8_t kWall = 1;   // below its neighbourhood's top (else a top point)
constexpr std::uint8_t kTaken = 2;  // assigned to a cylinder already

// The circle through three points, or nothing for (nearly) collinear ones.
std::optional<Circle2> circumcircle(const Vec2& a, const Vec2& b, const Vec2& c) {
  const Vec2 ab = b - a, ac = c - a;
  const double d = 2.0 * (ab.x() * ac.y() - ab.y() * ac.x());
  if (std::abs(d) < 1e-12) return std::nullopt;
  const double ab2 = ab.squaredNorm(), ac2 = ac.squaredNorm();
  const Vec2 center = a + Vec2(ac.y() * ab2 - ab.y() * ac2, ab.x() * ac2 - ac.x() * ab2) / d;
  return Circle2{.center = center, .radius = (center - a).norm()};
}

// Marks every point below the highest point of its 3 x 3 cells (cells of local_top_radius_m) by
// more than top_band as a wall point.
void classify_wall(const DetectorConfig& config, DetectorWorkspace& ws) {
  const double cell = config.split.local_top_radius_m;
  Eigen::Vector2d low = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity()), high = -low;
  for (const Eigen::Vector3d& p : ws.plane_points) {
    low = low.cwiseMin(p.head<2>());
    high = high.cwiseMax(p.head<2>());
  }
  const int width = static_cast<int>((high.x() - low.x()) / cell) + 1, height = static_cast<int>((high.y() - low.y()) / cell) + 1;
  ws.cell_top.assign(static_cast<std::size_t>(width) * static_cast<std::size_t>(height), -std::numeric_limits<float>::infinity());
  auto cell_of = [&](const Eigen::Vector3d& p) {
    return std::pair<int, int>{static_cast<int>((p.x() - low.x()) / cell), static_cast<int>((p.y() - low.y()) / cell)};
  };
  for (const Eigen::Vector3d& p : ws.plane_points) {
    const auto [x, y] = cell_of(p);
    float& top = ws.cell_top[static_cast<std::size_t>(x + width * y)];
    top = std::max(top, static_cast<float>(p.z()));
  }
  ws.point_flags.assign(ws.plane_points.size(), 0);
  for (std::size_t k = 0; k < ws.plane_points.size(); ++k) {
    const auto [x, y] = cell_of(ws.plane_points[k]);
    float top = -std::numeric_limits<float>::infinity();
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        if (x + dx < 0 || y + dy < 0 || x + dx >= width || y + dy >= height) continue;
        top = std::max(top, ws.cell_top[static_cast<std::size_t>(x + dx + width * (y + dy))]);
      }
    }
    if (ws.plane_points[k].z() < top - config.top_band) ws.point_flags[k] = kWall;
  }
}

struct Hypothesis {
  Circle2 circle;
  double score = -std::numeric_limits<double>::infinity();
};

// The share of 20 deg sectors of the annulus [r - 4 tol, r - tol] inside `circle` that hold a top
// point: a cylinder seen from above shows its whole top disc, so its rim's inside is all top; a
// circle grown past its cylinder's rim into the gap beside it is not.
double top_fill(const Circle2& circle, double tolerance, const DetectorWorkspace& ws) {
  constexpr int kSectors = 18;
  std::array<bool, kSectors> filled{};
  for (const std::uint32_t k : ws.top_candidates) {
    const Vec2 d = ws.plane_points[k].head<2>() - circle.center;
    const double rho = d.norm();
    if (rho < circle.radius - 4.0 * tolerance || rho > circle.radius - tolerance) continue;
    const double angle = std::atan2(d.y(), d.x()) + std::numbers::pi;
    filled[static_cast<std::size_t>(std::min(kSectors - 1, static_cast<int>(angle / (2.0 * std::numbers::pi) * kSectors)))] = true;
  }
  return static_cast<double>(std::count(filled.begin(), filled.end(), true)) / kSectors;
}

// The best-scored circle through free wall-point triples within 2 r_max of each other whose rim's
// inside is top (top_fill).
Hypothesis best_circle(const DetectorConfig& config, DetectorWorkspace& ws, std::mt19937_64& rng) {
  const SplitConfig& sc = config.split;
  Hypothesis best;
  if (ws.candidates.size() < 3) return best;
  std::uniform_int_distribution<std::size_t> pick(0, ws.candidates.size() - 1);
  const double reach = 2.0 * config.r_max;
  int tried = 0;
  for (int attempt = 0; attempt < 50 * sc.iterations && tried < sc.iterations; ++attempt) {
    const Vec2 a = ws.plane_points[ws.candidates[pick(rng)]].head<2>();
    const Vec2 b = ws.plane_points[ws.candidates[pick(rng)]].head<2>();
    const Vec2 c = ws.plane_points[ws.candidates[pick(rng)]].head<2>();
    if ((b - a).norm() > reach || (c - a).norm() > reach || (c - b).norm() > reach) continue;
    ++tried;
    const std::optional<Circle2> circle = circumcircle(a, b, c);
    if (!circle || circle->radius < config.r_min || circle->radius > config.r_max) continue;
    double score = 0.0;
    for (const std::uint32_t k : ws.candidates) {
      const double d = (ws.plane_points[k].head<2>() - circle->center).norm();
      if (std::abs(d - circle->radius) <= sc.inlier_tolerance_m) {
        score += 1.0;
      } else if (d < circle->radius - sc.violation_margin_m) {
        score -= sc.violation_weight;
      }
    }
    if (score > best.score && top_fill(*circle, sc.inlier_tolerance_m, ws) >= sc.min_top_fill) best = {.circle = *circle, .score = score};
  }
  return best;
}

// Whether `wall` (the points on `circle`) is a cylinder's wall, not another shape's: enough points,
// a good fit, a radius in range, a long enough arc, and curved (a box's face is straight).
bool cylinder_wall(const DetectorConfig& config, const Circle2& circle, std::span<const Vec2> wall) {
  const SplitConfig& sc = config.split;
  if (wall.size() < config.min_wall_points || circle.rms_error > config.max_circle_rms || circle.radius < config.r_min ||
      circle.radius > config.r_max) {
    return false;
  }
  return circle_support(wall, circle, sc.min_sector_points).arc_rad >= sc.min_arc_rad && line_rms(wall) >= sc.curvature_ratio * circle.rms_error;
}

// owner[k]: the circle point k belongs to, or -1. A wall point belongs to the circle it lies
// nearest on (within the tolerance), any point to the circle whose disc holds it (nearest centre).
void assign_points(const DetectorConfig& config, DetectorWorkspace& ws) {
  const double tolerance = config.split.refine_band * config.split.inlier_tolerance_m;
  ws.owner.assign(ws.plane_points.size(), -1);
  for (std::size_t k = 0; k < ws.plane_points.size(); ++k) {
    const Vec2 p = ws.plane_points[k].head<2>();
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t c = 0; c < ws.circles.size(); ++c) {
      const double d = (p - ws.circles[c].center).norm();
      const bool wall = (ws.point_flags[k] & kWall) != 0;
      // A wall point by its distance from the circle, a top point from the centre (inside only).
      const double fit = wall ? std::abs(d - ws.circles[c].radius) : (d <= ws.circles[c].radius + tolerance ? d : best);
      if (wall && fit > tolerance) continue;
      if (fit < best) {
        best = fit;
        ws.owner[k] = static_cast<int>(c);
      }
    }
  }
}

// Circle c's wall points into ws.wall, its top points well inside it into ws.top.
void own_points(DetectorWorkspace& ws, int c) {
  ws.wall.clear();
  ws.top.clear();
  const Circle2& circle = ws.circles[static_cast<std::size_t>(c)];
  for (std::size_t k = 0; k < ws.plane_points.size(); ++k) {
    if (ws.owner[k] != c) continue;
    const Vec2 p = ws.plane_points[k].head<2>();
    if ((ws.point_flags[k] & kWall) != 0) {
      ws.wall.push_back(p);
    } else if ((p - circle.center).norm() <= circle.radius - 0.002) {
      ws.top.push_back(p);
    }
  }
}

}  // namespace

std::size_t split_cluster(std::span<const std::uint32_t> indices, const SupportPlane& plane, const DetectorConfig& config,
                          DetectorWorkspace& ws, std::vector<DetectedCylinder>& cylinders) {
  const SplitConfig& sc = config.split;
  const Eigen::Isometry3d T_plane_world = plane.T_world_plane.inverse();
  const std::size_t stride = std::max<std::size_t>(1, (indices.size() + sc.max_points - 1) / sc.max_points);
  ws.plane_points.clear();
  for (std::size_t k = 0; k < indices.size(); k += stride) {
    const std::uint32_t i = indices[k];
    ws.plane_points.push_back(T_plane_world * Eigen::Vector3d(ws.x[i], ws.y[i], ws.z[i]));
  }
  if (ws.plane_points.size() < config.min_wall_points) return 0;
  classify_wall(config, ws);
  // Greedy: the best circle of the free wall points, its points taken, and again.
  std::mt19937_64 rng(sc.seed);
  ws.circles.clear();
  while (static_cast<int>(ws.circles.size()) < sc.max_cylinders) {
    ws.candidates.clear();
    ws.top_candidates.clear();
    for (std::size_t k = 0; k < ws.plane_points.size(); ++k) {
      if (ws.point_flags[k] == kWall) ws.candidates.push_back(static_cast<std::uint32_t>(k));
      if (ws.point_flags[k] == 0) ws.top_candidates.push_back(static_cast<std::uint32_t>(k));
    }
    const Hypothesis hypothesis = best_circle(config, ws, rng);
    if (hypothesis.score < static_cast<double>(config.min_wall_points)) break;
    // Refined on its wall points and its top points well inside it: a touching neighbour's wall
    // and top reach its circle from outside.
    ws.wall.clear();
    ws.top.clear();
    for (std::size_t k = 0; k < ws.plane_points.size(); ++k) {
      if ((ws.point_flags[k] & kTaken) != 0) continue;
      const Vec2 p = ws.plane_points[k].head<2>();
      const double d = (p - hypothesis.circle.center).norm();
      if ((ws.point_flags[k] & kWall) != 0) {
        if (std::abs(d - hypothesis.circle.radius) <= sc.refine_band * sc.inlier_tolerance_m) ws.wall.push_back(p);
      } else if (d <= hypothesis.circle.radius - 2.0 * sc.inlier_tolerance_m) {
        ws.top.push_back(p);
      }
    }
    const Circle2 circle = fit_circle_geometric(ws.wall, ws.top, hypothesis.circle);
    if (!cylinder_wall(config, circle, ws.wall)) break;
    ws.circles.push_back(circle);
    for (std::size_t k = 0; k < ws.plane_points.size(); ++k) {
      if ((ws.plane_points[k].head<2>() - circle.center).norm() <= circle.radius + 2.0 * sc.inlier_tolerance_m) ws.point_flags[k] |= kTaken;
    }
  }
  if (ws.circles.empty()) return 0;

  // Jointly: every point to the circle it fits best, each circle refitted on its own points. A
  // circle the greedy pass found first may have taken a stretch of its neighbour's wall.
  for (int pass = 0; pass < sc.refine_passes; ++pass) {
    assign_points(config, ws);
    for (std::size_t c = 0; c < ws.circles.size(); ++c) {
      own_points(ws, static_cast<int>(c));
      if (ws.wall.size() >= 3) ws.circles[c] = fit_circle_geometric(ws.wall, ws.top, ws.circles[c]);
    }
  }
  assign_points(config, ws);

  std::size_t found = 0;
  for (std::size_t c = 0; c < ws.circles.size(); ++c) {
    const Circle2& circle = ws.circles[c];
    own_points(ws, static_cast<int>(c));
    if (!cylinder_wall(config, circle, ws.wall)) continue;
    // A flat top: not a lying cylinder's round crest.
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    Eigen::Matrix3d outer = Eigen::Matrix3d::Zero();
    std::size_t points = 0;
    ws.scratch.clear();
    for (std::size_t k = 0; k < ws.plane_points.size(); ++k) {
      if (ws.owner[k] != static_cast<int>(c)) continue;
      const Eigen::Vector3d& q = ws.plane_points[k];
      const Eigen::Vector3d p = plane.T_world_plane * q;
      sum += p;
      outer += p * p.transpose();
      ++points;
      if ((ws.point_flags[k] & kWall) == 0 && (q.head<2>() - circle.center).norm() < 0.8 * circle.radius) ws.scratch.push_back(q.z());
    }
    if (ws.scratch.size() < sc.min_top_points) continue;
    const double height = quantile_in_place(ws.scratch, 0.5);
    if (quantile_in_place(ws.scratch, 0.9) - quantile_in_place(ws.scratch, 0.1) > sc.flat_top_m || height < config.min_height) continue;
    const CircleSupport support = circle_support(ws.wall, circle, sc.min_sector_points);
    DetectedCylinder cylinder;
    cylinder.axis = plane.plane.normal;
    cylinder.pca_axis = plane.plane.normal;
    cylinder.radius = circle.radius;
    cylinder.height = height;
    cylinder.center = plane.T_world_plane * Eigen::Vector3d(circle.center.x(), circle.center.y(), 0.5 * height);
    cylinder.points = points * stride;
    cylinder.mean = sum / static_cast<double>(points);
    cylinder.covariance = outer / static_cast<double>(points) - cylinder.mean * cylinder.mean.transpose();
    cylinder.circle_rms = circle.rms_error;
    cylinder.visible_arc_rad = support.arc_rad;
    cylinder.center_sigma_m = support.center_sigma_m;
    cylinder.split = true;
    cylinders.push_back(cylinder);
    ++found;
  }
  return found;
}

}  // namespace apple::perception
