// split_cluster (cluster_split.hpp): touching goods split into their cylinders.

#include <Eigen/Cholesky>
#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>

#include "apple/core/statistics.hpp"
#include "apple/perception/detector.hpp"
#include "apple/perception/geometry2d.hpp"

namespace apple::perception {
namespace {

constexpr std::uint8_t kWall = 1;  // below its neighbourhood's top (else a top point)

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

// The top points rasterized into cells (3 mm) over their bounding box: ws.top_grid holds -2 for
// empty, -1 for occupied cells.
struct TopGrid {
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();
  int width = 0, height = 0;
  double cell = 0.0;
  [[nodiscard]] int index(const Eigen::Vector2d& p) const {
    const int x = static_cast<int>((p.x() - origin.x()) / cell), y = static_cast<int>((p.y() - origin.y()) / cell);
    return x + width * y;
  }
};

// The top discs labelled 0, 1, ... in ws.top_grid: cores of cells far from any empty cell (a
// city-block distance transform), split where a deeper erosion splits them (below), then each
// label grown back over the occupied cells (breadth first) by its core's depth and a cell.
// ws.core_level holds each label's depth. Returns the number of labels.
int label_discs(const TopGrid& g, int erode, int min_core_cells, DetectorWorkspace& ws) {
  const int n = g.width * g.height;
  std::vector<int>& distance = ws.cell_distance;
  distance.assign(static_cast<std::size_t>(n), 0);
  const int far = g.width + g.height;
  for (int i = 0; i < n; ++i) distance[static_cast<std::size_t>(i)] = ws.top_grid[static_cast<std::size_t>(i)] == -2 ? 0 : far;
  // Two-pass city-block distance transform (outside the grid is empty).
  for (int y = 0; y < g.height; ++y) {
    for (int x = 0; x < g.width; ++x) {
      int& d = distance[static_cast<std::size_t>(x + g.width * y)];
      d = std::min(d, std::min(x == 0 ? 1 : distance[static_cast<std::size_t>(x - 1 + g.width * y)] + 1,
                               y == 0 ? 1 : distance[static_cast<std::size_t>(x + g.width * (y - 1))] + 1));
    }
  }
  for (int y = g.height - 1; y >= 0; --y) {
    for (int x = g.width - 1; x >= 0; --x) {
      int& d = distance[static_cast<std::size_t>(x + g.width * y)];
      d = std::min(d, std::min(x == g.width - 1 ? 1 : distance[static_cast<std::size_t>(x + 1 + g.width * y)] + 1,
                               y == g.height - 1 ? 1 : distance[static_cast<std::size_t>(x + g.width * (y + 1))] + 1));
    }
  }
  // The cores: the components of the cells farther than `erode` from empty, each eroded deeper
  // while it stays one piece; one that comes apart into two or more pieces of min_core cells is
  // replaced by them. A convex top (a box's, a lying crest's) never comes apart; discs that touch
  // in a neck wider than the first erosion do, at the depth of their neck.
  const std::array<int, 4> dx{1, -1, 0, 0}, dy{0, 0, 1, -1};
  std::vector<int>& queue = ws.cell_queue;
  std::vector<int>& pool = ws.core_pool;
  std::vector<int>& member = ws.cell_member;
  std::vector<int>& seen = ws.cell_seen;
  member.assign(static_cast<std::size_t>(n), -1);
  seen.assign(static_cast<std::size_t>(n), -1);
  pool.clear();
  ws.core_parts.clear();
  int stamp = 0;
  // The components of the cells of pool[begin, end) (all occupied cells when begin < 0) deeper
  // than `level`, appended to the pool; those of at least min_cells become parts at that level.
  auto components = [&](int begin, int end, int level, int min_cells, std::vector<CorePart>& parts) {
    const int id = stamp++;
    if (begin >= 0) {
      for (int c = begin; c < end; ++c) member[static_cast<std::size_t>(pool[static_cast<std::size_t>(c)])] = id;
    }
    auto inside = [&](int j) {
      return distance[static_cast<std::size_t>(j)] > level && seen[static_cast<std::size_t>(j)] != id &&
             (begin >= 0 ? member[static_cast<std::size_t>(j)] == id : ws.top_grid[static_cast<std::size_t>(j)] == -1);
    };
    const int first = begin >= 0 ? begin : 0, last = begin >= 0 ? end : n;
    for (int c = first; c < last; ++c) {
      const int start = begin >= 0 ? pool[static_cast<std::size_t>(c)] : c;
      if (!inside(start)) continue;
      queue.assign(1, start);
      seen[static_cast<std::size_t>(start)] = id;
      for (std::size_t q = 0; q < queue.size(); ++q) {
        const int x = queue[q] % g.width, y = queue[q] / g.width;
        for (std::size_t k = 0; k < 4; ++k) {
          const int nx = x + dx[k], ny = y + dy[k];
          if (nx < 0 || ny < 0 || nx >= g.width || ny >= g.height || !inside(nx + g.width * ny)) continue;
          seen[static_cast<std::size_t>(nx + g.width * ny)] = id;
          queue.push_back(nx + g.width * ny);
        }
      }
      if (static_cast<int>(queue.size()) < min_cells) continue;
      const int part_begin = static_cast<int>(pool.size());
      pool.insert(pool.end(), queue.begin(), queue.end());
      parts.push_back({.begin = part_begin, .end = static_cast<int>(pool.size()), .level = level});
    }
  };
  std::vector<CorePart>& parts = ws.core_parts;
  components(-1, -1, erode, 1, parts);
  std::vector<CorePart>& deeper = ws.core_deeper;
  int labels = 0;
  ws.core_level.clear();
  while (!parts.empty()) {
    const CorePart part = parts.back();
    parts.pop_back();
    bool came_apart = false;
    for (int level = part.level + 1;; ++level) {
      deeper.clear();
      components(part.begin, part.end, level, min_core_cells, deeper);
      if (deeper.size() >= 2) {
        parts.insert(parts.end(), deeper.begin(), deeper.end());
        came_apart = true;
      }
      if (deeper.size() != 1) break;
    }
    if (came_apart) continue;
    for (int c = part.begin; c < part.end; ++c) ws.top_grid[static_cast<std::size_t>(pool[static_cast<std::size_t>(c)])] = labels;
    ws.core_level.push_back(part.level);
    ++labels;
  }
  // Grow the cores back by what their erosion took (and a cell), not farther: a neighbour's rim
  // joined to this top stays out.
  queue.clear();
  std::vector<int>& steps = ws.cell_steps;
  steps.assign(static_cast<std::size_t>(n), 0);
  for (int i = 0; i < n; ++i) {
    if (ws.top_grid[static_cast<std::size_t>(i)] >= 0) queue.push_back(i);
  }
  for (std::size_t q = 0; q < queue.size(); ++q) {
    const int label = ws.top_grid[static_cast<std::size_t>(queue[q])];
    if (steps[static_cast<std::size_t>(queue[q])] > ws.core_level[static_cast<std::size_t>(label)]) continue;
    const int x = queue[q] % g.width, y = queue[q] / g.width;
    for (int k = 0; k < 4; ++k) {
      const int nx = x + dx[static_cast<std::size_t>(k)], ny = y + dy[static_cast<std::size_t>(k)];
      if (nx < 0 || ny < 0 || nx >= g.width || ny >= g.height) continue;
      const int j = nx + g.width * ny;
      if (ws.top_grid[static_cast<std::size_t>(j)] != -1) continue;
      ws.top_grid[static_cast<std::size_t>(j)] = label;
      steps[static_cast<std::size_t>(j)] = steps[static_cast<std::size_t>(queue[q])] + 1;
      queue.push_back(j);
    }
  }
  return labels;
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
  // The tops as discs: rasterized, eroded apart, labelled, grown back.
  TopGrid grid{.cell = sc.top_cell_m};
  Eigen::Vector2d low = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity()), high = -low;
  for (std::size_t k = 0; k < ws.plane_points.size(); ++k) {
    if ((ws.point_flags[k] & kWall) != 0) continue;
    low = low.cwiseMin(ws.plane_points[k].head<2>());
    high = high.cwiseMax(ws.plane_points[k].head<2>());
  }
  if (!(low.x() <= high.x())) return 0;
  grid.origin = low - Eigen::Vector2d::Constant(grid.cell);
  grid.width = static_cast<int>((high.x() - grid.origin.x()) / grid.cell) + 2;
  grid.height = static_cast<int>((high.y() - grid.origin.y()) / grid.cell) + 2;
  ws.top_grid.assign(static_cast<std::size_t>(grid.width) * static_cast<std::size_t>(grid.height), -2);
  for (std::size_t k = 0; k < ws.plane_points.size(); ++k) {
    if ((ws.point_flags[k] & kWall) == 0) ws.top_grid[static_cast<std::size_t>(grid.index(ws.plane_points[k].head<2>()))] = -1;
  }
  const int erode = std::max(1, static_cast<int>(std::lround(sc.erode_m / grid.cell)));
  const int min_core_cells = std::max(1, static_cast<int>(std::numbers::pi * std::pow(sc.min_core_radius_m / grid.cell, 2)));
  const int labels = std::min(label_discs(grid, erode, min_core_cells, ws), sc.max_cylinders);

  std::size_t found = 0;
  for (int label = 0; label < labels; ++label) {
    // Its cells' centroid (cells, not points: the near side of a tilted view has more points).
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    int cells = 0;
    for (int i = 0; i < grid.width * grid.height; ++i) {
      if (ws.top_grid[static_cast<std::size_t>(i)] != label) continue;
      sum += grid.origin + grid.cell * Eigen::Vector2d(i % grid.width + 0.5, i / grid.width + 0.5);
      ++cells;
    }
    if (cells < 10) continue;
    const Eigen::Vector2d center = sum / static_cast<double>(cells);
    // Its points: the radius from the rim (the top's own and its wall's upper band).
    ws.wall.clear();
    ws.scratch.clear();
    for (std::size_t k = 0; k < ws.plane_points.size(); ++k) {
      if ((ws.point_flags[k] & kWall) != 0) continue;
      if (ws.top_grid[static_cast<std::size_t>(grid.index(ws.plane_points[k].head<2>()))] != label) continue;
      ws.wall.push_back(ws.plane_points[k].head<2>());
      ws.scratch.push_back((ws.plane_points[k].head<2>() - center).norm());
    }
    if (ws.wall.size() < config.min_wall_points) continue;
    const double radius = quantile_in_place(ws.scratch, 0.98);
    const double area = static_cast<double>(cells) * grid.cell * grid.cell;
    if (radius < config.r_min || radius > 2.0 * config.r_max) continue;
    // A flat top: its points within 0.8 r.
    ws.scratch.clear();
    Eigen::Vector3d sum3 = Eigen::Vector3d::Zero();
    Eigen::Matrix3d outer = Eigen::Matrix3d::Zero();
    std::size_t points = 0;
    ws.top.clear();
    // The top's heights as a quadric z = c0 + c1 u + c2 v + c3 u^2 + c4 u v + c5 v^2 around the
    // centre: its curvature tells a flat top from a lying cylinder's crest, whose band of top
    // points an erosion can cut into disc-like pieces (noise hides a crest's 5-10 mm from a
    // height spread, not from 10^3 points fitted).
    Eigen::Matrix<double, 6, 6> normal = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> rhs = Eigen::Matrix<double, 6, 1>::Zero();
    for (std::size_t k = 0; k < ws.plane_points.size(); ++k) {
      const Eigen::Vector3d& q = ws.plane_points[k];
      const double d = (q.head<2>() - center).norm();
      if (d > radius + sc.disc_margin_m) continue;
      const Eigen::Vector3d p = plane.T_world_plane * q;
      sum3 += p;
      outer += p * p.transpose();
      ++points;
      if ((ws.point_flags[k] & kWall) == 0 && d < 0.8 * radius) {
        ws.scratch.push_back(q.z());
        const double u = q.x() - center.x(), v = q.y() - center.y();
        const Eigen::Matrix<double, 6, 1> row = (Eigen::Matrix<double, 6, 1>() << 1.0, u, v, u * u, u * v, v * v).finished();
        normal.selfadjointView<Eigen::Lower>().rankUpdate(row);
        rhs += row * q.z();
      }
      ws.top.push_back(q.head<2>());
    }
    if (ws.scratch.size() < sc.min_top_points) continue;
    const double height = quantile_in_place(ws.scratch, 0.5);
    if (quantile_in_place(ws.scratch, 0.9) - quantile_in_place(ws.scratch, 0.1) > sc.flat_top_m || height < config.min_height) continue;
    const Eigen::Matrix<double, 6, 1> quadric = normal.selfadjointView<Eigen::Lower>().ldlt().solve(rhs);
    // The Hessian [2 c3, c4; c4, 2 c5]'s eigenvalue of largest magnitude, in closed form.
    const double mean_curvature = quadric[3] + quadric[5];
    const double curvature = std::abs(mean_curvature) + std::hypot(quadric[3] - quadric[5], quadric[4]);
    if (!quadric.allFinite() || curvature > sc.max_top_curvature_per_m) continue;
    // The centre from the disc's outline where it meets empty cells, not the cells' centroid: a
    // top cut by a neighbour or by the image border lost cells on one side, which moved the
    // centroid by up to 7 mm. The outline cells fitted geometrically (every cell of the disc
    // inside), those off the circle by more than rim_band_m trimmed (the cut's chord, the contact
    // with a neighbour) and the rest fitted again.
    ws.wall.clear();
    ws.disc_interior.clear();
    for (int i = 0; i < grid.width * grid.height; ++i) {
      if (ws.top_grid[static_cast<std::size_t>(i)] != label) continue;
      const int x = i % grid.width, y = i / grid.width;
      const Vec2 cell_center = grid.origin + grid.cell * Vec2(x + 0.5, y + 0.5);
      const bool outline = (x > 0 && ws.top_grid[static_cast<std::size_t>(i - 1)] == -2) ||
                           (x + 1 < grid.width && ws.top_grid[static_cast<std::size_t>(i + 1)] == -2) ||
                           (y > 0 && ws.top_grid[static_cast<std::size_t>(i - grid.width)] == -2) ||
                           (y + 1 < grid.height && ws.top_grid[static_cast<std::size_t>(i + grid.width)] == -2);
      (outline ? ws.wall : ws.disc_interior).push_back(cell_center);
    }
    Circle2 outline_circle{.center = center, .radius = radius};
    for (int pass = 0; pass < 2 && ws.wall.size() >= sc.min_top_points; ++pass) {
      outline_circle = fit_circle_geometric(ws.wall, ws.disc_interior, outline_circle);
      std::erase_if(ws.wall, [&](const Vec2& p) { return std::abs((p - outline_circle.center).norm() - outline_circle.radius) > sc.rim_band_m; });
    }
    if (ws.wall.size() < sc.min_top_points) continue;
    double outline_residual = 0.0;
    for (const Vec2& p : ws.wall) outline_residual += std::pow((p - outline_circle.center).norm() - outline_circle.radius, 2);
    const double outline_rms = std::sqrt(outline_residual / static_cast<double>(ws.wall.size()));
    Circle2 circle{.center = outline_circle.center, .radius = radius};
    ws.scratch.clear();
    for (const Vec2& p : ws.top) ws.scratch.push_back((p - circle.center).norm());
    circle.radius = quantile_in_place(ws.scratch, 0.98);
    if (circle.radius < config.r_min || circle.radius > config.r_max ||
        area < sc.min_disc_fill * std::numbers::pi * circle.radius * circle.radius) {
      continue;
    }
    std::erase_if(ws.top, [&](const Vec2& p) { return (p - circle.center).norm() < 0.8 * circle.radius; });
    circle.rms_error = outline_rms;
    const CircleSupport support = circle_support(ws.top, circle, sc.min_sector_points);
    DetectedCylinder cylinder;
    cylinder.axis = plane.plane.normal;
    cylinder.pca_axis = plane.plane.normal;
    cylinder.radius = circle.radius;
    cylinder.height = height;
    cylinder.center = plane.T_world_plane * Eigen::Vector3d(circle.center.x(), circle.center.y(), 0.5 * height);
    cylinder.points = points * stride;
    cylinder.mean = sum3 / static_cast<double>(points);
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
