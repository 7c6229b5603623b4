#include "apple/skills/drive_planner.hpp"

#include <algorithm>
#include <utility>

namespace apple::skills {

DrivePlanner::DrivePlanner(nav::PrimitiveSet set, nav::CollisionGrid hall_grid, const nav::Footprint& footprint,
                           const interfaces::TricycleGeometry& geometry, const interfaces::TricycleLimits& limits, const DrivePlannerConfig& config)
    : clearance_m_(config.clearance_m),
      footprint_(footprint),
      set_(std::move(set)),
      hall_grid_(std::move(hall_grid)),
      grid_(hall_grid_),
      planner_(set_, grid_, {.time_budget_s = config.plan_budget_s}),
      smoother_(grid_, footprint_, geometry, limits) {}

void DrivePlanner::grid_changed() {
  planner_.grid_changed();
  smoother_.grid_changed();
}

void DrivePlanner::reset_grid() {
  blocks_.clear();
  grid_ = hall_grid_;
  grid_changed();
}

DrivePlanner::BlockId DrivePlanner::block(const Pose2& pose, const Eigen::Vector2d& half_m) {
  blocks_.push_back({.id = next_block_++, .pose = pose, .half_m = half_m});
  nav::block_rectangle(grid_, pose, half_m + Eigen::Vector2d::Constant(clearance_m_));
  grid_changed();
  return blocks_.back().id;
}

void DrivePlanner::unblock(BlockId id) {
  const auto found = std::find_if(blocks_.begin(), blocks_.end(), [id](const Block& b) { return b.id == id; });
  if (found == blocks_.end()) return;
  blocks_.erase(found);
  // Cells two blocks share cannot be told apart: the grid is drawn again from the hall.
  grid_ = hall_grid_;
  for (const Block& b : blocks_) nav::block_rectangle(grid_, b.pose, b.half_m + Eigen::Vector2d::Constant(clearance_m_));
  grid_changed();
}

bool DrivePlanner::free(const Pose2& pose) const { return !nav::footprint_blocked(grid_, footprint_, pose); }

PlannedDrive DrivePlanner::plan(const Pose2& from, const Pose2& goal, double steering_rad) {
  PlannedDrive drive;
  const nav::PlannedPath plan = planner_.plan(from, goal);
  drive.plan = plan.status;
  if (plan.status != nav::PlanStatus::kFound) return drive;
  drive.lattice = nav::path_points(plan, set_, grid_);
  nav::SmoothedPath smoothed = smoother_.smooth(drive.lattice, from, goal, steering_rad);
  drive.smooth = smoothed.status;
  drive.points = std::move(smoothed.points);
  drive.length_m = smoothed.length_m;
  return drive;
}

}  // namespace apple::skills
