// apple bench NAME [--json]: one of the benchmarks of bench/, side by side with its baselines.

#include <CLI/CLI.hpp>
#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "bench_report.hpp"
#include "benchmarks.hpp"
#include "commands.hpp"
#include "exit_codes.hpp"

namespace apple::cli {

void add_bench_command(CLI::App& app, int& exit_code) {
  auto* bench = app.add_subcommand("bench", "Run a benchmark against its baselines");
  bench->require_subcommand(1);
  for (const auto& entry : apple::bench::benchmark_table()) {
    struct Options {
      bool json = false;
      int repetitions = 30;
    };
    auto options = std::make_shared<Options>();
    auto* sub = bench->add_subcommand(entry.name, entry.description);
    sub->add_flag("--json", options->json, "Print one JSON object instead of a table");
    sub->add_option("--repetitions", options->repetitions, "Samples per case (default 30)")
        ->check(CLI::Range(3, 10000));
    sub->callback([&exit_code, entry, options] {
      const apple::bench::RunOptions run{.repetitions = options->repetitions, .min_seconds_per_repetition = 0.02};
      if (entry.add_cases != nullptr) entry.add_cases();
      const auto report = entry.measure != nullptr ? entry.measure(run) : apple::bench::run_cases(entry.name, run);
      if (options->json) {
        fmt::print("{}\n", apple::bench::to_json(report).dump(2));
      } else {
        fmt::print("{}", apple::bench::to_table(report));
      }
      exit_code = kExitOk;
    });
  }
}

}  // namespace apple::cli
