#include "apple/eval/tracking_drive.hpp"

#include <fmt/core.h>

#include <chrono>
#include <cmath>

#include "apple/core/se3.hpp"
#include "apple/eval/plan_queries.hpp"
#include "apple/hqp/solver.hpp"
#include "apple/nav/lattice.hpp"
#include "apple/nav/tricycle.hpp"
#include "apple/sim/world.hpp"

namespace apple::eval {
namespace {

double milliseconds(std::chrono::steady_clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); }

// The truck in the world with its localization: wheel odometry every physics step, NDT-MCL at
// every lidar scan, and the estimate between scans carried forward by the odometry.
class LocalizedTruck {
 public:
  LocalizedTruck(sim::World& world, const nav::NdtMap& map, const TrackingDriveConfig& config, std::uint64_t seed)
      : world_(world), truck_(world.truck()), lidar_(world.lidar()), config_(config), mcl_(map, config.mcl, seed) {
    (void)truck_.read(state_);
    odometry_.emplace(truck_.info().geometry, Pose2{}, state_.drive_wheel_angle_rad, state_.steering_rad);
    const Pose2 truth = planar_pose(world_.T_world_base());
    mcl_.initialize(truth, config.initial_sigma_m, config.initial_sigma_rad);
    estimate_at_scan_ = truth;
    scan_period_s_ = 1.0 / lidar_.info().rate_hz;
    next_scan_s_ = world_.time_s() + scan_period_s_;
  }

  void step() {
    world_.step();
    if (truck_.read(state_) == interfaces::TruckStatus::kOk) (void)odometry_->update(state_.drive_wheel_angle_rad, state_.steering_rad);
    if (world_.time_s() + 1e-9 < next_scan_s_) return;
    next_scan_s_ += scan_period_s_;
    if (lidar_.capture(scan_) == interfaces::LidarStatus::kOk) {
      const Pose2 odometry = odometry_->pose();
      (void)nav::scan_points(scan_, lidar_.info(), relative_pose(odometry, odometry_at_scan_), config_.points, points_);
      const nav::MclUpdate update = mcl_.update(points_, scan_.T_base_lidar.translation(), odometry);
      estimate_at_scan_ = update.estimate.mean;
      odometry_at_scan_ = odometry;
    }
  }
  void step_for(double seconds) {
    const double until = world_.time_s() + seconds;
    while (world_.time_s() < until) step();
  }

  /// The last scan's estimate moved on by the odometry since.
  [[nodiscard]] Pose2 estimate() const { return compose(estimate_at_scan_, relative_pose(odometry_at_scan_, odometry_->pose())); }
  [[nodiscard]] Pose2 truth() const { return planar_pose(world_.T_world_base()); }
  [[nodiscard]] const interfaces::TruckState& state() const { return state_; }
  [[nodiscard]] double time_s() const { return world_.time_s(); }

 private:
  sim::World& world_;
  interfaces::TruckDriver& truck_;
  interfaces::Lidar& lidar_;
  const TrackingDriveConfig& config_;
  nav::NdtMcl mcl_;
  interfaces::TruckState state_;
  std::optional<nav::WheelOdometry> odometry_;
  Pose2 estimate_at_scan_;
  Pose2 odometry_at_scan_;
  interfaces::LidarScan scan_;
  std::vector<Eigen::Vector3d> points_;
  double scan_period_s_ = 0.1;
  double next_scan_s_ = 0.0;
};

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
  const nav::CollisionGrid grid = hall_collision_grid(hall, set.collision_cell_m(), config.clearance_m);
  nav::LatticePlanner planner(set, grid, {.time_budget_s = config.plan_budget_s});
  nav::PathSmoother smoother(grid, footprint, info.geometry, info.limits);
  nav::MpcTracker tracker(info.geometry, info.limits, config.mpc);
  hqp::HqpWorkspace cold(tracker.stack().n, 6 * config.mpc.steps, 2);
  const std::vector<PlanQuery> goals = random_plan_queries(planner, grid, 50 * config.routes, 5.0, seed);

  LocalizedTruck localized(world, map, config, seed);
  localized.step_for(config.settle_s);
  TrackingDriveResult result;
  double squared_error_sum = 0.0;
  std::size_t next_goal = 0;
  for (int r = 0; r < config.routes; ++r) {
    TrackingRoute route{.start = localized.estimate()};
    while (next_goal < goals.size() && std::hypot(goals[next_goal].goal.x_m - route.start.x_m, goals[next_goal].goal.y_m - route.start.y_m) <
                                           config.min_route_m) {
      ++next_goal;
    }
    if (next_goal == goals.size()) break;
    route.goal = goals[next_goal++].goal;
    const nav::PlannedPath plan = planner.plan(route.start, route.goal);
    route.plan = plan.status;
    if (plan.status != nav::PlanStatus::kFound) {
      say(fmt::format("route {}: no plan ({})", r, nav::to_string(plan.status)));
      result.routes.push_back(std::move(route));
      continue;
    }
    route.lattice = nav::path_points(plan, set, grid);
    const nav::SmoothedPath smoothed = smoother.smooth(route.lattice, route.start, route.goal, localized.state().steering_rad);
    route.smooth = smoothed.status;
    route.path = smoothed.points;
    tracker.set_path(route.path);
    route.length_m = tracker.path().length_m();
    route.profile_duration_s = tracker.path().duration_s();
    const double began = localized.time_s();
    const double give_up = began + route.profile_duration_s + config.route_margin_s;
    double next_control = began;
    while (localized.time_s() < give_up) {
      if (localized.time_s() + 1e-9 >= next_control) {
        next_control += config.control_period_s;
        const Pose2 estimate = localized.estimate();
        const interfaces::TruckState& state = localized.state();
        const nav::TrackCommand c = tracker.command(estimate, {state.speed_m_s, state.steering_rad}, config.control_period_s);
        route.end = c.status;
        (void)truck.command(c.drive);
        if (c.status != nav::TrackStatus::kTracking) break;
        TrackingSample sample{.route = r, .t_s = localized.time_s(), .truth = localized.truth(), .estimate = estimate};
        const nav::TimedPath::Offset offset = tracker.path().offset_of(sample.truth, c.progress_m, 0.5, &tracker.path().segments()[static_cast<std::size_t>(c.segment)]);
        sample.lateral_m = offset.lateral_m;
        sample.heading_rad = offset.heading_rad;
        sample.reference_speed_m_s = tracker.path().at_time(tracker.path().time_at(c.progress_m)).speed_m_s;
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
