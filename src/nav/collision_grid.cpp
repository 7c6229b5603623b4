#include "apple/nav/collision_grid.hpp"

#include <fmt/core.h>

#include <cmath>
#include <stdexcept>

namespace apple::nav {

CollisionGrid collision_grid_from(const OccupancyGrid2D& grid, double cell_m, bool unknown_is_blocked) {
  const double ratio = grid.resolution_m / cell_m;
  const int per = static_cast<int>(std::lround(ratio));
  if (!(cell_m > 0.0) || per < 1 || std::abs(ratio - per) > 1e-9 * ratio) {
    throw std::invalid_argument(fmt::format("collision_grid_from: a cell of {} m does not divide the grid's {} m", cell_m, grid.resolution_m));
  }
  CollisionGrid out{.cell_m = cell_m, .origin_m = grid.origin_m, .width = grid.width * per, .height = grid.height * per, .blocked = {}};
  out.blocked.assign(static_cast<std::size_t>(out.width) * static_cast<std::size_t>(out.height), 0);
  for (int y = 0; y < out.height; ++y) {
    for (int x = 0; x < out.width; ++x) {
      const GridCell c = grid.at(x / per, y / per);
      out.blocked[static_cast<std::size_t>(x) + static_cast<std::size_t>(out.width) * static_cast<std::size_t>(y)] =
          c == GridCell::kOccupied || (c == GridCell::kUnknown && unknown_is_blocked) ? 1 : 0;
    }
  }
  return out;
}

bool footprint_blocked(const CollisionGrid& grid, const Footprint& footprint, const Pose2& pose) {
  const double c = std::cos(pose.theta_rad);
  const double s = std::sin(pose.theta_rad);
  for (const Rectangle& r : footprint.parts) {
    const Eigen::Vector2d half(0.5 * (r.x_max_m - r.x_min_m), 0.5 * (r.y_max_m - r.y_min_m));
    const double lx = 0.5 * (r.x_max_m + r.x_min_m);
    const double ly = 0.5 * (r.y_max_m + r.y_min_m);
    // The rectangle's centre in the grid's frame.
    const Eigen::Vector2d centre(pose.x_m - grid.origin_m.x() + c * lx - s * ly, pose.y_m - grid.origin_m.y() + s * lx + c * ly);
    const CellBounds b = rectangle_cell_bounds(grid.cell_m, centre, half, pose.theta_rad);
    if (b.x0 < 0 || b.y0 < 0 || b.x1 >= grid.width || b.y1 >= grid.height) return true;
    const bool free = for_each_covered_cell(grid.cell_m, centre, half, pose.theta_rad, [&](int x, int y) {
      return grid.blocked[static_cast<std::size_t>(x) + static_cast<std::size_t>(grid.width) * static_cast<std::size_t>(y)] == 0;
    });
    if (!free) return true;
  }
  return false;
}

}  // namespace apple::nav
