#include "apple/eval/tracking_drive.hpp"

#include <fmt/core.h>

#include <chrono>
#include <cmath>

#include "apple/core/se3.hpp"
#include "apple/eval/localized_truck.hpp"
#include "apple/eval/plan_queries.hpp"
#include "apple/hqp/solver.hpp"
#include "apple/nav/lattice.hpp"
#include "apple/nav/tricycle.hpp"
#include "apple/sim/world.hpp"

namespace apple::eval {
namespace {

double milliseconds(std::chrono::steady_clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); }

// A pallet (1.2 x 0.8 m) put down across the path at arc length `at_s_m` (its pose returned): its cells, grown by
// `margin_m`, blocked in `grid`, and as they are in `contact` (for the check that nothing touched
// it). Only the planner's grid holds it, as if perception had reported it: the physics does not.
Pose2 put_down_pallet(const nav::TimedPath& path, double at_s_m, double margin_m, nav::CollisionGrid& grid, nav::CollisionGrid& contact) {
  const Pose2 at = path.at_time(path.time_at(at_s_m)).pose;
  nav::block_rectangle(grid, at, Eigen::Vector2d(0.4 + margin_m, 0.6 + margin_m));
  nav::block_rectangle(contact, at, Eigen::Vector2d(0.4, 0.6));
  return at;
}

}  // namespace

TrackingDriveResult run_tracking_drive(const sim::Scenario& hall, const nav::NdtMap& map, const TrackingDriveConfig& config,
                                       std::uint64_t seed, const std::function<void(const std::string&)>& progress) {
  auto say = [&](const std::string& line) {
    if (progress) progress(line);
  };
  sim::World world(hall);
  interfaces::TruckDriver& truck = world.truck();
  const interfaces::TruckInfo info = truck.info();
  // The robot as it drives: the truck and the arm standing out to its side.
  const nav::Footprint footprint = robot_footprint(hall);
  const nav::PrimitiveSet set = nav::generate_primitives({}, info.geometry, info.limits, {footprint});
  nav::CollisionGrid grid = hall_collision_grid(hall, set.collision_cell_m(), config.clearance_m);
  nav::CollisionGrid contact = grid;  // only what is put down on a route, without margin
  std::fill(contact.blocked.begin(), contact.blocked.end(), 0);
  nav::LatticePlanner planner(set, grid, {.time_budget_s = config.plan_budget_s});
  nav::PathSmoother smoother(grid, footprint, info.geometry, info.limits);
  nav::MpcTracker tracker(info.geometry, info.limits, config.mpc);
  hqp::HqpWorkspace cold(tracker.stack().n, 6 * config.mpc.steps, 2);
  const std::vector<PlanQuery> goals = random_plan_queries(planner, grid, 50 * config.routes, 5.0, seed);

  LocalizedTruck localized(world, map, config.localization, seed);
  localized.step_for(config.settle_s);
  TrackingDriveResult result;
  double squared_error_sum = 0.0;
  std::size_t next_goal = 0;
  for (int r = 0; r < config.routes; ++r) {
    TrackingRoute route{.start = localized.estimate()};
    // The next goal far enough away and still free (a pallet put down on an earlier route may
    // stand on it).
    auto unsuitable = [&](const Pose2& goal) {
      return std::hypot(goal.x_m - route.start.x_m, goal.y_m - route.start.y_m) < config.min_route_m || planner.is_blocked(planner.snap(goal));
    };
    while (next_goal < goals.size() && unsuitable(goals[next_goal].goal)) ++next_goal;
    if (next_goal == goals.size()) break;
    route.goal = goals[next_goal++].goal;
    // Plans from where the localization puts the truck, smooths from there with the steering it
    // has, and hands the path to the tracker. False without a plan.
    auto plan_from_here = [&]() {
      const Pose2 from = localized.estimate();
      const nav::PlannedPath plan = planner.plan(from, route.goal);
      route.plan = plan.status;
      if (plan.status != nav::PlanStatus::kFound) return false;
      route.lattice = nav::path_points(plan, set, grid);
      const nav::SmoothedPath smoothed = smoother.smooth(route.lattice, from, route.goal, localized.state().steering_rad);
      route.smooth = smoothed.status;
      route.path = smoothed.points;
      tracker.set_path(route.path);
      return true;
    };
    if (!plan_from_here()) {
      say(fmt::format("route {}: no plan ({})", r, nav::to_string(route.plan)));
      result.routes.push_back(std::move(route));
      continue;
    }
    route.length_m = tracker.path().length_m();
    route.profile_duration_s = tracker.path().duration_s();
    const double began = localized.time_s();
    double give_up = began + route.profile_duration_s + config.route_margin_s;
    double next_control = began;
    bool stopping = false;  // for something on the path ahead, before replanning
    while (localized.time_s() < give_up) {
      if (localized.time_s() + 1e-9 >= next_control) {
        next_control += config.control_period_s;
        const Pose2 estimate = localized.estimate();
        const interfaces::TruckState& state = localized.state();
        nav::TrackCommand c = tracker.command(estimate, {state.speed_m_s, state.steering_rad}, config.control_period_s);
        route.end = c.status;
        if (c.status != nav::TrackStatus::kTracking) {
          (void)truck.command(c.drive);
          break;
        }
        const nav::ReferenceState reference = tracker.path().at_time(tracker.path().time_at(c.progress_m));
        if (r == config.obstacle_route && !route.obstacle_placed && c.progress_m >= config.obstacle_after_m &&
            tracker.path().length_m() - c.progress_m > config.obstacle_ahead_m + 3.0) {
          route.obstacle = put_down_pallet(tracker.path(), c.progress_m + config.obstacle_ahead_m, config.clearance_m, grid, contact);
          planner.grid_changed();
          smoother.grid_changed();
          route.obstacle_placed = true;
          say(fmt::format("route {}: a pallet put down on the path {:.1f} m ahead", r, config.obstacle_ahead_m));
        }
        // Something on the path within the braking distance and a margin: stop, then replan.
        const double braking_m = state.speed_m_s * state.speed_m_s / (2.0 * 0.5 * info.limits.max_acceleration_m_s2);
        if (!stopping && nav::distance_to_blocked(tracker.path(), c.progress_m, config.lookahead_m, grid, footprint) <= braking_m + config.stop_margin_m) {
          stopping = true;
        }
        if (stopping) {
          // Braking along the path: the speed to zero, the steering the path's own where the
          // truck is (held where it was, the truck left the bend it was in: 1.1 to 1.3 deg off
          // in the stop; the tracker's, which expects the profile's speed, turned 1.9 deg off).
          c.drive = {0.0, reference.steering_rad};
          if (std::abs(state.speed_m_s) < config.mpc.stopped_m_s) {
            stopping = false;
            ++route.replans;
            if (!plan_from_here()) {
              route.end = nav::TrackStatus::kNoPath;
              say(fmt::format("route {}: blocked, and no plan round it ({})", r, nav::to_string(route.plan)));
              break;
            }
            say(fmt::format("route {}: replanned round what blocks the path ({:.1f} m)", r, tracker.path().length_m()));
            give_up = localized.time_s() + tracker.path().duration_s() + config.route_margin_s;
            continue;
          }
        }
        (void)truck.command(c.drive);
        if (nav::footprint_blocked(contact, footprint, localized.truth())) route.obstacle_touched = true;
        TrackingSample sample{.route = r, .t_s = localized.time_s(), .truth = localized.truth(), .estimate = estimate};
        const nav::TimedPath::Offset offset = tracker.path().offset_of(sample.truth, c.progress_m, 0.5, &tracker.path().segments()[static_cast<std::size_t>(c.segment)]);
        sample.lateral_m = offset.lateral_m;
        sample.heading_rad = offset.heading_rad;
        sample.reference_speed_m_s = reference.speed_m_s;
        sample.speed_m_s = state.speed_m_s;
        sample.solve_ms = 1e3 * c.solve_seconds;
        sample.iterations = c.solver_iterations;
        sample.steering_in_place = c.steering_in_place;
        if (config.time_cold_solves && !c.steering_in_place) {
          auto t0 = std::chrono::steady_clock::now();
          sample.cold_iterations = hqp::solve(tracker.stack(), cold, {.warm_start = false}).iterations;
          sample.cold_solve_ms = milliseconds(std::chrono::steady_clock::now() - t0);
          t0 = std::chrono::steady_clock::now();
          hqp::HqpWorkspace fresh(tracker.stack().n, 6 * config.mpc.steps, 2);
          (void)hqp::solve(tracker.stack(), fresh, {.warm_start = false});
          sample.rebuilt_solve_ms = milliseconds(std::chrono::steady_clock::now() - t0);
        }
        squared_error_sum += std::pow(estimate.x_m - sample.truth.x_m, 2) + std::pow(estimate.y_m - sample.truth.y_m, 2);
        result.samples.push_back(sample);
      }
      localized.step();
    }
    (void)truck.command({0.0, localized.state().steering_rad});
    localized.step_for(0.5);
    route.duration_s = localized.time_s() - began;
    route.final_truth = localized.truth();
    route.end_position_error_m = std::hypot(route.final_truth.x_m - route.goal.x_m, route.final_truth.y_m - route.goal.y_m);
    route.end_heading_error_rad = std::abs(wrap_angle(route.final_truth.theta_rad - route.goal.theta_rad));
    say(fmt::format("route {}: {:.1f} m ({}), {} after {:.1f} s (profile {:.1f} s); end {:.1f} cm, {:.2f} deg from the goal", r,
                    route.length_m, nav::to_string(route.smooth), nav::to_string(route.end), route.duration_s, route.profile_duration_s,
                    100.0 * route.end_position_error_m, route.end_heading_error_rad * 180.0 / std::numbers::pi));
    result.routes.push_back(std::move(route));
  }
  (void)truck.command({});
  if (!result.samples.empty()) result.localization_rmse_m = std::sqrt(squared_error_sum / static_cast<double>(result.samples.size()));
  return result;
}

}  // namespace apple::eval
