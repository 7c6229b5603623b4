// apple eval plan [--scenario S] [--size WxH] [--halls N] [--queries N] [--seed N] [--budget-ms T]
// [--loaded] [--out DIR] [--json]: the lattice planner on seeded random queries in generated
// warehouse halls (docs/nav.md, "Lattice planner"): success, planning time, path length and
// reversals, with the cross-hall queries apart; and the path smoother on every path found: its
// status, time, end-pose error and length. Writes DIR/paths.png (hall 0 from above with some of
// its lattice and smoothed paths) and DIR/summary.json.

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
#include "apple/eval/plan_queries.hpp"
#include "apple/nav/lattice.hpp"
#include "apple/nav/lattice_planner.hpp"
#include "apple/nav/path_smoother.hpp"
#include "apple/plot/line_plot.hpp"
#include "commands.hpp"
#include "hall_commands.hpp"
#include "exit_codes.hpp"

namespace apple::cli {
namespace {

struct PlanOptions {
  std::string scenario;  // empty: scenarios/warehouse.yaml under the data root
  std::string root;
  std::string size;      // "WxH" m; empty: the scenario's hall
  int halls = 3;
  int queries = 200;
  std::uint64_t seed = 1;
  double budget_ms = 50.0;
  bool loaded = false;
  std::string out = "plan_out";
  bool json = false;
};

// The truck keeps this far from what it passes (added to every obstacle of the grid).
constexpr double kClearance_m = 0.1;
// Queries start and end this far apart at least; "cross-hall" ones span half the hall's length.
constexpr double kMinQueryDistance_m = 5.0;

// Paths at least this long count as "30 m" in the smoother's figures (the 30 m path).
constexpr double kLongPath_m = 25.0;

struct QueryResult {
  eval::PlanQuery query;
  nav::PlannedPath path;
  nav::SmoothedPath smoothed;  // of a found path
  double straight_m = 0.0;
  bool cross_hall = false;
};

// The smoother's figures over the found paths.
nlohmann::json smoothing_figures(const std::vector<QueryResult>& results) {
  std::map<std::string, int> statuses;
  std::vector<double> ms;
  std::vector<double> long_ms;
  std::vector<double> iterations;
  std::vector<double> length_ratio;
  double worst_position = 0.0;
  double worst_heading = 0.0;
  for (const QueryResult& r : results) {
    if (r.path.status != nav::PlanStatus::kFound) continue;
    ++statuses[nav::to_string(r.smoothed.status)];
    ms.push_back(1e3 * r.smoothed.seconds);
    iterations.push_back(r.smoothed.iterations);
    if (r.path.length_m >= kLongPath_m) long_ms.push_back(1e3 * r.smoothed.seconds);
    if (r.smoothed.status != nav::SmoothStatus::kSmoothed) continue;
    length_ratio.push_back(r.smoothed.length_m / r.path.length_m);
    worst_position = std::max(worst_position, r.smoothed.end_position_error_m);
    worst_heading = std::max(worst_heading, r.smoothed.end_heading_error_rad);
  }
  return {{"statuses", statuses},
          {"smoothed", length_ratio.size()},
          {"time_ms_median", percentile(ms, 0.5)},
          {"time_ms_p95", percentile(ms, 0.95)},
          {"long_paths", long_ms.size()},
          {"long_path_time_ms_median", percentile(long_ms, 0.5)},
          {"iterations_median", percentile(iterations, 0.5)},
          {"end_position_error_m_max", worst_position},
          {"end_heading_error_deg_max", worst_heading * 180.0 / std::numbers::pi},
          {"length_ratio_median", percentile(length_ratio, 0.5)}};
}

nlohmann::json figures(const std::vector<QueryResult>& results) {
  std::vector<double> ms;
  std::vector<double> first_ms;
  std::vector<double> cross_first_ms;
  std::vector<double> expansions;
  std::vector<double> cross_ms;
  std::vector<double> length;
  std::vector<double> epsilon;
  double reversals = 0.0;
  std::map<std::string, int> statuses;
  for (const QueryResult& r : results) {
    ++statuses[nav::to_string(r.path.status)];
    if (r.path.status != nav::PlanStatus::kFound) continue;
    ms.push_back(1e3 * r.path.seconds);
    first_ms.push_back(1e3 * r.path.first_path_seconds);
    expansions.push_back(r.path.first_path_expansions);
    if (r.cross_hall) {
      cross_ms.push_back(1e3 * r.path.seconds);
      cross_first_ms.push_back(1e3 * r.path.first_path_seconds);
    }
    length.push_back(r.path.length_m);
    epsilon.push_back(r.path.epsilon);
    reversals += r.path.reversals;
  }
  const double found = static_cast<double>(ms.size());
  return {{"queries", results.size()},
          {"found", ms.size()},
          {"success_rate", results.empty() ? 0.0 : found / static_cast<double>(results.size())},
          {"statuses", statuses},
          {"time_ms_median", percentile(ms, 0.5)},
          {"time_ms_p95", percentile(ms, 0.95)},
          {"first_path_ms_median", percentile(first_ms, 0.5)},
          {"first_path_ms_p95", percentile(first_ms, 0.95)},
          {"first_path_expansions_median", percentile(expansions, 0.5)},
          {"cross_hall_found", cross_ms.size()},
          {"cross_hall_time_ms_median", percentile(cross_ms, 0.5)},
          {"cross_hall_first_path_ms_median", percentile(cross_first_ms, 0.5)},
          {"length_m_median", percentile(length, 0.5)},
          {"epsilon_median", percentile(epsilon, 0.5)},
          {"reversals_per_path", found > 0.0 ? reversals / found : 0.0},
          {"smoothing", smoothing_figures(results)}};
}

int run_plan(const PlanOptions& options) {
  auto log = make_console_log();
  const sim::Scenario base = load_base_scenario(options.scenario, options.root);
  const Eigen::Vector2d size = options.size.empty() ? base.hall_size_m : parse_hall_size(options.size, 500.0);
  const std::filesystem::path out(options.out);
  if (std::string error; !create_output_folder(out, error)) {
    log->error("eval plan: cannot create the output folder '{}': {}", out.string(), error);
    return kExitUsage;
  }
  const nav::PrimitiveSet set = nav::generate_primitives({}, {}, {}, {nav::unloaded_footprint(), nav::loaded_footprint()});
  const nav::PlannerConfig config{.footprint = options.loaded ? 1 : 0, .time_budget_s = 1e-3 * options.budget_ms};
  // The free-space cost tables depend on the primitives only: built once for every hall.
  const auto costs = std::make_shared<const nav::FreeSpaceCosts>(set);
  log->info("eval plan: {} halls of {:.0f} x {:.0f} m, {} queries, {} primitives, budget {:.0f} ms, {} footprint", options.halls, size.x(),
            size.y(), options.queries, set.primitives.size(), options.budget_ms, options.loaded ? "loaded" : "unloaded");

  std::vector<QueryResult> all;
  nlohmann::json halls = nlohmann::json::array();
  std::vector<plot::Series> picture;
  for (int h = 0; h < options.halls; ++h) {
    const sim::Scenario hall = eval::generated_hall(base, options.seed + static_cast<std::uint64_t>(h), size);
    const nav::CollisionGrid grid = eval::hall_collision_grid(hall, set.collision_cell_m(), kClearance_m);
    nav::LatticePlanner planner(set, grid, config, costs);
    nav::PathSmoother smoother(grid, set.footprints[static_cast<std::size_t>(config.footprint)], set.geometry, set.limits);
    const int count = options.queries / options.halls + (h < options.queries % options.halls ? 1 : 0);
    const std::vector<eval::PlanQuery> queries =
        eval::random_plan_queries(planner, grid, count, kMinQueryDistance_m, options.seed * 1000 + static_cast<std::uint64_t>(h));
    std::vector<QueryResult> results;
    for (const eval::PlanQuery& q : queries) {
      QueryResult r{.query = q, .path = planner.plan(q.start, q.goal), .smoothed = {}, .straight_m = std::hypot(q.goal.x_m - q.start.x_m, q.goal.y_m - q.start.y_m)};
      r.cross_hall = r.straight_m >= 0.5 * size.x();
      if (r.path.status == nav::PlanStatus::kFound) r.smoothed = smoother.smooth(nav::path_points(r.path, set, grid), q.start, q.goal);
      results.push_back(std::move(r));
    }
    nlohmann::json f = figures(results);
    // Every query without a path, with its reason, so that it can be replayed.
    nlohmann::json failures = nlohmann::json::array();
    for (const QueryResult& r : results) {
      if (r.path.status == nav::PlanStatus::kFound) continue;
      const Pose2& a = r.query.start;
      const Pose2& b = r.query.goal;
      failures.push_back({{"status", nav::to_string(r.path.status)},
                          {"start", {a.x_m, a.y_m, a.theta_rad}},
                          {"goal", {b.x_m, b.y_m, b.theta_rad}},
                          {"expansions", r.path.expansions}});
    }
    f["failures"] = failures;
    log->info("  hall {} (seed {}): {} of {} found, first path median {:.1f} ms (p95 {:.1f}), ARA* end median {:.1f} ms; {} smoothed, "
              "median {:.1f} ms",
              h, options.seed + static_cast<std::uint64_t>(h), f["found"].get<int>(), results.size(), f["first_path_ms_median"].get<double>(),
              f["first_path_ms_p95"].get<double>(), f["time_ms_median"].get<double>(), f["smoothing"]["smoothed"].get<int>(),
              f["smoothing"]["time_ms_median"].get<double>());
    halls.push_back(f);
    if (h == 0) {
      picture.push_back(hall_outline(hall));
      plot::Series lattice{.name = "lattice paths (6 of hall 0)"};
      plot::Series smooth{.name = "smoothed"};
      int drawn = 0;
      for (const QueryResult& r : results) {
        if (r.path.status != nav::PlanStatus::kFound || drawn == 6) continue;
        auto append = [](plot::Series& series, const std::vector<nav::PathPoint>& points) {
          for (const nav::PathPoint& p : points) {
            series.x.push_back(p.pose.x_m);
            series.y.push_back(p.pose.y_m);
          }
          series.x.push_back(std::numeric_limits<double>::quiet_NaN());
          series.y.push_back(std::numeric_limits<double>::quiet_NaN());
        };
        append(lattice, nav::path_points(r.path, set, grid));
        if (r.smoothed.status == nav::SmoothStatus::kSmoothed) append(smooth, r.smoothed.points);
        ++drawn;
      }
      picture.push_back(std::move(lattice));
      picture.push_back(std::move(smooth));
    }
    all.insert(all.end(), std::make_move_iterator(results.begin()), std::make_move_iterator(results.end()));
  }
  nlohmann::json summary = figures(all);
  summary["halls"] = halls;
  summary["hall_size_m"] = {size.x(), size.y()};
  summary["seed"] = options.seed;
  summary["budget_ms"] = options.budget_ms;
  summary["footprint"] = options.loaded ? "loaded" : "unloaded";
  summary["primitives"] = set.primitives.size();

  write_file_atomically(out / "summary.json", summary.dump(2) + "\n");
  plot::write_line_plot_png(out / "paths.png", {.title = fmt::format("Planned and smoothed paths in hall 0 ({:.0f} x {:.0f} m, seed {})", size.x(), size.y(), options.seed),
                                                .x_label = "x [m]", .y_label = "y [m]", .series = picture, .width_px = 1200, .height_px = 800});
  if (options.json) {
    fmt::print("{}\n", summary.dump(2));
  } else {
    log->info("eval plan: {} of {} found ({:.1f} %); first path median {:.1f} ms, p95 {:.1f} ms (cross-hall: {} found, median "
              "{:.1f} ms); ARA* end median {:.1f} ms; length median {:.1f} m, {:.2f} reversals per path",
              summary["found"].get<int>(), all.size(), 100.0 * summary["success_rate"].get<double>(),
              summary["first_path_ms_median"].get<double>(), summary["first_path_ms_p95"].get<double>(), summary["cross_hall_found"].get<int>(),
              summary["cross_hall_first_path_ms_median"].get<double>(), summary["time_ms_median"].get<double>(),
              summary["length_m_median"].get<double>(), summary["reversals_per_path"].get<double>());
    const nlohmann::json& sm = summary["smoothing"];
    log->info("eval plan: smoother: {} of {} smoothed, time median {:.1f} ms, p95 {:.1f} ms ({} paths >= {:.0f} m: median {:.1f} ms); end "
              "error at most {:.1e} m and {:.1e} deg; length {:.3f} of the lattice path's (median)",
              sm["smoothed"].get<int>(), summary["found"].get<int>(), sm["time_ms_median"].get<double>(), sm["time_ms_p95"].get<double>(),
              sm["long_paths"].get<int>(), kLongPath_m, sm["long_path_time_ms_median"].get<double>(), sm["end_position_error_m_max"].get<double>(),
              sm["end_heading_error_deg_max"].get<double>(), sm["length_ratio_median"].get<double>());
    log->info("  wrote {}/{{summary.json, paths.png}}", out.string());
  }
  return kExitOk;
}

}  // namespace

void add_eval_plan_command(CLI::App& eval, int& exit_code) {
  auto options = std::make_shared<PlanOptions>();
  auto* cmd = eval.add_subcommand("plan", "The lattice planner on seeded random queries in generated warehouse halls");
  cmd->add_option("--scenario", options->scenario, "Scenario YAML the halls start from (default: scenarios/warehouse.yaml)")->check(CLI::ExistingFile);
  cmd->add_option("--size", options->size, "Hall size WxH in m (default: the scenario's), e.g. 50x30");
  cmd->add_option("--halls", options->halls, "Generated halls, seeds seed .. seed + halls - 1")->check(CLI::Range(1, 100));
  cmd->add_option("--queries", options->queries, "Queries over all halls")->check(CLI::Range(1, 100000));
  cmd->add_option("--seed", options->seed, "Seed of the halls and the queries");
  cmd->add_option("--budget-ms", options->budget_ms, "ARA*'s time budget per query, ms")->check(CLI::Range(1.0, 60000.0));
  cmd->add_flag("--loaded", options->loaded, "Plan for the truck carrying a pallet (the wider footprint)");
  cmd->add_option("--out", options->out, "Output folder (created)");
  cmd->add_option("--root", options->root, "Folder that holds models/ and scenarios/")->check(CLI::ExistingDirectory);
  cmd->add_flag("--json", options->json, "Print one JSON object instead of text");
  cmd->callback([options, &exit_code] { exit_code = run_plan(*options); });
}

}  // namespace apple::cli
