#include "apple/eval/tracking_drive.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "apple/core/se3.hpp"
#include "apple/eval/localized_truck.hpp"
#include "apple/eval/plan_queries.hpp"
#include "apple/hqp/solver.hpp"
#include "apple/sim/world.hpp"

namespace apple::eval {
namespace {

double milliseconds(std::chrono::steady_clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); }

}  // namespace

TrackingDriveResult run_tracking_drive(const sim::Scenario& hall, const nav::NdtMap& map, const TrackingDriveConfig& config,
                                       std::uint64_t seed, const std::function<void(const std::string&)>& progress) {
  auto say = [&](const std::string& line) {
    if (progress) progress(line);
  };
  sim::World world(hall);
  const interfaces::TruckInfo info = world.truck().info();
  // The robot as it drives: the truck and the arm standing out to its side.
  skills::DrivePlanner planner = hall_drive_planner(hall, config.planner);
  nav::CollisionGrid contact = planner.grid();  // only what is put down on a route, without margin
  std::fill(contact.blocked.begin(), contact.blocked.end(), 0);
  const std::vector<PlanQuery> goals = random_plan_queries(planner.lattice_planner(), planner.grid(), 50 * config.routes, 5.0, seed);

  LocalizedTruck localized(world, map, config.localization, seed, {.control_period_s = config.drive.control_period_s});
  localized.hold(config.settle_s);
  skills::DriveToSkill drive(planner, localized.jobs(), info.geometry, info.limits, config.drive);
  hqp::HqpWorkspace cold(drive.tracker().stack().n, 6 * config.drive.mpc.steps, 2);
  TrackingDriveResult result;
  double squared_error_sum = 0.0;
  std::size_t next_goal = 0;
  for (int r = 0; r < config.routes; ++r) {
    TrackingRoute route{.start = localized.estimate()};
    // The next goal far enough away and still free (a pallet put down on an earlier route may
    // stand on it).
    auto unsuitable = [&](const Pose2& goal) {
      const nav::LatticePlanner& lattice = planner.lattice_planner();
      return std::hypot(goal.x_m - route.start.x_m, goal.y_m - route.start.y_m) < config.min_route_m || lattice.is_blocked(lattice.snap(goal));
    };
    while (next_goal < goals.size() && unsuitable(goals[next_goal].goal)) ++next_goal;
    if (next_goal == goals.size()) break;
    route.goal = goals[next_goal++].goal;
    drive.start(route.goal);
    const double began = localized.time_s();
    bool first_path = true;
    executive::LoopStatus status = executive::LoopStatus::kRunning;
    while (status == executive::LoopStatus::kRunning) {
      // The truth at the tick (the step ticks the skill first, then lets the control period pass).
      const Pose2 truth = localized.truth();
      status = localized.loop().step(drive);
      if (nav::footprint_blocked(contact, planner.footprint(), localized.truth())) route.obstacle_touched = true;
      if (!drive.tracking()) continue;
      const nav::TimedPath& path = drive.tracker().path();
      const nav::TrackCommand& c = drive.last_command();
      if (first_path) {
        first_path = false;
        route.length_m = path.length_m();
        route.profile_duration_s = path.duration_s();
      }
      if (r == config.obstacle_route && !route.obstacle_placed && c.progress_m >= config.obstacle_after_m &&
          path.length_m() - c.progress_m > config.obstacle_ahead_m + 3.0) {
        // A pallet (1.2 x 0.8 m) across the path: in the planner's grid as perception would report
        // it, and in the contact grid for the check that nothing touched it; the physics has none.
        route.obstacle = path.at_time(path.time_at(c.progress_m + config.obstacle_ahead_m)).pose;
        planner.block(route.obstacle, Eigen::Vector2d(0.4, 0.6));
        nav::block_rectangle(contact, route.obstacle, Eigen::Vector2d(0.4, 0.6));
        route.obstacle_placed = true;
        say(fmt::format("route {}: a pallet put down on the path {:.1f} m ahead", r, config.obstacle_ahead_m));
      }
      TrackingSample sample{.route = r, .t_s = localized.time_s(), .truth = truth, .estimate = localized.loop().input().T_map_base};
      const nav::TimedPath::Offset offset = path.offset_of(truth, c.progress_m, 0.5, &path.segments()[static_cast<std::size_t>(c.segment)]);
      sample.lateral_m = offset.lateral_m;
      sample.heading_rad = offset.heading_rad;
      const nav::TimedPath::Offset seen = path.offset_of(sample.estimate, c.progress_m, 0.5, &path.segments()[static_cast<std::size_t>(c.segment)]);
      sample.tracker_lateral_m = seen.lateral_m;
      sample.tracker_heading_rad = seen.heading_rad;
      sample.reference_speed_m_s = path.at_time(path.time_at(c.progress_m)).speed_m_s;
      sample.speed_m_s = localized.state().speed_m_s;
      sample.solve_ms = 1e3 * c.solve_seconds;
      sample.iterations = c.solver_iterations;
      sample.steering_in_place = c.steering_in_place;
      if (config.time_cold_solves && !c.steering_in_place) {
        const hqp::Stack& stack = drive.tracker().stack();
        auto t0 = std::chrono::steady_clock::now();
        sample.cold_iterations = hqp::solve(stack, cold, {.warm_start = false}).iterations;
        sample.cold_solve_ms = milliseconds(std::chrono::steady_clock::now() - t0);
        t0 = std::chrono::steady_clock::now();
        hqp::HqpWorkspace fresh(stack.n, 6 * config.drive.mpc.steps, 2);
        (void)hqp::solve(stack, fresh, {.warm_start = false});
        sample.rebuilt_solve_ms = milliseconds(std::chrono::steady_clock::now() - t0);
      }
      squared_error_sum += std::pow(sample.estimate.x_m - truth.x_m, 2) + std::pow(sample.estimate.y_m - truth.y_m, 2);
      result.samples.push_back(sample);
    }
    if (status == executive::LoopStatus::kDriverFault) throw std::runtime_error(fmt::format("tracking drive: {}", localized.loop().error()));
    const skills::DriveToResult& ended = drive.result();
    route.plan = ended.plan;
    route.smooth = ended.smooth;
    route.end = ended.plan == nav::PlanStatus::kFound ? ended.end : nav::TrackStatus::kNoPath;
    route.replans = ended.replans;
    route.lattice = drive.planned().lattice;
    route.path = drive.planned().points;
    if (ended.plan != nav::PlanStatus::kFound) say(fmt::format("route {}: {}", r, ended.reason));
    localized.hold(config.end_settle_s);
    route.duration_s = localized.time_s() - began;
    route.final_truth = localized.truth();
    route.end_position_error_m = std::hypot(route.final_truth.x_m - route.goal.x_m, route.final_truth.y_m - route.goal.y_m);
    route.end_heading_error_rad = std::abs(wrap_angle(route.final_truth.theta_rad - route.goal.theta_rad));
    say(fmt::format("route {}: {:.1f} m ({}), {} after {:.1f} s (profile {:.1f} s, {} replans); end {:.1f} cm, {:.2f} deg from the goal", r,
                    route.length_m, nav::to_string(route.smooth), nav::to_string(route.end), route.duration_s, route.profile_duration_s,
                    route.replans, 100.0 * route.end_position_error_m, route.end_heading_error_rad * 180.0 / std::numbers::pi));
    result.routes.push_back(std::move(route));
  }
  if (!result.samples.empty()) result.localization_rmse_m = std::sqrt(squared_error_sum / static_cast<double>(result.samples.size()));
  return result;
}

}  // namespace apple::eval
