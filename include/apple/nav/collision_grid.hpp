#pragma once
// The planner's collision grid: the hall as blocked and free cells at the lattice's collision
// resolution, and the footprint test at any pose (for planners without precomputed swept cells,
// the smoother and the tracker).

#include <Eigen/Core>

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

/// The collision grid of `grid` at `cell_m` (which must divide the occupancy grid's resolution),
/// with the same origin: a fine cell is blocked when its coarse cell is occupied, or unknown and
/// `unknown_is_blocked`. Throws std::invalid_argument for a cell that does not divide it.
[[nodiscard]] CollisionGrid collision_grid_from(const OccupancyGrid2D& grid, double cell_m, bool unknown_is_blocked = true);

/// Whether `footprint` at `pose` (map frame) overlaps a blocked cell or leaves the grid: every
/// cell that a rectangle of the footprint covers in part is tested (separating axes). Allocates
/// nothing.
[[nodiscard]] bool footprint_blocked(const CollisionGrid& grid, const Footprint& footprint, const Pose2& pose);

}  // namespace apple::nav
