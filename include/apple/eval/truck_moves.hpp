#pragma once
// The truck's moves as the dock and stand evaluations make them, on a LocalizedTruck: a planned
// drive (lattice, smoother, MPC on the localization) and a straight line (nav::follow_line, on the
// localization or the odometry), each run at the control rate until it ends. One place for the
// loops the mission's drive skill will take over.

#include <functional>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "apple/core/pose2.hpp"
#include "apple/eval/localized_truck.hpp"
#include "apple/nav/collision_grid.hpp"
#include "apple/nav/footprint.hpp"
#include "apple/nav/lattice.hpp"
#include "apple/nav/lattice_planner.hpp"
#include "apple/nav/mpc_tracker.hpp"
#include "apple/nav/pallet_docking.hpp"
#include "apple/nav/path_smoother.hpp"
#include "apple/sim/scenario.hpp"

namespace apple::eval {

struct TruckMoveConfig {
  nav::MpcConfig mpc;
  double control_period_s = 0.02;  // 50 Hz
  double clearance_m = 0.1;        // obstacles of the planner's grid grown by this
  double plan_budget_s = 0.3;
  double drive_margin_s = 20.0;    // a drive is given up this long after its profile's duration,
  double stall_s = 4.0;            // or when it has not got 1 cm farther along its path in this long
  double line_timeout_s = 60.0;    // a straight line is given up after this
  int drives = 3;                  // planned drives to one goal, each from where the last stopped short
  double back_off_m = 0.5;         // straight ahead or back out of the planner's clearance before replanning
};

/// A path planned and smoothed for the robot's outline (robot_footprint) in the hall's grid, with
/// what perception reported put into it (block).
struct PlannedDrive {
  nav::PlanStatus plan = nav::PlanStatus::kUnreachable;
  nav::SmoothStatus smooth = nav::SmoothStatus::kNoPath;
  std::vector<nav::PathPoint> points;  // smoothed, or the lattice path the smoother fell back to
  double length_m = 0.0;
};

class HallPlanner {
 public:
  HallPlanner(const sim::Scenario& hall, const TruckMoveConfig& config);
  /// Back to the hall as built.
  void reset_grid();
  /// A rectangle (centre and heading, half extents) blocked, grown by the clearance.
  void block(const Pose2& pose, const Eigen::Vector2d& half_m);
  /// Whether the robot's outline at `pose` is free in the grid (clearance included).
  [[nodiscard]] bool free(const Pose2& pose) const;
  /// From `from` (with the truck's `steering_rad`) to `goal`.
  [[nodiscard]] PlannedDrive plan(const Pose2& from, const Pose2& goal, double steering_rad);
  [[nodiscard]] const nav::Footprint& footprint() const { return footprint_; }

 private:
  double clearance_m_;
  nav::Footprint footprint_;
  nav::PrimitiveSet set_;
  nav::CollisionGrid hall_grid_;
  nav::CollisionGrid grid_;
  nav::LatticePlanner planner_;
  nav::PathSmoother smoother_;
};

/// Commands a stop and steps `seconds`.
void stop_truck(LocalizedTruck& truck, double seconds);
/// Tracks `path` with the MPC on the localization's estimate until it ends, or its profile's
/// duration and the margin pass, or it stalls (no progress for stall_s: the tracker can stand still
/// beside its reference where a sharp turn left it off the path); then stops. The tracker's last
/// status (kTracking when given up: replan from where it stands; kEndMissed for a path of fewer
/// than two points, planned from the goal's own lattice state).
nav::TrackStatus track_path(LocalizedTruck& truck, std::span<const nav::PathPoint> path, const TruckMoveConfig& config);
/// Which pose a straight line is followed on.
enum class LineFrame : bool { kMap, kOdometry };
/// Drives along the line to `end` (in `frame`), forwards or backwards, until arrived or the
/// timeout; then stops. Whether it arrived.
bool follow_line(LocalizedTruck& truck, const Pose2& end, bool forwards, LineFrame frame, const nav::LineFollowerConfig& line,
                 const TruckMoveConfig& config);

/// A truck that stopped inside the planner's clearance (off its path after a sharp turn) cannot
/// plan from there (kStartBlocked): it drives straight ahead or back by `distance_m`, whichever end
/// is free in `planner`'s grid (ahead first), on its localization. Whether it found a free end and
/// got there.
bool back_off(LocalizedTruck& truck, const HallPlanner& planner, double distance_m, const nav::LineFollowerConfig& line,
              const TruckMoveConfig& config);

/// How drive_to ended.
struct DriveResult {
  nav::PlanStatus plan = nav::PlanStatus::kFound;  // of the last plan; not kFound: no path from where it stood
  nav::TrackStatus end = nav::TrackStatus::kNoPath;  // of the last drive (kNoPath: none driven)
  nav::SmoothStatus smooth = nav::SmoothStatus::kNoPath;  // of the last drive's path
  int drives = 0;
};
/// Plans and tracks to `goal` until `done(last drive's status)` holds (asked before each plan,
/// with kNoPath before the first), at most config.drives times, each from where the last stopped
/// short (stalled, off its path after a sharp turn, beside a lattice path's end); a truck that
/// stopped inside the planner's clearance backs off first (back_off, on `back_off_line`).
DriveResult drive_to(LocalizedTruck& truck, HallPlanner& planner, const Pose2& goal, const std::function<bool(nav::TrackStatus)>& done,
                     const nav::LineFollowerConfig& back_off_line, const TruckMoveConfig& config);

}  // namespace apple::eval
