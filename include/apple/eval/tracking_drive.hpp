#pragma once
// The tracking evaluation of `apple eval drive` (docs/nav.md, "Tracking"): in a mapped hall the
// simulated truck drives seeded routes with skills::DriveToSkill through executive::TruckLoop: each
// planned for the robot's outline with its arm (robot_footprint, plan_queries.hpp) by the lattice
// planner from where the localization puts it, smoothed, and tracked by the MPC at the control
// rate; the pose the tracker
// sees is NDT-MCL's (10 Hz, on the map of the mapping drive) carried forward by the wheel
// odometry, so the plant's encoder errors and the localization's errors are both in the loop.
// Measured against the simulator's truth: the tracking errors along the path, the end pose, and
// the MPC's solve time warm (as used), cold (its active set forgotten) and rebuilt (a fresh
// workspace every tick, the authors' fresh qpOASES solve) on the same QPs.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "apple/core/pose2.hpp"
#include "apple/eval/localized_truck.hpp"
#include "apple/nav/lattice_planner.hpp"
#include "apple/nav/mpc_tracker.hpp"
#include "apple/nav/ndt_map.hpp"
#include "apple/nav/path_smoother.hpp"
#include "apple/skills/drive_planner.hpp"
#include "apple/skills/drive_to.hpp"
#include "apple/sim/scenario.hpp"

namespace apple::eval {

struct TrackingDriveConfig {
  // One planned drive per route (the drive's own replans for a blocked path aside), given up
  // route_margin_s after its profile's duration.
  skills::DriveToConfig drive{.drive_margin_s = 30.0, .drives = 1};
  skills::DrivePlannerConfig planner{.clearance_m = 0.1, .plan_budget_s = 0.2};
  LocalizationConfig localization;
  int routes = 5;
  double min_route_m = 8.0;            // straight distance from the truck to a route's goal
  double settle_s = 1.5;               // standing at the start while the localization settles
  double end_settle_s = 0.2;           // standing after a route before its end errors are measured
  bool time_cold_solves = true;        // also solve every tick's QP cold and rebuilt, for the comparison
  // The blocked path: on route `obstacle_route` (-1: none), once the truck is obstacle_after_m
  // along, a pallet is put down across its path obstacle_ahead_m ahead (in the planner's grid, as
  // perception would report it); the drive skill brakes for it and plans round it.
  int obstacle_route = -1;
  double obstacle_after_m = 3.0;
  double obstacle_ahead_m = 5.0;
};

/// One control tick.
struct TrackingSample {
  int route = 0;
  double t_s = 0.0;
  Pose2 truth{};
  Pose2 estimate{};               // what the tracker saw
  double lateral_m = 0.0;         // the truth against the path (left positive)
  double heading_rad = 0.0;
  // The estimate against the path: the tracker's own view. The truth's errors are these plus the
  // localization's; on a bend of curvature k an along-track localization error d alone turns into
  // a heading error k d against the path at the true position.
  double tracker_lateral_m = 0.0;
  double tracker_heading_rad = 0.0;
  double reference_speed_m_s = 0.0;
  double speed_m_s = 0.0;         // encoder
  double solve_ms = 0.0;          // warm (the command's)
  double cold_solve_ms = 0.0;     // the same QP, active set forgotten
  double rebuilt_solve_ms = 0.0;  // the same QP, a fresh workspace
  int iterations = 0;
  int cold_iterations = 0;
  bool steering_in_place = false;
};

struct TrackingRoute {
  Pose2 start{};                  // the estimate it was planned from
  Pose2 goal{};
  nav::PlanStatus plan = nav::PlanStatus::kUnreachable;
  nav::SmoothStatus smooth = nav::SmoothStatus::kNoPath;
  nav::TrackStatus end = nav::TrackStatus::kNoPath;  // the tracker's last status
  double length_m = 0.0;          // of the path first planned
  double profile_duration_s = 0.0;
  double duration_s = 0.0;        // until arrived or given up
  Pose2 final_truth{};
  double end_position_error_m = 0.0;  // truth against the goal
  double end_heading_error_rad = 0.0;
  std::vector<nav::PathPoint> lattice{};  // the (last) planned path
  std::vector<nav::PathPoint> path{};     // what was tracked last (smoothed, or the lattice path)
  bool obstacle_placed = false;   // a pallet was put down on this route's path
  Pose2 obstacle{};               // its centre, its 1.2 m across the path
  int replans = 0;                // for a blocked path (the drive skill's)
  bool obstacle_touched = false;  // the truth's footprint overlapped it
};

struct TrackingDriveResult {
  std::vector<TrackingRoute> routes;
  std::vector<TrackingSample> samples;
  double localization_rmse_m = 0.0;  // of the estimate the tracker saw, over the ticks
};

/// Drives `config.routes` seeded routes in a World of `hall` localized in `map` (its frame the
/// hall's: the mapping drive's, from the truck's start). `progress` gets a line per route.
[[nodiscard]] TrackingDriveResult run_tracking_drive(const sim::Scenario& hall, const nav::NdtMap& map, const TrackingDriveConfig& config,
                                                     std::uint64_t seed, const std::function<void(const std::string&)>& progress = {});

}  // namespace apple::eval
