#pragma once
// How far a point of the floor is from the nearest blocked cell of a collision grid, as a smooth
// enough function for an optimiser: the signed distance between cell centres (positive in free
// cells: to the nearest blocked cell's centre; negative in blocked ones: minus the distance to the
// nearest free cell's centre), interpolated bilinearly between the centres, with its gradient.
// Off the grid counts as blocked, as in the collision grid. The path smoother's collision
// constraints read it (path_smoother.hpp).

#include <Eigen/Core>

#include <vector>

#include "apple/nav/collision_grid.hpp"

namespace apple::nav {

struct Clearance {
  double distance_m = 0.0;
  Eigen::Vector2d gradient = Eigen::Vector2d::Zero();  // d distance / d point (map frame), 1
};

class ClearanceField {
 public:
  /// Built in O(cells) by two exact distance transforms (distance_transform.hpp). A grid without
  /// blocked cells gets the distance to its edge, beyond which everything counts as blocked.
  explicit ClearanceField(const CollisionGrid& grid);

  /// At `point_m` (map frame). Beyond the outermost cell centres the field continues linearly
  /// with the outermost gradient towards the edge, so it keeps falling off the grid.
  [[nodiscard]] Clearance at(const Eigen::Vector2d& point_m) const;

  [[nodiscard]] double cell_m() const { return cell_m_; }

 private:
  [[nodiscard]] double centre_value(int x, int y) const;

  double cell_m_ = 0.1;
  Eigen::Vector2d origin_m_ = Eigen::Vector2d::Zero();
  int width_ = 0;
  int height_ = 0;
  std::vector<float> signed_m_;  // (height x width) at the cell centres, index x + width y
};

}  // namespace apple::nav
