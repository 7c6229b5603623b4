// apple eval grasp: success rate and time to a stable grasp over randomized trials
// (eval::run_grasp_trial): a single bottle, or a target among neighbours (--scene dense), with or
// without the belt pull-in and the pre-shaped hand.

#include <CLI/CLI.hpp>
#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "apple/core/config.hpp"
#include "apple/core/data_root.hpp"
#include "apple/core/fields.hpp"
#include "apple/core/statistics.hpp"
#include "apple/eval/grasp_trial.hpp"
#include "commands.hpp"
#include "exit_codes.hpp"

namespace apple::cli {
namespace {

constexpr double kToppledRad = 0.5;  // a bottle tilted more than this has fallen over

/// Dense-scene tallies per band of the target's row gap (the narrower gap to a row neighbour).
struct GapBand {
  std::string name;
  double below_m;
  int trials = 0, accepted = 0, successes = 0;
};

}  // namespace

void add_eval_grasp_command(CLI::App& eval, int& exit_code) {
  auto* cmd = eval.add_subcommand("grasp", "Grasp success over randomized single-bottle trials in simulation");
  auto* trials = cmd->add_option("--trials", "Number of trials")->default_val(200)->check(CLI::Range(1, 100000));
  auto* seed = cmd->add_option("--seed", "Seed of the first trial (trial i uses seed + i)")->default_val(1);
  auto* no_pull_in = cmd->add_flag("--no-pull-in")->description("Ablation: the belts stay still during the grasp");
  auto* scene = cmd->add_option("--scene", "single: one bottle, a disturbed approach; dense: a target among neighbours at gaps of 0-3 cm")
                    ->default_val("single")
                    ->check(CLI::IsMember({"single", "dense"}));
  auto* no_pre_shape = cmd->add_flag("--no-pre-shape")->description("Ablation: the fully open hand only (dense scene)");
  const eval::GraspTrialConfig defaults;
  auto* gaps = cmd->add_option("--gaps", "Dense scene: the range of gaps between neighbouring bottles, m (min max)")
                   ->expected(2)
                   ->default_str(fmt::format("{} {}", defaults.gap_min_m, defaults.gap_max_m))
                   ->check(CLI::Range(0.0, 0.5));
  auto* missing = cmd->add_option("--missing", "Dense scene: probability that each neighbour is left out")
                      ->default_val(defaults.missing_probability)
                      ->check(CLI::Range(0.0, 1.0));
  auto* root = cmd->add_option("--root", "Folder that holds models/ (default: found, see data_root)")->check(CLI::ExistingDirectory);
  auto* config_path = cmd->add_option("--config", "PickPlaceConfig YAML (docs/pick_place.md)")->check(CLI::ExistingFile);
  auto* json = cmd->add_flag("--json")->description("Print one JSON object instead of text");
  cmd->callback([&exit_code, trials, seed, no_pull_in, scene, no_pre_shape, gaps, missing, root, config_path, json] {
    skills::PickPlaceConfig skill;
    if (config_path->count() > 0) read_config(ConfigNode::load_file(config_path->as<std::string>()), skill);
    const std::filesystem::path data = root->count() > 0 ? std::filesystem::path(root->as<std::string>()) : data_root();
    eval::GraspTrialConfig config{.pull_in = no_pull_in->count() == 0};
    config.scene = scene->as<std::string>() == "dense" ? eval::GraspScene::kDense : eval::GraspScene::kSingle;
    config.pre_shape = no_pre_shape->count() == 0;
    if (gaps->count() > 0) {
      const auto range = gaps->as<std::vector<double>>();
      config.gap_min_m = std::min(range[0], range[1]);
      config.gap_max_m = std::max(range[0], range[1]);
    }
    config.missing_probability = missing->as<double>();
    const int n = trials->as<int>();
    const auto first_seed = seed->as<std::uint64_t>();
    int successes = 0, enveloping = 0, toppled = 0;  // toppled: failed trials whose bottle fell over
    // Dense scene: the target choice's hands, the neighbours knocked over, the row-gap bands.
    std::map<std::string, int> hands;
    int knocked = 0, grasps_knocking = 0;
    double shift_max = 0.0;
    std::vector<GapBand> bands{{"0-1 cm", 0.01}, {"1-2 cm", 0.02}, {"2-3 cm", 0.03}, {"3 cm or more", 1.0}, {"no row neighbour", INFINITY}};
    std::vector<double> time_to_stable;
    std::map<std::string, int> failures;
    const auto start = std::chrono::steady_clock::now();
    for (int i = 0; i < n; ++i) {
      const eval::GraspTrialResult r = eval::run_grasp_trial(data, first_seed + static_cast<std::uint64_t>(i), config, skill);
      if (config.scene == eval::GraspScene::kDense) {
        ++hands[r.hand.empty() ? "refused" : r.hand];
        knocked += r.neighbours_knocked_over;
        if (r.neighbours_knocked_over > 0) ++grasps_knocking;
        shift_max = std::max(shift_max, r.neighbour_shift_max_m);
        GapBand& band = *std::find_if(bands.begin(), bands.end(), [&](const GapBand& b) { return r.row_gap_m < b.below_m || std::isinf(b.below_m); });
        ++band.trials;
        if (!r.hand.empty()) ++band.accepted;
        if (r.success) ++band.successes;
      }
      if (r.success) {
        ++successes;
        time_to_stable.push_back(r.time_to_stable_s);
        if (r.enveloping) ++enveloping;
      } else {
        ++failures[r.failure];
        if (r.tilt_after_grasp_rad > kToppledRad) ++toppled;
        if (json->count() == 0 && config.scene == eval::GraspScene::kSingle) {
          fmt::print(stderr, "  trial {}: {} (radius {:.3f} m, offset ({:.3f}, {:.3f}, {:.3f}) m, yaw {:+.2f} rad, bottle tilt {:.2f} rad)\n",
                     first_seed + static_cast<std::uint64_t>(i), r.failure, r.radius_m, r.offset_m.x(), r.offset_m.y(), r.offset_m.z(),
                     r.yaw_offset_rad, r.tilt_after_grasp_rad);
        }
      }
      if (config.scene == eval::GraspScene::kDense && json->count() == 0) {
        fmt::print(stderr, "  trial {}: {}, hand {} (pre-shape {:.2f} rad), {} neighbours, row gap {:.3f} m, {} knocked over, pushed {:.3f} m{}{}\n",
                   first_seed + static_cast<std::uint64_t>(i), r.success ? "grasped" : r.failure, r.hand.empty() ? "-" : r.hand, r.pre_shape_rad,
                   r.neighbours, r.row_gap_m, r.neighbours_knocked_over, r.neighbour_shift_max_m, r.refusal.empty() ? "" : ": ", r.refusal);
      }
      if (json->count() == 0 && (i + 1) % 20 == 0) fmt::print(stderr, "  {} / {} trials, {} grasped\n", i + 1, n, successes);
    }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const double rate = static_cast<double>(successes) / n;
    // Trials where the grasp routine ran on a standing bottle and the arm could lift (the approach
    // reached the pose without pushing the bottle over): the routine's own success rate.
    int started = n;
    for (const char* before_grasp : {"camera", "not_detected", "blocked", "facing_away", "out_of_reach", "pre_grasp_not_reached",
                                     "approach_timeout", "knocked_over_in_approach", "lift_not_reached"}) {
      if (const auto it = failures.find(before_grasp); it != failures.end()) started -= it->second;
    }
    const double rate_of_started = started > 0 ? static_cast<double>(successes) / started : 0.0;
    const bool goal = !config.pull_in || rate >= 0.95;
    if (json->count() > 0) {
      nlohmann::json out{{"trials", n}, {"seed", first_seed}, {"pull_in", config.pull_in}, {"successes", successes}, {"success_rate", rate},
                         {"grasps_started", started}, {"success_rate_of_started", rate_of_started},
                         {"enveloping", enveloping},
                         {"time_to_stable_s", {{"median", percentile(time_to_stable, 0.5)}, {"p90", percentile(time_to_stable, 0.9)},
                                               {"max", percentile(time_to_stable, 1.0)}}},
                         {"failures", failures}, {"failed_with_bottle_toppled", toppled},
                         {"ranges", {{"radius_m", {config.radius_min_m, config.radius_max_m}}, {"position_spread_m", config.position_spread_m},
                                     {"offset_m", config.offset_m}, {"offset_rad", config.offset_rad}}},
                         {"goal_met", goal}, {"seconds", seconds}};
      if (config.scene == eval::GraspScene::kDense) {
        nlohmann::json by_gap = nlohmann::json::array();
        for (const GapBand& b : bands) {
          by_gap.push_back({{"row_gap", b.name}, {"trials", b.trials}, {"accepted", b.accepted}, {"successes", b.successes}});
        }
        out["scene"] = "dense";
        out["pre_shape"] = config.pre_shape;
        out["hands"] = hands;
        out["by_row_gap"] = by_gap;
        out["neighbours_knocked_over"] = knocked;
        out["grasps_knocking_neighbours_over"] = grasps_knocking;
        out["neighbour_shift_max_m"] = shift_max;
        out["ranges"]["gap_m"] = {config.gap_min_m, config.gap_max_m};
        out["ranges"]["missing_probability"] = config.missing_probability;
      }
      fmt::print("{}\n", out.dump(2));
    } else {
      fmt::print("{} trials (seed {}), pull-in {}: {} grasped ({:.1f} %), {} enveloping\n", n, first_seed, config.pull_in ? "on" : "off",
                 successes, 100.0 * rate, enveloping);
      fmt::print("  {} grasps started on a standing bottle and lifted: {:.1f} % held\n", started, 100.0 * rate_of_started);
      fmt::print("  time to a stable grasp: median {:.2f} s, p90 {:.2f} s\n", percentile(time_to_stable, 0.5), percentile(time_to_stable, 0.9));
      for (const auto& [reason, count] : failures) fmt::print("  failed: {} x {}\n", count, reason);
      fmt::print("  {} of the failed trials left the bottle fallen over\n", toppled);
      if (config.scene == eval::GraspScene::kDense) {
        fmt::print("  dense scene, pre-shape {}: hands", config.pre_shape ? "on" : "off");
        for (const auto& [hand, count] : hands) fmt::print(" {} x {}", count, hand);
        fmt::print("\n  {} neighbours knocked over in {} trials; farthest pushed {:.3f} m\n", knocked, grasps_knocking, shift_max);
        for (const GapBand& b : bands) {
          fmt::print("  row gap {}: {} trials, {} accepted by the target choice, {} grasped\n", b.name, b.trials, b.accepted, b.successes);
        }
      }
      fmt::print("  {:.0f} s wall\n", seconds);
    }
    exit_code = goal ? kExitOk : kExitNotFound;
  });
}

}  // namespace apple::cli
