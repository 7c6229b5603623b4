#pragma once
// DrivePlanner: the truck's planning chain for one outline on one hall's grid, as the drive skills
// use it: the lattice planner (ARA* under a time budget) and the path smoother on a collision grid
// whose obstacles are grown by a clearance, with what perception reports (a pallet, a blocked
// aisle) put into the grid as blocks and taken out again one by one. Not thread-safe: one plan at
// a time (a skill runs it as a job while the truck stands), and the grid changes between plans.

#include <vector>

#include <Eigen/Core>

#include "apple/core/pose2.hpp"
#include "apple/interfaces/truck_driver.hpp"
#include "apple/nav/collision_grid.hpp"
#include "apple/nav/footprint.hpp"
#include "apple/nav/lattice.hpp"
#include "apple/nav/lattice_planner.hpp"
#include "apple/nav/path_smoother.hpp"

namespace apple::skills {

struct DrivePlannerConfig {
  double clearance_m = 0.1;     // the grid's obstacles are grown by this (and so are blocked rectangles)
  double plan_budget_s = 0.3;   // ARA*'s time budget
};

/// A path planned and smoothed for the planner's outline, or why not.
struct PlannedDrive {
  nav::PlanStatus plan = nav::PlanStatus::kUnreachable;
  nav::SmoothStatus smooth = nav::SmoothStatus::kNoPath;
  std::vector<nav::PathPoint> lattice;  // the lattice path planned
  std::vector<nav::PathPoint> points;   // smoothed, or the lattice path the smoother fell back to
  double length_m = 0.0;
};

class DrivePlanner {
 public:
  /// `hall_grid`: the hall's obstacles already grown by config.clearance_m, on the set's
  /// collision cell. The set's first footprint is the one planned for.
  DrivePlanner(nav::PrimitiveSet set, nav::CollisionGrid hall_grid, const nav::Footprint& footprint,
               const interfaces::TricycleGeometry& geometry, const interfaces::TricycleLimits& limits, const DrivePlannerConfig& config = {});
  // The planner and smoother hold references to the set and the grid inside.
  DrivePlanner(const DrivePlanner&) = delete;
  DrivePlanner& operator=(const DrivePlanner&) = delete;

  /// Names one block for unblock(); 0 is none.
  using BlockId = int;
  /// Back to the hall as built: every block removed.
  void reset_grid();
  /// A rectangle (centre and heading, half extents) blocked, grown by the clearance.
  BlockId block(const Pose2& pose, const Eigen::Vector2d& half_m);
  /// Removes one block (the others stay); an unknown id does nothing.
  void unblock(BlockId id);
  /// Whether the outline at `pose` is free in the grid (clearance included).
  [[nodiscard]] bool free(const Pose2& pose) const;
  /// From `from` (the truck's steering angle `steering_rad`) to `goal`.
  [[nodiscard]] PlannedDrive plan(const Pose2& from, const Pose2& goal, double steering_rad);

  [[nodiscard]] const nav::Footprint& footprint() const { return footprint_; }
  [[nodiscard]] double clearance_m() const { return clearance_m_; }
  [[nodiscard]] const nav::PrimitiveSet& primitives() const { return set_; }
  [[nodiscard]] const nav::CollisionGrid& grid() const { return grid_; }
  [[nodiscard]] const nav::LatticePlanner& lattice_planner() const { return planner_; }

 private:
  struct Block {
    BlockId id = 0;
    Pose2 pose{};
    Eigen::Vector2d half_m = Eigen::Vector2d::Zero();
  };
  void grid_changed();

  double clearance_m_;
  std::vector<Block> blocks_;
  BlockId next_block_ = 1;
  nav::Footprint footprint_;
  nav::PrimitiveSet set_;
  nav::CollisionGrid hall_grid_;
  nav::CollisionGrid grid_;
  nav::LatticePlanner planner_;
  nav::PathSmoother smoother_;
};

}  // namespace apple::skills
