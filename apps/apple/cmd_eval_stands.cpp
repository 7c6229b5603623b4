// apple eval stands [--scenario S] [--size WxH] [--seed N] [--trials N] [--out DIR] [--json]: the
// stands for picking a storage pallet (docs/pick_place.md, "Stands"): a generated hall mapped by the
// mapping drive, then seeded EUR pallets of bottles in the loading zone; the stands that cover the
// goods are chosen from the pick skill's reach map, and the truck drives to each on its
// localization; measured against the simulator's truth. Writes DIR/summary.json, DIR/visits.csv
// and DIR/stands.png (the first trial from above).

#include <CLI/CLI.hpp>
#include <fmt/core.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <memory>
#include <numbers>

#include "apple/core/atomic_file.hpp"
#include "apple/core/log.hpp"
#include "apple/core/statistics.hpp"
#include "apple/eval/stand_trials.hpp"
#include "apple/plot/line_plot.hpp"
#include "commands.hpp"
#include "exit_codes.hpp"
#include "hall_commands.hpp"

namespace apple::cli {
namespace {

struct StandOptions {
  MappedHallOptions hall{.out = "stands_out"};
  int trials = 20;
};

constexpr double kDeg = 180.0 / std::numbers::pi;
constexpr double kGoalPosition_m = 0.02, kGoalHeading_deg = 1.0;  // the parking goal

bool parked(const eval::StandVisit& v) {
  return v.arrived && std::hypot(v.along_m, v.lateral_m) <= kGoalPosition_m && kDeg * std::abs(v.heading_rad) <= kGoalHeading_deg;
}

nlohmann::json figures(const eval::StandTrialsResult& r) {
  std::vector<double> position_cm, heading_deg, stands_per_trial, duration_s;
  int visits = 0, arrived = 0, within_goal = 0, goods = 0, unreachable = 0, assigned = 0, in_reach = 0, complete = 0;
  for (const eval::StandTrial& t : r.trials) {
    goods += t.goods;
    unreachable += t.unreachable;
    stands_per_trial.push_back(static_cast<double>(t.visits.size()));
    duration_s.push_back(t.duration_s);
    bool all = true;
    for (const eval::StandVisit& v : t.visits) {
      ++visits;
      assigned += v.goods;
      in_reach += v.reachable;
      all = all && parked(v) && v.reachable == v.goods;
      if (!v.arrived) continue;
      ++arrived;
      within_goal += parked(v) ? 1 : 0;
      position_cm.push_back(100.0 * std::hypot(v.along_m, v.lateral_m));
      heading_deg.push_back(kDeg * std::abs(v.heading_rad));
    }
    complete += all ? 1 : 0;
  }
  auto max_of = [](const std::vector<double>& v) { return v.empty() ? 0.0 : *std::max_element(v.begin(), v.end()); };
  auto stats = [&](const std::vector<double>& v) {
    return nlohmann::json{{"median", percentile(v, 0.5)}, {"p95", percentile(v, 0.95)}, {"max", max_of(v)}};
  };
  return {{"trials", r.trials.size()},
          {"complete", complete},
          {"goods", goods},
          {"unreachable", unreachable},
          {"stands", visits},
          {"stands_per_trial", stats(stands_per_trial)},
          {"arrived", arrived},
          {"within_2cm_1deg", within_goal},
          {"goods_assigned", assigned},
          {"goods_in_reach_from_the_true_pose", in_reach},
          {"position_error_cm", stats(position_cm)},
          {"heading_error_deg", stats(heading_deg)},
          {"duration_s", stats(duration_s)}};
}


// A closed rectangle (centre pose, half extents) into `series`.
void rectangle(plot::Series& series, const Pose2& pose, double half_x, double half_y, double offset_x = 0.0) {
  for (const auto& [u, v] : {std::pair{-half_x, -half_y}, {half_x, -half_y}, {half_x, half_y}, {-half_x, half_y}, {-half_x, -half_y}}) {
    const Pose2 p = compose(pose, {u + offset_x, v, 0.0});
    append(series, p.x_m, p.y_m);
  }
  gap(series);
}

void write_picture(const std::filesystem::path& out, const sim::Scenario& hall, const eval::StandTrial& trial) {
  const catalog::PalletGeometry& eur = hall.catalog.pallet("eur");
  plot::Series pallet{.name = "storage pallet (EUR)"};
  rectangle(pallet, trial.pallet, 0.5 * eur.length_m, 0.5 * eur.width_m);
  plot::Series stands{.name = "chosen stands: the truck's outline (x -0.2 to 1.9 m, +-0.3 m) and heading"};
  plot::Series heading{.name = "the reference point (fixed axle) and its heading"};
  for (const eval::StandVisit& v : trial.visits) {
    rectangle(stands, v.stand, 1.05, 0.3, 0.85);
    const Pose2 tip = compose(v.stand, {0.5, 0.0, 0.0});
    append(heading, v.stand.x_m, v.stand.y_m);
    append(heading, tip.x_m, tip.y_m);
    gap(heading);
  }
  plot::Series goods{.name = fmt::format("{} bottles ({} no stand reaches)", trial.goods, trial.unreachable)};
  const double r = hall.catalog.goods_type("bottle").radius_m;
  for (const Eigen::Vector2d& g : trial.goods_xy) {
    for (int k = 0; k <= 12; ++k) append(goods, g.x() + r * std::cos(k * std::numbers::pi / 6.0), g.y() + r * std::sin(k * std::numbers::pi / 6.0));
    gap(goods);
  }
  plot::write_line_plot_png(out / "stands.png", {.title = fmt::format("Stands for the storage pallet of trial seed {} ({} stands)", trial.seed,
                                                                      trial.visits.size()),
                                                 .x_label = "x [m]", .y_label = "y [m]", .series = {pallet, goods, stands, heading},
                                                 .width_px = 900, .height_px = 800});
}

int run_stands(const StandOptions& options) {
  auto log = make_console_log();
  const std::optional<MappedHall> mapped = open_mapped_hall(options.hall, "eval stands", *log);
  if (!mapped) return kExitUsage;
  const sim::Scenario& hall = mapped->hall;
  const Eigen::Vector2d size = mapped->size_m;
  const std::filesystem::path out(options.hall.out);

  const eval::StandTrialConfig config;
  const eval::StandTrialsResult result = eval::run_stand_trials(hall, mapped->mapper->map(), config, options.trials, options.hall.seed,
                                                                [&](const std::string& line) { log->info("  {}", line); });
  nlohmann::json summary = figures(result);
  summary["seed"] = options.hall.seed;
  summary["hall_size_m"] = {size.x(), size.y()};
  summary["reach_margin_m"] = config.stands.reach_margin_m;
  write_file_atomically(out / "summary.json", summary.dump(2) + "\n");
  std::string csv = "trial_seed,stand,side,planned,arrived,goods,reachable,stand_x_m,stand_y_m,stand_theta_rad,along_m,lateral_m,heading_rad,reason\n";
  for (const eval::StandTrial& t : result.trials) {
    for (std::size_t k = 0; k < t.visits.size(); ++k) {
      const eval::StandVisit& v = t.visits[k];
      csv += fmt::format("{},{},{},{},{},{},{},{:.4f},{:.4f},{:.5f},{:.5f},{:.5f},{:.5f},\"{}\"\n", t.seed, k, v.side, v.planned ? 1 : 0,
                         v.arrived ? 1 : 0, v.goods, v.reachable, v.stand.x_m, v.stand.y_m, v.stand.theta_rad, v.along_m, v.lateral_m,
                         v.heading_rad, v.reason);
    }
  }
  write_file_atomically(out / "visits.csv", csv);
  if (!result.trials.empty()) write_picture(out, hall, result.trials.front());
  if (options.hall.json) {
    fmt::print("{}\n", summary.dump(2));
  } else {
    log->info("eval stands: {} of {} trials complete; {} stands for {} goods ({} no stand reaches); {} of {} stands within 2 cm and 1 deg "
              "(position median {:.1f} cm, max {:.1f} cm; heading max {:.2f} deg); {} of {} goods in reach from the true poses",
              summary["complete"].get<int>(), result.trials.size(), summary["stands"].get<int>(), summary["goods"].get<int>(),
              summary["unreachable"].get<int>(), summary["within_2cm_1deg"].get<int>(), summary["stands"].get<int>(),
              summary["position_error_cm"]["median"].get<double>(), summary["position_error_cm"]["max"].get<double>(),
              summary["heading_error_deg"]["max"].get<double>(), summary["goods_in_reach_from_the_true_pose"].get<int>(),
              summary["goods_assigned"].get<int>());
    log->info("  wrote {}/{{summary.json, visits.csv, stands.png}}", out.string());
  }
  return summary["complete"].get<int>() == static_cast<int>(result.trials.size()) ? kExitOk : kExitNotFound;
}

}  // namespace

void add_eval_stands_command(CLI::App& eval, int& exit_code) {
  auto options = std::make_shared<StandOptions>();
  auto* cmd = eval.add_subcommand("stands", "Seeded storage pallets: choose the stands that cover their goods and drive to each, localized");
  add_mapped_hall_options(*cmd, options->hall, "Seed of the hall, and of the first trial (trial k: seed + k)");
  cmd->add_option("--trials", options->trials, "Trials, each with its own pallet and layout")->check(CLI::Range(1, 10000));
  cmd->callback([options, &exit_code] { exit_code = run_stands(*options); });
}

}  // namespace apple::cli
