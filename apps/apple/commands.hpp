#pragma once
// Each capability adds its own subcommand to the apple command in its own cmd_*.cpp file. A
// subcommand stores its exit code in `exit_code` from its callback.

namespace CLI {
class App;
}

namespace apple::cli {

void add_run_command(CLI::App& app, int& exit_code);
/// `apple config [FILE] [--doc]`: the skill configuration, checked, or its reference.
void add_config_command(CLI::App& app, int& exit_code);
/// `apple hqp solve FILE`: solves a stack file (docs/hqp.md).
void add_hqp_command(CLI::App& app, int& exit_code);
void add_bench_command(CLI::App& app, int& exit_code);
/// `apple sim SCENARIO --seconds T [--out DIR]`: steps a scenario, writes what the sensors saw.
void add_sim_command(CLI::App& app, int& exit_code);
void add_detect_command(CLI::App& app, int& exit_code);
/// `apple map build [SCENARIO] --out DIR`: maps a generated warehouse (cmd_map.cpp, docs/nav.md).
void add_map_command(CLI::App& app, int& exit_code);
/// `apple lattice generate [--fine] [--headings N] [--out FILE] [--plot PNG]` (cmd_lattice.cpp, docs/nav.md).
void add_lattice_command(CLI::App& app, int& exit_code);
/// `apple detect-pallet CLOUD.pcd [--T-world-camera POSE] [--json]` (docs/perception.md).
void add_detect_pallet_command(CLI::App& app, int& exit_code);
/// `apple eval detect`; `eval` is the `apple eval` parent command that main creates.
void add_eval_detect_command(CLI::App& eval, int& exit_code);
/// `apple eval grasp` (cmd_eval_grasp.cpp).
void add_eval_grasp_command(CLI::App& eval, int& exit_code);
/// `apple eval localize` (cmd_eval_localize.cpp, docs/nav.md).
void add_eval_localize_command(CLI::App& eval, int& exit_code);
/// `apple eval plan` (cmd_eval_plan.cpp, docs/nav.md).
void add_eval_plan_command(CLI::App& eval, int& exit_code);
/// `apple eval drive` (cmd_eval_drive.cpp, docs/nav.md).
void add_eval_drive_command(CLI::App& eval, int& exit_code);
void add_eval_dock_command(CLI::App& eval, int& exit_code);
void add_eval_stands_command(CLI::App& eval, int& exit_code);

}  // namespace apple::cli
