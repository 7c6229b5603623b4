// apple eval drive [--scenario S] [--size WxH] [--seed N] [--routes N] [--obstacle-route K] [--out DIR]
// [--json]: the
// truck's whole driving chain in simulation (docs/nav.md, "Tracking"): a generated hall mapped by
// the mapping drive, then seeded routes planned from the localization's estimate, smoothed and
// tracked by the MPC at 50 Hz on the localization (NDT-MCL and wheel odometry), one of them blocked
// on the way by a pallet put down on its path (stop, replan, drive on), measured against
// the simulator's truth. Writes DIR/drive.png, DIR/errors.png, DIR/heading_errors.png,
// DIR/samples.csv (every control tick) and DIR/summary.json.

#include <CLI/CLI.hpp>
#include <fmt/core.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <memory>
#include <numbers>

#include "apple/core/atomic_file.hpp"
#include "apple/core/log.hpp"
#include "apple/core/statistics.hpp"
#include "apple/eval/tracking_drive.hpp"
#include "apple/plot/line_plot.hpp"
#include "commands.hpp"
#include "exit_codes.hpp"
#include "hall_commands.hpp"

namespace apple::cli {
namespace {

struct DriveOptions {
  MappedHallOptions hall{.out = "drive_out"};
  int routes = 5;
  int obstacle_route = 1;
};

// Ticks count as "at normal speed" when the profile asks for at least this (the goals are
// for normal speed; the slow ends of a route are the docking's business).
constexpr double kNormalSpeed_m_s = 0.5;
constexpr double kDeg = 180.0 / std::numbers::pi;

nlohmann::json figures(const eval::TrackingDriveResult& r) {
  std::vector<double> lateral_cm;
  std::vector<double> heading_deg;
  std::vector<double> tracker_lateral_cm;
  std::vector<double> tracker_heading_deg;
  std::vector<double> moving_lateral_cm;
  std::vector<double> warm_ms;
  std::vector<double> cold_ms;
  std::vector<double> rebuilt_ms;
  std::vector<double> warm_iterations;
  std::vector<double> cold_iterations;
  for (const eval::TrackingSample& s : r.samples) {
    if (s.steering_in_place) continue;
    warm_ms.push_back(s.solve_ms);
    warm_iterations.push_back(s.iterations);
    if (s.cold_solve_ms > 0.0) {
      cold_ms.push_back(s.cold_solve_ms);
      rebuilt_ms.push_back(s.rebuilt_solve_ms);
      cold_iterations.push_back(s.cold_iterations);
    }
    if (std::abs(s.reference_speed_m_s) > 0.05) moving_lateral_cm.push_back(100.0 * std::abs(s.lateral_m));
    if (std::abs(s.reference_speed_m_s) < kNormalSpeed_m_s) continue;
    lateral_cm.push_back(100.0 * std::abs(s.lateral_m));
    heading_deg.push_back(kDeg * std::abs(s.heading_rad));
    tracker_lateral_cm.push_back(100.0 * std::abs(s.tracker_lateral_m));
    tracker_heading_deg.push_back(kDeg * std::abs(s.tracker_heading_rad));
  }
  std::map<std::string, int> ends;
  std::vector<double> end_cm;
  std::vector<double> end_deg;
  int arrived = 0;
  double driven = 0.0;
  for (const eval::TrackingRoute& route : r.routes) {
    ++ends[nav::to_string(route.end)];
    if (route.end != nav::TrackStatus::kArrived) continue;
    ++arrived;
    driven += route.length_m;
    end_cm.push_back(100.0 * route.end_position_error_m);
    end_deg.push_back(kDeg * route.end_heading_error_rad);
  }
  auto max_of = [](const std::vector<double>& v) { return v.empty() ? 0.0 : *std::max_element(v.begin(), v.end()); };
  return {{"routes", r.routes.size()},
          {"arrived", arrived},
          {"route_ends", ends},
          {"driven_m", driven},
          {"normal_speed_ticks", lateral_cm.size()},
          {"lateral_cm_median", percentile(lateral_cm, 0.5)},
          {"lateral_cm_p95", percentile(lateral_cm, 0.95)},
          {"lateral_cm_max", max_of(lateral_cm)},
          {"heading_deg_median", percentile(heading_deg, 0.5)},
          {"heading_deg_p95", percentile(heading_deg, 0.95)},
          {"heading_deg_max", max_of(heading_deg)},
          {"tracker_lateral_cm_p95", percentile(tracker_lateral_cm, 0.95)},
          {"tracker_lateral_cm_max", max_of(tracker_lateral_cm)},
          {"tracker_heading_deg_p95", percentile(tracker_heading_deg, 0.95)},
          {"tracker_heading_deg_max", max_of(tracker_heading_deg)},
          {"moving_lateral_cm_max", max_of(moving_lateral_cm)},
          {"end_position_cm_median", percentile(end_cm, 0.5)},
          {"end_position_cm_max", max_of(end_cm)},
          {"end_heading_deg_max", max_of(end_deg)},
          {"localization_rmse_cm", 100.0 * r.localization_rmse_m},
          {"mpc_solve_ms", {{"warm_median", percentile(warm_ms, 0.5)}, {"warm_p99", percentile(warm_ms, 0.99)}, {"warm_max", max_of(warm_ms)},
                            {"warm_iterations_median", percentile(warm_iterations, 0.5)},
                            {"cold_median", percentile(cold_ms, 0.5)}, {"cold_p99", percentile(cold_ms, 0.99)},
                            {"cold_iterations_median", percentile(cold_iterations, 0.5)},
                            {"rebuilt_median", percentile(rebuilt_ms, 0.5)}, {"rebuilt_p99", percentile(rebuilt_ms, 0.99)}}}};
}


void write_pictures(const std::filesystem::path& out, const sim::Scenario& hall, const eval::TrackingDriveResult& r, std::uint64_t seed) {
  plot::Series lattice{.name = "planned (lattice)"};
  plot::Series tracked{.name = "smoothed (tracked; the driven line lies on it)"};
  plot::Series driven{.name = "driven (truth)"};
  plot::Series obstacles{.name = "pallet put down on the path (in the planner's grid)"};
  for (const eval::TrackingRoute& route : r.routes) {
    for (const nav::PathPoint& p : route.lattice) append(lattice, p.pose.x_m, p.pose.y_m);
    gap(lattice);
    for (const nav::PathPoint& p : route.path) append(tracked, p.pose.x_m, p.pose.y_m);
    gap(tracked);
    if (route.obstacle_placed) {
      const double c = std::cos(route.obstacle.theta_rad);
      const double s = std::sin(route.obstacle.theta_rad);
      for (const auto& [u, v] : {std::pair{-0.4, -0.6}, {0.4, -0.6}, {0.4, 0.6}, {-0.4, 0.6}, {-0.4, -0.6}}) {
        append(obstacles, route.obstacle.x_m + c * u - s * v, route.obstacle.y_m + s * u + c * v);
      }
      gap(obstacles);
    }
  }
  int route = -1;
  plot::Series lateral{.name = "lateral error, truth against the path [cm]"};
  plot::Series localization{.name = "localization error [cm]"};
  plot::Series heading{.name = "heading error, truth against the path [deg]"};
  plot::Series tracker_heading{.name = "heading error, estimate against the path: the tracker's view [deg]"};
  for (const eval::TrackingSample& s : r.samples) {
    if (s.route != route) {
      gap(driven);
      route = s.route;
    }
    append(driven, s.truth.x_m, s.truth.y_m);
    append(lateral, s.t_s, 100.0 * s.lateral_m);
    append(localization, s.t_s, 100.0 * std::hypot(s.estimate.x_m - s.truth.x_m, s.estimate.y_m - s.truth.y_m));
    append(heading, s.t_s, kDeg * s.heading_rad);
    append(tracker_heading, s.t_s, kDeg * s.tracker_heading_rad);
  }
  plot::write_line_plot_png(out / "drive.png", {.title = fmt::format("Planned, smoothed and driven routes (hall seed {})", seed),
                                                .x_label = "x [m]", .y_label = "y [m]",
                                                .series = {hall_outline(hall), lattice, tracked, driven, obstacles}, .width_px = 1200, .height_px = 800});
  plot::write_line_plot_png(out / "errors.png", {.title = "Tracking and localization errors over the drive (every 20 ms tick)",
                                                 .x_label = "time [s]", .y_label = "error [cm]", .series = {lateral, localization}});
  plot::write_line_plot_png(out / "heading_errors.png", {.title = "Heading error over the drive (every 20 ms tick)", .x_label = "time [s]",
                                                         .y_label = "heading error [deg]", .series = {heading, tracker_heading}});
}

int run_drive(const DriveOptions& options) {
  auto log = make_console_log();
  const std::optional<MappedHall> mapped = open_mapped_hall(options.hall, "eval drive", *log);
  if (!mapped) return kExitUsage;
  const sim::Scenario& hall = mapped->hall;
  const Eigen::Vector2d size = mapped->size_m;
  const std::filesystem::path out(options.hall.out);

  eval::TrackingDriveConfig config;
  config.routes = options.routes;
  config.obstacle_route = options.obstacle_route;
  const eval::TrackingDriveResult result =
      eval::run_tracking_drive(hall, mapped->mapper->map(), config, options.hall.seed, [&](const std::string& line) { log->info("  {}", line); });
  nlohmann::json summary = figures(result);
  summary["seed"] = options.hall.seed;
  summary["hall_size_m"] = {size.x(), size.y()};
  summary["control_rate_hz"] = 1.0 / config.drive.control_period_s;
  summary["horizon_s"] = config.drive.mpc.steps * config.drive.mpc.step_s;
  nlohmann::json routes = nlohmann::json::array();
  std::vector<double> route_lateral(result.routes.size(), 0.0);
  std::vector<double> route_heading(result.routes.size(), 0.0);
  for (const eval::TrackingSample& s : result.samples) {
    if (s.steering_in_place || std::abs(s.reference_speed_m_s) < kNormalSpeed_m_s) continue;
    const auto k = static_cast<std::size_t>(s.route);
    route_lateral[k] = std::max(route_lateral[k], 100.0 * std::abs(s.lateral_m));
    route_heading[k] = std::max(route_heading[k], kDeg * std::abs(s.heading_rad));
  }
  for (std::size_t k = 0; k < result.routes.size(); ++k) {
    const eval::TrackingRoute& r = result.routes[k];
    routes.push_back({{"plan", nav::to_string(r.plan)}, {"smooth", nav::to_string(r.smooth)}, {"end", nav::to_string(r.end)},
                      {"lateral_cm_max", route_lateral[k]}, {"heading_deg_max", route_heading[k]},
                      {"obstacle_placed", r.obstacle_placed}, {"replans", r.replans}, {"obstacle_touched", r.obstacle_touched},
                      {"length_m", r.length_m}, {"duration_s", r.duration_s}, {"profile_duration_s", r.profile_duration_s},
                      {"goal", {r.goal.x_m, r.goal.y_m, r.goal.theta_rad}}, {"end_position_error_m", r.end_position_error_m},
                      {"end_heading_error_deg", kDeg * r.end_heading_error_rad}});
  }
  summary["route_list"] = routes;
  write_file_atomically(out / "summary.json", summary.dump(2) + "\n");
  std::string csv = "route,t_s,truth_x_m,truth_y_m,truth_theta_rad,estimate_x_m,estimate_y_m,estimate_theta_rad,lateral_m,heading_rad,"
                    "tracker_lateral_m,tracker_heading_rad,reference_speed_m_s,speed_m_s,solve_ms,cold_solve_ms,iterations,steering_in_place\n";
  for (const eval::TrackingSample& t : result.samples) {
    csv += fmt::format("{},{:.3f},{:.4f},{:.4f},{:.5f},{:.4f},{:.4f},{:.5f},{:.5f},{:.5f},{:.5f},{:.5f},{:.3f},{:.3f},{:.4f},{:.4f},{},{}\n", t.route,
                       t.t_s, t.truth.x_m, t.truth.y_m, t.truth.theta_rad, t.estimate.x_m, t.estimate.y_m, t.estimate.theta_rad, t.lateral_m,
                       t.heading_rad, t.tracker_lateral_m, t.tracker_heading_rad, t.reference_speed_m_s, t.speed_m_s, t.solve_ms, t.cold_solve_ms, t.iterations, t.steering_in_place ? 1 : 0);
  }
  write_file_atomically(out / "samples.csv", csv);
  write_pictures(out, hall, result, options.hall.seed);
  if (options.hall.json) {
    fmt::print("{}\n", summary.dump(2));
  } else {
    const nlohmann::json& solve = summary["mpc_solve_ms"];
    log->info("eval drive: {} of {} routes arrived ({:.0f} m); at normal speed lateral median {:.2f} cm, p95 {:.2f}, max {:.2f} cm; heading "
              "median {:.2f} deg, max {:.2f} deg (the tracker's own view: lateral max {:.2f} cm, heading max {:.2f} deg); end {:.1f} cm "
              "median, {:.1f} cm max; localization RMSE {:.1f} cm",
              summary["arrived"].get<int>(), result.routes.size(), summary["driven_m"].get<double>(), summary["lateral_cm_median"].get<double>(),
              summary["lateral_cm_p95"].get<double>(), summary["lateral_cm_max"].get<double>(), summary["heading_deg_median"].get<double>(),
              summary["heading_deg_max"].get<double>(), summary["tracker_lateral_cm_max"].get<double>(),
              summary["tracker_heading_deg_max"].get<double>(), summary["end_position_cm_median"].get<double>(),
              summary["end_position_cm_max"].get<double>(), summary["localization_rmse_cm"].get<double>());
    log->info("  MPC solve (25 steps, 50 variables): warm median {:.3f} ms, p99 {:.3f} ms; cold {:.3f} / {:.3f} ms; rebuilt {:.3f} / {:.3f} ms",
              solve["warm_median"].get<double>(), solve["warm_p99"].get<double>(), solve["cold_median"].get<double>(),
              solve["cold_p99"].get<double>(), solve["rebuilt_median"].get<double>(), solve["rebuilt_p99"].get<double>());
    log->info("  wrote {}/{{summary.json, samples.csv, drive.png, errors.png, heading_errors.png}}", out.string());
  }
  return summary["arrived"].get<int>() == static_cast<int>(result.routes.size()) ? kExitOk : kExitNotFound;
}

}  // namespace

void add_eval_drive_command(CLI::App& eval, int& exit_code) {
  auto options = std::make_shared<DriveOptions>();
  auto* cmd = eval.add_subcommand("drive", "Plan, smooth and track seeded routes in a mapped, generated hall, localized by NDT-MCL");
  add_mapped_hall_options(*cmd, options->hall, "Seed of the hall, the routes and the localization");
  cmd->add_option("--routes", options->routes, "Routes driven one after the other")->check(CLI::Range(1, 1000));
  cmd->add_option("--obstacle-route", options->obstacle_route,
                  "On this route (0-based; -1: none) a pallet is put down on the path ahead: the truck stops, replans and drives on")
      ->check(CLI::Range(-1, 1000));
  cmd->callback([options, &exit_code] { exit_code = run_drive(*options); });
}

}  // namespace apple::cli
