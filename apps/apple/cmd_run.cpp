// apple run [SCENARIO]: the whole mission on a scenario, the embedded default when none is given.

#include <CLI/CLI.hpp>
#include <fmt/core.h>
#include <fmt/ostream.h>

#include <filesystem>

#include "apple/core/config.hpp"
#include "apple/core/log.hpp"
#include "apple/robot/kinematics.hpp"
#include "apple/sim/scenario.hpp"
#include "commands.hpp"
#include "default_scenario.hpp"
#include "exit_codes.hpp"

namespace apple::cli {
namespace {

struct RunOptions {
  std::string scenario;  // empty: the embedded default
  std::string root = APPLE_SOURCE_ROOT;
};

int run(const RunOptions& options) {
  auto log = make_console_log();
  const ConfigNode scenario = options.scenario.empty()
                                  ? ConfigNode::parse(default_scenario_yaml(), "<embedded scenarios/default.yaml>")
                                  : ConfigNode::load_file(options.scenario);
  const sim::Scenario loaded = sim::load_scenario(scenario, options.root);  // validates the whole schema
  const std::filesystem::path urdf = loaded.urdf;
  const robot::Model model = robot::Model::from_urdf_file(urdf);
  const robot::JointVector q = loaded.initial_q;

  robot::KinematicsData data(model);
  robot::forward_kinematics(model, q, data);
  const auto& T_truck_palm = data.T_root_link[static_cast<std::size_t>(model.link_index("palm"))];
  log->info("scenario '{}' (seed {}): robot '{}' with {} joints from {}", loaded.name,
            loaded.seed, model.name(), model.dof(), urdf.string());
  log->info("palm at ({:.3f}, {:.3f}, {:.3f}) m in the truck frame", T_truck_palm.translation().x(),
            T_truck_palm.translation().y(), T_truck_palm.translation().z());
  log->warn("not built yet: the MuJoCo world, detection, the HQP grasp controller and the pick-and-place "
            "mission (issues 3 to 6); `apple run` stops after loading the robot");
  return kExitOk;
}

}  // namespace

void add_run_command(CLI::App& app, int& exit_code) {
  auto options = std::make_shared<RunOptions>();
  auto* run_command = app.add_subcommand("run", "Run the mission on a scenario (default: the embedded one)");
  run_command->add_option("scenario", options->scenario, "Scenario YAML file")->check(CLI::ExistingFile);
  run_command->add_option("--root", options->root, "Folder that holds models/ and scenarios/")
      ->check(CLI::ExistingDirectory);
  run_command->callback([options, &exit_code] { exit_code = run(*options); });
}

}  // namespace apple::cli
