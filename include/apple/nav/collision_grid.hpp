#pragma once
// The planner's collision grid: the hall as blocked and free cells at the lattice's collision
// resolution, and the footprint test at any pose (for planners without precomputed swept cells,
// the smoother and the tracker).

#include <Eigen/Core>

#include <cmath>
#include <cstdint>
#include <vector>

#include "apple/core/pose2.hpp"
#include "apple/nav/footprint.hpp"
#include "apple/nav/occupancy_grid.hpp"

namespace apple::nav {

/// The planner's view of the hall: cells of the PrimitiveSet's collision size, blocked or free.
/// The lattice's grid points are the cells' corners: lattice point (i, j) is at
/// origin + (i, j) * resolution, the minimum corner of cell (i, j) * cells_per_lattice_cell.
struct CollisionGrid {
  double cell_m = 0.1;
  Eigen::Vector2d origin_m = Eigen::Vector2d::Zero();  // map frame
  int width = 0;                                       // cells along x
  int height = 0;                                      // cells along y
  std::vector<std::uint8_t> blocked;                   // (height x width), index x + width y; nonzero: blocked

  /// Outside the grid counts as blocked.
  [[nodiscard]] bool is_blocked(int x, int y) const {
    return x < 0 || y < 0 || x >= width || y >= height ||
           blocked[static_cast<std::size_t>(x) + static_cast<std::size_t>(width) * static_cast<std::size_t>(y)] != 0;
  }
};

/// The cells [x0, x1] x [y0, y1] of a grid of `cell_m` (cell (0, 0)'s minimum corner at the
/// origin) that hold the bounding box of a rectangle: centre `centre_m`, half extents `half_m`
/// along its own axes, turned by `theta_rad`.
struct CellBounds {
  int x0 = 0;
  int x1 = -1;
  int y0 = 0;
  int y1 = -1;
};
[[nodiscard]] inline CellBounds rectangle_cell_bounds(double cell_m, const Eigen::Vector2d& centre_m, const Eigen::Vector2d& half_m,
                                                      double theta_rad) {
  const double c = std::abs(std::cos(theta_rad));
  const double s = std::abs(std::sin(theta_rad));
  const double ex = half_m.x() * c + half_m.y() * s;
  const double ey = half_m.x() * s + half_m.y() * c;
  return {.x0 = static_cast<int>(std::floor((centre_m.x() - ex) / cell_m)), .x1 = static_cast<int>(std::floor((centre_m.x() + ex) / cell_m)),
          .y0 = static_cast<int>(std::floor((centre_m.y() - ey) / cell_m)), .y1 = static_cast<int>(std::floor((centre_m.y() + ey) / cell_m))};
}

/// Calls visit(x, y) for every cell of that grid the rectangle covers in part (separating axes:
/// the grid's, within the bounding box, and the rectangle's), until visit returns false. Returns
/// false if it was stopped. The one rasterisation of swept cells, footprint tests and hall grids.
template <typename Visit>
bool for_each_covered_cell(double cell_m, const Eigen::Vector2d& centre_m, const Eigen::Vector2d& half_m, double theta_rad, Visit&& visit) {
  const double c = std::cos(theta_rad);
  const double s = std::sin(theta_rad);
  const double half_cell_on_axis = 0.5 * cell_m * (std::abs(c) + std::abs(s));
  const CellBounds b = rectangle_cell_bounds(cell_m, centre_m, half_m, theta_rad);
  for (int y = b.y0; y <= b.y1; ++y) {
    for (int x = b.x0; x <= b.x1; ++x) {
      const double dx = (x + 0.5) * cell_m - centre_m.x();
      const double dy = (y + 0.5) * cell_m - centre_m.y();
      if (std::abs(c * dx + s * dy) > half_m.x() + half_cell_on_axis || std::abs(-s * dx + c * dy) > half_m.y() + half_cell_on_axis) continue;
      if (!visit(x, y)) return false;
    }
  }
  return true;
}

/// Blocks every cell of `grid` that the rectangle of half extents `half_m` at `pose` (its centre and
/// heading, map frame) covers in part: what perception reports, a pallet or a person, put into the
/// planner's view. Cells outside the grid are skipped.
inline void block_rectangle(CollisionGrid& grid, const Pose2& pose, const Eigen::Vector2d& half_m) {
  (void)for_each_covered_cell(grid.cell_m, Eigen::Vector2d(pose.x_m, pose.y_m) - grid.origin_m, half_m, pose.theta_rad, [&](int x, int y) {
    if (x >= 0 && y >= 0 && x < grid.width && y < grid.height) {
      grid.blocked[static_cast<std::size_t>(x) + static_cast<std::size_t>(grid.width) * static_cast<std::size_t>(y)] = 1;
    }
    return true;
  });
}

/// The collision grid of `grid` at `cell_m` (which must divide the occupancy grid's resolution),
/// with the same origin: a fine cell is blocked when its coarse cell is occupied, or unknown and
/// `unknown_is_blocked`. Throws std::invalid_argument for a cell that does not divide it.
[[nodiscard]] CollisionGrid collision_grid_from(const OccupancyGrid2D& grid, double cell_m, bool unknown_is_blocked = true);

/// Whether `footprint` at `pose` (map frame) overlaps a blocked cell or leaves the grid: every
/// cell that a rectangle of the footprint covers in part is tested (separating axes). Allocates
/// nothing.
[[nodiscard]] bool footprint_blocked(const CollisionGrid& grid, const Footprint& footprint, const Pose2& pose);

}  // namespace apple::nav
