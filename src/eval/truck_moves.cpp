#include "apple/eval/truck_moves.hpp"

#include "apple/eval/plan_queries.hpp"
#include "apple/sim/world.hpp"

namespace apple::eval {
namespace {

interfaces::TricycleGeometry truck_geometry(const sim::Scenario& hall) {
  return {.wheelbase_m = hall.catalog.truck.wheelbase_m, .drive_wheel_radius_m = 0.5 * hall.catalog.truck.drive_wheel_diameter_m};
}

}  // namespace

HallPlanner::HallPlanner(const sim::Scenario& hall, const TruckMoveConfig& config)
    : clearance_m_(config.clearance_m),
      footprint_(robot_footprint(hall)),
      set_(nav::generate_primitives({}, truck_geometry(hall), interfaces::TricycleLimits{}, {footprint_})),
      hall_grid_(hall_collision_grid(hall, set_.collision_cell_m(), config.clearance_m)),
      grid_(hall_grid_),
      planner_(set_, grid_, {.time_budget_s = config.plan_budget_s}),
      smoother_(grid_, footprint_, truck_geometry(hall), interfaces::TricycleLimits{}) {}

void HallPlanner::reset_grid() {
  grid_ = hall_grid_;
  planner_.grid_changed();
  smoother_.grid_changed();
}

void HallPlanner::block(const Pose2& pose, const Eigen::Vector2d& half_m) {
  nav::block_rectangle(grid_, pose, half_m + Eigen::Vector2d::Constant(clearance_m_));
  planner_.grid_changed();
  smoother_.grid_changed();
}

bool HallPlanner::free(const Pose2& pose) const { return !nav::footprint_blocked(grid_, footprint_, pose); }

PlannedDrive HallPlanner::plan(const Pose2& from, const Pose2& goal, double steering_rad) {
  PlannedDrive drive;
  const nav::PlannedPath plan = planner_.plan(from, goal);
  drive.plan = plan.status;
  if (plan.status != nav::PlanStatus::kFound) return drive;
  nav::SmoothedPath smoothed = smoother_.smooth(nav::path_points(plan, set_, grid_), from, goal, steering_rad);
  drive.smooth = smoothed.status;
  drive.points = std::move(smoothed.points);
  drive.length_m = smoothed.length_m;
  return drive;
}

void stop_truck(LocalizedTruck& truck, double seconds) {
  (void)truck.world().truck().command({0.0, truck.state().steering_rad});
  truck.step_for(seconds);
}

nav::TrackStatus track_path(LocalizedTruck& truck, std::span<const nav::PathPoint> path, const TruckMoveConfig& config) {
  // A plan from the goal's own lattice state has no motion: the truck stands beside the goal.
  if (path.size() < 2) return nav::TrackStatus::kEndMissed;
  const interfaces::TruckInfo info = truck.world().truck().info();
  nav::MpcTracker tracker(info.geometry, info.limits, config.mpc);
  tracker.set_path(path);
  const double give_up = truck.time_s() + tracker.path().duration_s() + config.drive_margin_s;
  double next_control = truck.time_s();
  nav::TrackStatus status = nav::TrackStatus::kTracking;
  double best_progress_m = -1.0, progressed_at_s = truck.time_s();
  while (truck.time_s() < give_up && truck.time_s() - progressed_at_s < config.stall_s) {
    if (truck.time_s() + 1e-9 >= next_control) {
      next_control += config.control_period_s;
      const interfaces::TruckState& state = truck.state();
      const nav::TrackCommand c = tracker.command(truck.estimate(), {state.speed_m_s, state.steering_rad}, config.control_period_s);
      (void)truck.world().truck().command(c.drive);
      status = c.status;
      if (status != nav::TrackStatus::kTracking) break;
      if (c.progress_m > best_progress_m + 0.01 || c.steering_in_place) {
        best_progress_m = std::max(best_progress_m, c.progress_m);
        progressed_at_s = truck.time_s();
      }
    }
    truck.step();
  }
  stop_truck(truck, 0.3);
  return status;
}

bool follow_line(LocalizedTruck& truck, const Pose2& end, bool forwards, LineFrame frame, const nav::LineFollowerConfig& line,
                 const TruckMoveConfig& config) {
  const interfaces::TricycleGeometry geometry = truck.world().truck().info().geometry;
  const double give_up = truck.time_s() + config.line_timeout_s;
  double next_control = truck.time_s();
  bool arrived = false;
  while (truck.time_s() < give_up && !arrived) {
    if (truck.time_s() + 1e-9 >= next_control) {
      next_control += config.control_period_s;
      const Pose2 pose = frame == LineFrame::kMap ? truck.estimate() : truck.odometry();
      const nav::LineCommand c = nav::follow_line(pose, end, forwards, geometry, line);
      (void)truck.world().truck().command(c.drive);
      arrived = c.status != nav::LineStatus::kFollowing;
    }
    truck.step();
  }
  stop_truck(truck, 0.3);
  return arrived;
}

bool back_off(LocalizedTruck& truck, const HallPlanner& planner, double distance_m, const nav::LineFollowerConfig& line,
              const TruckMoveConfig& config) {
  for (const double direction : {1.0, -1.0}) {
    const Pose2 end = compose(truck.estimate(), {direction * distance_m, 0.0, 0.0});
    if (planner.free(end)) return follow_line(truck, end, direction > 0.0, LineFrame::kMap, line, config);
  }
  return false;
}

DriveResult drive_to(LocalizedTruck& truck, HallPlanner& planner, const Pose2& goal, const std::function<bool(nav::TrackStatus)>& done,
                     const nav::LineFollowerConfig& back_off_line, const TruckMoveConfig& config) {
  DriveResult result;
  for (; result.drives < config.drives && !done(result.end); ++result.drives) {
    PlannedDrive drive = planner.plan(truck.estimate(), goal, truck.state().steering_rad);
    if (drive.plan == nav::PlanStatus::kStartBlocked && back_off(truck, planner, config.back_off_m, back_off_line, config)) {
      drive = planner.plan(truck.estimate(), goal, truck.state().steering_rad);
    }
    result.plan = drive.plan;
    if (drive.plan != nav::PlanStatus::kFound) break;
    result.smooth = drive.smooth;
    result.end = track_path(truck, drive.points, config);
  }
  return result;
}

}  // namespace apple::eval
