#include "apple/skills/drive_planner.hpp"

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

void DrivePlanner::reset_grid() {
  grid_ = hall_grid_;
  planner_.grid_changed();
  smoother_.grid_changed();
}

void DrivePlanner::block(const Pose2& pose, const Eigen::Vector2d& half_m) {
  nav::block_rectangle(grid_, pose, half_m + Eigen::Vector2d::Constant(clearance_m_));
  planner_.grid_changed();
  smoother_.grid_changed();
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
