// apple run [SCENARIO]: the pick-and-place mission (docs/mission.md) on a scenario, the embedded
// default when none is given. Progress is one log line per phase change; the output folder gets
// summary.json, scene.png, detection_<n>_depth.png and task_errors.png.

#include <CLI/CLI.hpp>
#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>

#include "apple/core/config.hpp"
#include "apple/core/log.hpp"
#include "apple/hqp/stack_io.hpp"
#include "apple/mission/sim_runner.hpp"
#include "apple/sim/image_io.hpp"
#include "apple/sim/scenario.hpp"
#include "commands.hpp"
#include "default_scenario.hpp"
#include "exit_codes.hpp"

namespace apple::cli {
namespace {

struct RunOptions {
  std::string scenario;  // empty: the embedded default
  std::string root = APPLE_SOURCE_ROOT;
  std::string mission_config;  // empty: MissionConfig defaults
  std::string out = "apple_run_out";
  double max_sim_s = 120.0;
};

double percentile(std::vector<double> values, double p) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  return values[static_cast<std::size_t>(p * static_cast<double>(values.size() - 1))];
}

/// Per-level violation over time as polylines on a white RGB canvas (level 0 red, 1 green, 2 blue,
/// 3 grey), each series scaled to the largest value of all.
void write_plot(const std::filesystem::path& path, const std::vector<double>& t, const std::vector<std::vector<double>>& series) {
  constexpr int kW = 900, kH = 300, kMargin = 10;
  std::vector<unsigned char> rgb(static_cast<std::size_t>(3 * kW * kH), 255);
  double t_max = t.empty() ? 1.0 : std::max(t.back(), 1e-9), v_max = 1e-12;
  for (const auto& s : series) for (double v : s) v_max = std::max(v_max, v);
  const unsigned char colours[4][3] = {{220, 30, 30}, {30, 160, 30}, {30, 60, 220}, {120, 120, 120}};
  const auto put = [&](int x, int y, const unsigned char* c) {
    if (x < 0 || y < 0 || x >= kW || y >= kH) return;
    for (int k = 0; k < 3; ++k) rgb[static_cast<std::size_t>(3 * (y * kW + x) + k)] = c[k];
  };
  for (std::size_t level = 0; level < series.size() && level < 4; ++level) {
    for (std::size_t i = 0; i < t.size(); ++i) {
      const int x = kMargin + static_cast<int>((kW - 2 * kMargin) * t[i] / t_max);
      const int y = kH - kMargin - static_cast<int>((kH - 2 * kMargin) * series[level][i] / v_max);
      put(x, y, colours[level]);
      put(x, y + 1, colours[level]);
    }
  }
  sim::write_png_rgb(path, rgb, kW, kH);
}

int run(const RunOptions& options) {
  auto log = make_console_log();
  const ConfigNode scenario_node = options.scenario.empty()
                                       ? ConfigNode::parse(default_scenario_yaml(), "<embedded scenarios/default.yaml>")
                                       : ConfigNode::load_file(options.scenario);
  const sim::Scenario scenario = sim::load_scenario(scenario_node, options.root);
  const mission::MissionConfig config = options.mission_config.empty()
                                            ? mission::MissionConfig{}
                                            : mission::mission_config_from(ConfigNode::load_file(options.mission_config));
  const robot::Model model = robot::Model::from_urdf_file(scenario.urdf);
  sim::World world(scenario);
  mission::PickPlaceMission mission(model, config);
  mission::SimRunner runner(world, mission);
  const std::filesystem::path out = options.out;
  std::filesystem::create_directories(out);
  log->info("scenario '{}': {} goods; mission of {} picks at {:.0f} Hz; output in {}", scenario.name, scenario.goods.size(),
            config.picks, 1.0 / config.motion.control_period_s, out.string());

  std::vector<double> tick_ms, plot_t;
  std::vector<std::vector<double>> plot_levels(4);
  std::vector<std::string> depth_images;
  mission::MissionInput input;
  const auto wall_start = std::chrono::steady_clock::now();
  mission::RunStatus status = mission::RunStatus::kTimeLimit;
  long ticks = 0;
  std::size_t incidents_seen = 0;
  int failed_stacks = 0;
  while (world.time_s() < options.max_sim_s) {
    if (runner.sense(input) != mission::RunStatus::kRunning) { status = mission::RunStatus::kDriverFault; break; }
    const auto t0 = std::chrono::steady_clock::now();
    const mission::MissionOutput& output = mission.tick(input);
    const auto t1 = std::chrono::steady_clock::now();
    if (output.controller_ticked && !output.detected) tick_ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    if (output.detected) {
      const auto path = out / fmt::format("detection_{}_depth.png", depth_images.size());
      sim::write_png_depth_mm(path, runner.frame().cloud.z, static_cast<int>(runner.frame().cloud.width),
                              static_cast<int>(runner.frame().cloud.height));
      depth_images.push_back(path.string());
    }
    if (output.phase_changed) log->info("{:7.2f} s  {:<9} {}", input.now_s, mission::to_string(mission.phase()), mission.event());
    for (; incidents_seen < mission.incidents().size(); ++incidents_seen) {
      if (mission.incidents()[incidents_seen].skipped) continue;
      const auto path = out / fmt::format("failed_attempt_{}_stack.json", ++failed_stacks);
      hqp::write_stack_file(path.string(), mission.failed_attempt_stack());
      log->info("          the controller's last stack before the failure: {} (apple hqp solve FILE)", path.string());
    }
    if (ticks++ % 10 == 0) {
      plot_t.push_back(input.now_s);
      for (std::size_t level = 0; level < plot_levels.size(); ++level) {
        const auto& v = mission.level_violation();
        plot_levels[level].push_back(level < v.size() ? v[level] : 0.0);
      }
    }
    if (mission.phase() == mission::Phase::kDone) { status = mission::RunStatus::kDone; break; }
    if (runner.act(output) != mission::RunStatus::kRunning) { status = mission::RunStatus::kDriverFault; break; }
  }
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  if (status == mission::RunStatus::kDriverFault) log->error("driver fault: {}", runner.error());

  const auto rgb = world.render_scene_rgb(1280, 960);
  sim::write_png_rgb(out / "scene.png", rgb, 1280, 960);
  write_plot(out / "task_errors.png", plot_t, plot_levels);

  nlohmann::json summary;
  summary["scenario"] = scenario.name;
  summary["status"] = mission::to_string(status);
  summary["done_reason"] = mission::to_string(mission.done_reason());
  summary["sim_time_s"] = world.time_s();
  summary["wall_time_s"] = wall_s;
  summary["real_time_factor"] = world.time_s() / wall_s;
  auto& picks = summary["picks"] = nlohmann::json::array();
  for (const auto& p : mission.picks()) {
    picks.push_back({{"cycle_s", p.end_s - p.start_s}, {"grasp_s", p.grasp_duration_s}, {"attempts", p.attempts},
                     {"enveloping", p.enveloping}, {"palm", p.upside_down ? "upside_down" : "upright"},
                     {"object", {p.object_in_base.x(), p.object_in_base.y(), p.object_in_base.z()}},
                     {"slot", {p.slot_in_base.x(), p.slot_in_base.y(), p.slot_in_base.z()}}});
  }
  auto& incidents = summary["incidents"] = nlohmann::json::array();
  for (const auto& i : mission.incidents()) {
    incidents.push_back({{"reason", mission::to_string(i.reason)}, {"text", i.text}, {"time_s", i.time_s}, {"skipped", i.skipped},
                         {"object", {i.object_in_base.x(), i.object_in_base.y(), i.object_in_base.z()}}});
  }
  summary["hqp_tick_ms"] = {{"ticks", tick_ms.size()}, {"median", percentile(tick_ms, 0.5)}, {"p90", percentile(tick_ms, 0.9)},
                            {"max", percentile(tick_ms, 1.0)}};
  summary["depth_images"] = depth_images;
  summary["scene_image"] = (out / "scene.png").string();
  summary["task_error_plot"] = (out / "task_errors.png").string();
  summary["task_error_plot_legend"] =
      "x: simulated time from 0 to the end; y: 2-norm of each priority level's violation, linear, scaled to the "
      "largest value; level 0 (safety) red, 1 (the phase's goal) green, 2 blue, 3 (posture) grey";
  std::ofstream(out / "summary.json") << summary.dump(2) << "\n";

  log->info("done ({}): {} picks in {:.1f} s simulated, {:.1f} s wall ({:.2f}x real time)", mission::to_string(mission.done_reason()),
            mission.picks().size(), world.time_s(), wall_s, world.time_s() / wall_s);
  for (const auto& p : mission.picks()) {
    log->info("  pick: cycle {:.2f} s, grasp {:.2f} s ({}, palm {}), attempts {}, slot ({:.2f}, {:.2f})", p.end_s - p.start_s,
              p.grasp_duration_s, p.enveloping ? "enveloping" : "pinch", p.upside_down ? "upside down" : "upright", p.attempts,
              p.slot_in_base.x(), p.slot_in_base.y());
  }
  for (const auto& i : mission.incidents()) log->info("  {}: {} ({})", i.skipped ? "skipped" : "failed", mission::to_string(i.reason), i.text);
  log->info("  HQP tick (wall): median {:.3f} ms, p90 {:.3f} ms, max {:.3f} ms over {} ticks", percentile(tick_ms, 0.5),
            percentile(tick_ms, 0.9), percentile(tick_ms, 1.0), tick_ms.size());
  log->info("  wrote {}", (out / "summary.json").string());
  if (status == mission::RunStatus::kDriverFault) return kExitError;
  return static_cast<int>(mission.picks().size()) >= config.picks ? kExitOk : kExitNotFound;
}

}  // namespace

void add_run_command(CLI::App& app, int& exit_code) {
  auto options = std::make_shared<RunOptions>();
  auto* run_command = app.add_subcommand("run", "Run the pick-and-place mission on a scenario (default: the embedded one)");
  run_command->add_option("scenario", options->scenario, "Scenario YAML file")->check(CLI::ExistingFile);
  run_command->add_option("--root", options->root, "Folder that holds models/ and scenarios/")->check(CLI::ExistingDirectory);
  run_command->add_option("--config", options->mission_config, "MissionConfig YAML (docs/mission.md)")->check(CLI::ExistingFile);
  run_command->add_option("--out", options->out, "Output folder (created)");
  run_command->add_option("--max-sim-seconds", options->max_sim_s, "Simulated time limit, s");
  run_command->callback([options, &exit_code] { exit_code = run(*options); });
}

}  // namespace apple::cli
