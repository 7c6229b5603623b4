#include "apple/nav/clearance_field.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "apple/nav/distance_transform.hpp"

namespace apple::nav {

ClearanceField::ClearanceField(const CollisionGrid& grid)
    : cell_m_(grid.cell_m),
      // One ring of blocked cells around the grid: off the grid counts as blocked.
      origin_m_(grid.origin_m - Eigen::Vector2d::Constant(grid.cell_m)),
      width_(grid.width + 2),
      height_(grid.height + 2) {
  const auto cells = static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_);
  std::vector<std::uint8_t> blocked(cells);
  std::vector<std::uint8_t> free(cells);
  for (int y = 0; y < height_; ++y) {
    for (int x = 0; x < width_; ++x) {
      const std::size_t i = static_cast<std::size_t>(x) + static_cast<std::size_t>(width_) * static_cast<std::size_t>(y);
      blocked[i] = grid.is_blocked(x - 1, y - 1) ? 1 : 0;
      free[i] = blocked[i] ? 0 : 1;
    }
  }
  std::vector<double> to_blocked;
  std::vector<double> to_free;
  squared_distance_transform(blocked, width_, height_, to_blocked);
  squared_distance_transform(free, width_, height_, to_free);
  signed_m_.resize(cells);
  // Half a cell less than between centres: a free cell beside a blocked one is half a cell from
  // its edge, so the field is zero on the cells' common edge and has slope 1 across it. A grid
  // without free cells has no finite distance to one: its blocked cells get a large negative.
  const double far_cells = static_cast<double>(width_ + height_);
  for (std::size_t i = 0; i < cells; ++i) {
    const double cells_away = blocked[i] ? -std::min(std::sqrt(to_free[i]), far_cells) : std::sqrt(to_blocked[i]);
    signed_m_[i] = static_cast<float>((cells_away - std::copysign(0.5, cells_away)) * cell_m_);
  }
}

double ClearanceField::centre_value(int x, int y) const {
  return signed_m_[static_cast<std::size_t>(x) + static_cast<std::size_t>(width_) * static_cast<std::size_t>(y)];
}

Clearance ClearanceField::at(const Eigen::Vector2d& point_m) const {
  // In cell-centre coordinates: centre (i, j) at (i, j).
  const Eigen::Vector2d u = (point_m - origin_m_) / cell_m_ - Eigen::Vector2d::Constant(0.5);
  const Eigen::Vector2d clamped(std::clamp(u.x(), 0.0, width_ - 1.0), std::clamp(u.y(), 0.0, height_ - 1.0));
  const int ix = std::min(static_cast<int>(clamped.x()), width_ - 2);
  const int iy = std::min(static_cast<int>(clamped.y()), height_ - 2);
  const double fx = clamped.x() - ix;
  const double fy = clamped.y() - iy;
  const double v00 = centre_value(ix, iy);
  const double v10 = centre_value(ix + 1, iy);
  const double v01 = centre_value(ix, iy + 1);
  const double v11 = centre_value(ix + 1, iy + 1);
  Clearance c;
  c.distance_m = (1.0 - fy) * ((1.0 - fx) * v00 + fx * v10) + fy * ((1.0 - fx) * v01 + fx * v11);
  c.gradient = Eigen::Vector2d((1.0 - fy) * (v10 - v00) + fy * (v11 - v01), (1.0 - fx) * (v01 - v00) + fx * (v11 - v10)) / cell_m_;
  const Eigen::Vector2d beyond_m = (u - clamped) * cell_m_;
  if (const double d = beyond_m.norm(); d > 0.0) {
    // Along a clamped axis the interpolation does not change; the distance beyond does.
    if (beyond_m.x() != 0.0) c.gradient.x() = 0.0;
    if (beyond_m.y() != 0.0) c.gradient.y() = 0.0;
    c.distance_m -= d;
    c.gradient -= beyond_m / d;
  }
  return c;
}

}  // namespace apple::nav
