// apple: the one command-line program. `apple --help` lists the subcommands.

#include <CLI/CLI.hpp>
#include <fmt/core.h>

#include <exception>
#include <stdexcept>

#include "apple/core/config.hpp"
#include "commands.hpp"
#include "exit_codes.hpp"

namespace {
constexpr const char* kVersion = "0.1.0";
}

int main(int argc, char** argv) {
  CLI::App app{"apple: autonomous picking and palletizing robot, in simulation or on hardware"};
  app.set_version_flag("--version", kVersion);
  app.require_subcommand(1);

  int exit_code = apple::cli::kExitOk;
  apple::cli::add_run_command(app, exit_code);
  apple::cli::add_config_command(app, exit_code);
  apple::cli::add_hqp_command(app, exit_code);
  apple::cli::add_detect_command(app, exit_code);
  apple::cli::add_detect_pallet_command(app, exit_code);
  apple::cli::add_sim_command(app, exit_code);
  apple::cli::add_map_command(app, exit_code);
  apple::cli::add_lattice_command(app, exit_code);
  auto* eval = app.add_subcommand("eval", "Measure a capability against ground truth");
  eval->require_subcommand(1);
  apple::cli::add_eval_detect_command(*eval, exit_code);
  apple::cli::add_eval_grasp_command(*eval, exit_code);
  apple::cli::add_eval_localize_command(*eval, exit_code);
  apple::cli::add_eval_plan_command(*eval, exit_code);
  apple::cli::add_eval_drive_command(*eval, exit_code);
  apple::cli::add_eval_dock_command(*eval, exit_code);
  apple::cli::add_eval_stands_command(*eval, exit_code);
#ifdef APPLE_HAS_BENCH
  apple::cli::add_bench_command(app, exit_code);
#endif

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // CLI11 reports an unknown first word as a missing subcommand; name the word instead.
    const bool unknown_command = argc > 1 && argv[1][0] != '-' && app.get_subcommands().empty();
    fmt::print(stderr, "apple: {}\n\n{}", unknown_command ? fmt::format("unknown command '{}'", argv[1]) : e.what(),
               app.help());
    return apple::cli::kExitUsage;
  } catch (const apple::ConfigError& e) {
    fmt::print(stderr, "apple: bad configuration: {}\n", e.what());
    return apple::cli::kExitUsage;
  } catch (const std::invalid_argument& e) {
    fmt::print(stderr, "apple: bad input: {}\n", e.what());
    return apple::cli::kExitUsage;
  } catch (const std::exception& e) {
    fmt::print(stderr, "apple: error: {}\n", e.what());
    return apple::cli::kExitError;
  }
  return exit_code;
}
