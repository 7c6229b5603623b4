// apple config [FILE] [--doc]: the pick-and-place skill's configuration. Without FILE, the defaults;
// with FILE, the file read and checked (a bad key or value exits 2 naming the file, line and key),
// printed as the effective YAML every key included. --doc prints the reference table instead
// (docs/pick_place_config.md is this output).

#include <CLI/CLI.hpp>
#include <fmt/core.h>

#include "apple/core/config.hpp"
#include "apple/core/fields.hpp"
#include "apple/skills/pick_place_config.hpp"
#include "commands.hpp"
#include "exit_codes.hpp"

namespace apple::cli {

void add_config_command(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("config", "Print the pick-and-place configuration (defaults, or FILE checked) or its reference");
  auto* file = cmd->add_option("file", "PickPlaceConfig YAML to check and print with every key")->check(CLI::ExistingFile);
  auto* doc = cmd->add_flag("--doc")->description("Print the reference of every key (Markdown) instead");
  cmd->callback([&exit_code, file, doc] {
    skills::PickPlaceConfig config;
    if (file->count() > 0) read_config(ConfigNode::load_file(file->as<std::string>()), config);
    if (doc->count() > 0) {
      fmt::print("{}", document_config(config));
    } else {
      fmt::print("{}", write_config(config, file->count() > 0 ? "effective PickPlaceConfig of " + file->as<std::string>()
                                                                : "PickPlaceConfig defaults"));
    }
    exit_code = kExitOk;
  });
}

}  // namespace apple::cli
