// apple eval dock [--scenario S] [--size WxH] [--seed N] [--trials N] [--out DIR] [--json]: pallet
// docking in simulation (docs/nav.md, "Docking"): a generated hall mapped by the mapping drive,
// then seeded trials in which the EUR half pallet stands at a random offset from its place in the
// loading zone and the truck, on its own sensors (fork camera, NDT-MCL, odometry), finds it,
// approaches, backs its forks in while re-measuring, lifts, lowers and drives out; measured against
// the simulator's truth. Writes DIR/summary.json, DIR/trials.csv, DIR/insertion.csv,
// DIR/insertion.png, DIR/insertion_forks_in.png and DIR/final_errors.png.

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
#include "apple/eval/dock_trials.hpp"
#include "apple/plot/line_plot.hpp"
#include "commands.hpp"
#include "exit_codes.hpp"
#include "hall_commands.hpp"

namespace apple::cli {
namespace {

struct DockOptions {
  MappedHallOptions hall{.out = "dock_out"};
  int trials = 100;
  int first_trial = 0;
};

constexpr double kDeg = 180.0 / std::numbers::pi;
// The goals for the pallet on the forks, and what counts as a dock at all.
constexpr double kGoalLateral_m = 0.01, kGoalYaw_deg = 0.5;
constexpr double kDockedLateral_m = 0.02, kDockedYaw_deg = 1.0, kFullyIn_m = 0.03, kPushed_m = 0.01;

// Docked and lifted, centred on the forks within 2 cm and 1 deg, fully in, nothing pushed, and left
// where it was lowered.
bool succeeded(const eval::DockTrial& t) {
  return t.outcome == eval::DockOutcome::kDocked && std::abs(t.lateral_m) <= kDockedLateral_m && kDeg * std::abs(t.yaw_rad) <= kDockedYaw_deg &&
         std::abs(t.along_m) <= kFullyIn_m && t.pushed_m <= kPushed_m && t.drop_shift_m <= kPushed_m;
}

nlohmann::json figures(const eval::DockTrialsResult& r) {
  std::map<std::string, int> outcomes;
  std::vector<double> lateral_mm, yaw_deg, along_mm, pushed_mm, drop_mm, dock_s, insertion_s, detection_cm, detection_deg, approach_cm;
  int success = 0, within_goal = 0, planned = 0, smoothed = 0, retried = 0, measurements = 0, rejected = 0;
  for (const eval::DockTrial& t : r.trials) {
    ++outcomes[skills::to_string(t.outcome)];
    detection_cm.push_back(100.0 * t.first_detection_error_m);
    detection_deg.push_back(kDeg * std::abs(t.first_detection_error_rad));
    if (t.outcome != eval::DockOutcome::kDocked) continue;
    success += succeeded(t) ? 1 : 0;
    within_goal += std::abs(t.lateral_m) <= kGoalLateral_m && kDeg * std::abs(t.yaw_rad) <= kGoalYaw_deg ? 1 : 0;
    planned += t.planned ? 1 : 0;
    smoothed += t.smoothed ? 1 : 0;
    retried += t.attempts > 1 ? 1 : 0;
    measurements += t.measurements;
    rejected += t.rejected;
    lateral_mm.push_back(1e3 * std::abs(t.lateral_m));
    yaw_deg.push_back(kDeg * std::abs(t.yaw_rad));
    along_mm.push_back(1e3 * t.along_m);
    pushed_mm.push_back(1e3 * t.pushed_m);
    drop_mm.push_back(1e3 * t.drop_shift_m);
    dock_s.push_back(t.dock_s);
    insertion_s.push_back(t.insertion_s);
    approach_cm.push_back(100.0 * std::abs(t.approach_error_m));
  }
  auto max_of = [](const std::vector<double>& v) { return v.empty() ? 0.0 : *std::max_element(v.begin(), v.end()); };
  auto stats = [&](const std::vector<double>& v) {
    return nlohmann::json{{"median", percentile(v, 0.5)}, {"p95", percentile(v, 0.95)}, {"max", max_of(v)}};
  };
  const auto n = static_cast<double>(std::max<std::size_t>(1, r.trials.size()));
  return {{"trials", r.trials.size()},
          {"success", success},
          {"success_rate", success / n},
          {"within_goal_1cm_0.5deg", within_goal},
          {"outcomes", outcomes},
          {"approach_planned", planned},
          {"approach_smoothed", smoothed},
          {"retried", retried},
          {"measurements_accepted", measurements},
          {"measurements_rejected", rejected},
          {"lateral_mm", stats(lateral_mm)},
          {"yaw_deg", stats(yaw_deg)},
          {"short_of_fully_in_mm", stats(along_mm)},
          {"pushed_mm_max", max_of(pushed_mm)},
          {"moved_when_dropped_mm_max", max_of(drop_mm)},
          {"dock_s", stats(dock_s)},
          {"insertion_s", stats(insertion_s)},
          {"first_detection_error_cm", stats(detection_cm)},
          {"first_detection_error_deg", stats(detection_deg)},
          {"insertion_start_off_axis_cm", stats(approach_cm)}};
}


// The insertion's lateral errors over the distance still to go, of the ticks with less than
// `within_m` to go.
void write_insertion(const std::filesystem::path& file, const std::string& title, const eval::DockTrialsResult& r, double within_m) {
  plot::Series truth{.name = "truth: reference point off the pallet's axis"};
  plot::Series seen{.name = "as the docking saw it (odometry, fork camera)"};
  int trial = -1;
  for (const eval::DockSample& s : r.samples) {
    if (s.remaining_m > within_m) continue;
    if (s.trial != trial) {
      gap(truth);
      gap(seen);
      trial = s.trial;
    }
    append(truth, s.remaining_m, 1e3 * s.true_lateral_m);
    append(seen, s.remaining_m, 1e3 * s.lateral_m);
  }
  plot::write_line_plot_png(file, {.title = title, .x_label = "distance to the docked pose [m]", .y_label = "lateral error [mm]",
                                   .series = {truth, seen}, .width_px = 1200, .height_px = 500});
}

// `entry_m`: the distance to go at which the fork tips enter the pockets.
void write_pictures(const std::filesystem::path& out, const eval::DockTrialsResult& r, double entry_m) {
  write_insertion(out / "insertion.png", "Insertion: lateral error over the distance still to go (every trial, 20 ms ticks)", r,
                  std::numeric_limits<double>::infinity());
  write_insertion(out / "insertion_forks_in.png",
                  fmt::format("The last {:.2f} m: the fork tips in the pockets (every trial, 20 ms ticks)", entry_m), r, entry_m);
  plot::Series crosses{.name = "a docked trial: the pallet on the forks"};
  constexpr double kArm_mm = 0.25, kArm_deg = 0.02;
  for (const eval::DockTrial& t : r.trials) {
    if (t.outcome != eval::DockOutcome::kDocked) continue;
    const double x = 1e3 * t.lateral_m, y = kDeg * t.yaw_rad;
    append(crosses, x - kArm_mm, y);
    append(crosses, x + kArm_mm, y);
    gap(crosses);
    append(crosses, x, y - kArm_deg);
    append(crosses, x, y + kArm_deg);
    gap(crosses);
  }
  plot::Series goal{.name = "goal: 10 mm, 0.5 deg"};
  for (const auto& [x, y] : {std::pair{-10.0, -0.5}, {10.0, -0.5}, {10.0, 0.5}, {-10.0, 0.5}, {-10.0, -0.5}}) append(goal, x, y);
  plot::write_line_plot_png(out / "final_errors.png", {.title = "Where the pallet sits on the forks, lifted (truth)",
                                                       .x_label = "lateral offset of its centre [mm]", .y_label = "yaw against the forks [deg]",
                                                       .series = {crosses, goal}, .width_px = 800, .height_px = 600});
}

std::string trials_csv(const eval::DockTrialsResult& r) {
  std::string csv = "trial,seed,outcome,planned,smoothed,attempts,measurements,rejected,pallet_x_m,pallet_y_m,pallet_theta_rad,start_x_m,start_y_m,"
                    "start_theta_rad,first_detection_error_m,first_detection_error_rad,insertion_start_off_axis_m,insertion_start_heading_rad,"
                    "lateral_m,yaw_rad,along_m,pushed_m,load_kg,drop_shift_m,dock_s,insertion_s,reason\n";
  for (std::size_t i = 0; i < r.trials.size(); ++i) {
    const eval::DockTrial& t = r.trials[i];
    csv += fmt::format("{},{},{},{},{},{},{},{},{:.4f},{:.4f},{:.5f},{:.4f},{:.4f},{:.5f},{:.4f},{:.5f},{:.4f},{:.5f},{:.5f},{:.5f},{:.5f},{:.5f},{:.2f},"
                       "{:.5f},{:.2f},{:.2f},\"{}\"\n",
                       i, t.seed, skills::to_string(t.outcome), t.planned ? 1 : 0, t.smoothed ? 1 : 0, t.attempts, t.measurements, t.rejected,
                       t.pallet.x_m, t.pallet.y_m, t.pallet.theta_rad, t.start.x_m, t.start.y_m, t.start.theta_rad, t.first_detection_error_m,
                       t.first_detection_error_rad, t.approach_error_m, t.approach_error_rad, t.lateral_m, t.yaw_rad, t.along_m, t.pushed_m,
                       t.load_kg, t.drop_shift_m, t.dock_s, t.insertion_s, t.reason);
  }
  return csv;
}

int run_dock(const DockOptions& options) {
  auto log = make_console_log();
  const std::optional<MappedHall> mapped = open_mapped_hall(options.hall, "eval dock", *log);
  if (!mapped) return kExitUsage;
  const sim::Scenario& hall = mapped->hall;
  const Eigen::Vector2d size = mapped->size_m;
  const std::filesystem::path out(options.hall.out);

  const eval::DockTrialConfig config;
  const eval::DockTrialsResult result = eval::run_dock_trials(hall, mapped->mapper->map(), config, options.trials, options.hall.seed,
                                                              [&](const std::string& line) { log->info("  {}", line); }, options.first_trial);
  nlohmann::json summary = figures(result);
  summary["seed"] = options.hall.seed;
  summary["hall_size_m"] = {size.x(), size.y()};
  summary["insertion_speed_m_s"] = config.dock.docking.line.speed_m_s;
  summary["approach_gap_m"] = config.dock.docking.approach_gap_m;
  summary["camera_rate_hz"] = 1.0 / config.dock.camera_period_s;
  write_file_atomically(out / "summary.json", summary.dump(2) + "\n");
  write_file_atomically(out / "trials.csv", trials_csv(result));
  std::string csv = "trial,t_s,remaining_m,lateral_m,true_lateral_m,true_heading_rad,speed_m_s\n";
  for (const eval::DockSample& s : result.samples) {
    csv += fmt::format("{},{:.3f},{:.4f},{:.5f},{:.5f},{:.5f},{:.3f}\n", s.trial, s.t_s, s.remaining_m, s.lateral_m, s.true_lateral_m,
                       s.true_heading_rad, s.speed_m_s);
  }
  write_file_atomically(out / "insertion.csv", csv);
  write_pictures(out, result, hall.catalog.truck.fork_length_m - config.dock.docking.backrest_gap_m);
  if (options.hall.json) {
    fmt::print("{}\n", summary.dump(2));
  } else {
    log->info("eval dock: {} of {} trials docked within 2 cm and 1 deg, fully in, nothing pushed ({} within 1 cm and 0.5 deg); lateral "
              "median {:.1f} mm, max {:.1f} mm; yaw median {:.2f} deg, max {:.2f} deg; dock time median {:.0f} s",
              summary["success"].get<int>(), result.trials.size(), summary["within_goal_1cm_0.5deg"].get<int>(),
              summary["lateral_mm"]["median"].get<double>(), summary["lateral_mm"]["max"].get<double>(),
              summary["yaw_deg"]["median"].get<double>(), summary["yaw_deg"]["max"].get<double>(), summary["dock_s"]["median"].get<double>());
    log->info("  wrote {}/{{summary.json, trials.csv, insertion.csv, insertion.png, insertion_forks_in.png, final_errors.png}}", out.string());
  }
  return summary["success"].get<int>() == static_cast<int>(result.trials.size()) ? kExitOk : kExitNotFound;
}

}  // namespace

void add_eval_dock_command(CLI::App& eval, int& exit_code) {
  auto options = std::make_shared<DockOptions>();
  auto* cmd = eval.add_subcommand("dock", "Seeded pallet docking trials in a mapped, generated hall: find, approach, insert, lift, lower, drive out");
  add_mapped_hall_options(*cmd, options->hall, "Seed of the hall, and of the first trial (trial k: seed + k)");
  cmd->add_option("--trials", options->trials, "Trials, each with its own pallet offset and start")->check(CLI::Range(1, 10000));
  cmd->add_option("--first-trial", options->first_trial, "Start at trial K of the seed's family (to run one trial of a run again)")
      ->check(CLI::Range(0, 1000000));
  cmd->callback([options, &exit_code] { exit_code = run_dock(*options); });
}

}  // namespace apple::cli
