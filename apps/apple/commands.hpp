#pragma once
// Each capability adds its own subcommand to the apple command in its own cmd_*.cpp file. A
// subcommand stores its exit code in `exit_code` from its callback.

namespace CLI {
class App;
}

namespace apple::cli {

void add_run_command(CLI::App& app, int& exit_code);
void add_bench_command(CLI::App& app, int& exit_code);

}  // namespace apple::cli
