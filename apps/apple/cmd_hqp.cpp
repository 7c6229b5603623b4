// apple hqp solve FILE [--repeat N] [--json]: solves a stack file (docs/hqp.md), e.g. one tick a
// controller dumped, and prints the solution, each level's violation and the time per solve.
// Exit codes: 0 solved, 2 bad file or bad input, 3 max_iterations.

#include <CLI/CLI.hpp>
#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "apple/hqp/solver.hpp"
#include "apple/hqp/stack_io.hpp"
#include "commands.hpp"
#include "exit_codes.hpp"

namespace apple::cli {
namespace {

struct SolveOptionsCli {
  std::string file;
  int repeat = 1;
  bool json = false;
};

/// Median wall time per solve in ns over `repeat` solves with `options`.
double median_solve_ns(const hqp::Stack& stack, hqp::HqpWorkspace& workspace, const hqp::SolveOptions& options,
                       int repeat) {
  std::vector<double> times;
  times.reserve(static_cast<std::size_t>(repeat));
  for (int i = 0; i < repeat; ++i) {
    const auto start = std::chrono::steady_clock::now();
    const hqp::HqpResult& result = hqp::solve(stack, workspace, options);
    const auto stop = std::chrono::steady_clock::now();
    if (result.status == hqp::HqpStatus::kBadInput) break;
    times.push_back(std::chrono::duration<double, std::nano>(stop - start).count());
  }
  if (times.empty()) return 0.0;
  std::nth_element(times.begin(), times.begin() + static_cast<std::ptrdiff_t>(times.size() / 2), times.end());
  return times[times.size() / 2];
}

std::string label(const std::vector<std::string>& names, std::size_t i, const char* fallback) {
  return i < names.size() && !names[i].empty() ? names[i] : fmt::format("{}{}", fallback, i);
}

int run_solve(const SolveOptionsCli& cli) {
  const hqp::StackFile file = hqp::read_stack_file(cli.file);
  const hqp::Stack& stack = file.stack;
  int max_rows = 1;
  for (const hqp::Level& level : stack.levels) max_rows = std::max(max_rows, level.rows());
  hqp::HqpWorkspace workspace(std::max(stack.n, 1), max_rows, std::max(static_cast<int>(stack.levels.size()), 1));

  const double cold_ns = median_solve_ns(stack, workspace, {.warm_start = false}, cli.repeat);
  const double warm_ns = median_solve_ns(stack, workspace, {.warm_start = true}, cli.repeat);
  const hqp::HqpResult& result = hqp::solve(stack, workspace, {.warm_start = false});

  if (result.status == hqp::HqpStatus::kBadInput) {
    const auto level = static_cast<std::size_t>(std::max(result.bad.level, 0));
    const std::string where =
        result.bad.level < 0 ? std::string("the stack")
        : result.bad.row < 0 ? fmt::format("level {} ({})", result.bad.level, label(file.level_names, level, "level"))
                             : fmt::format("level {} ({}), row {} ({})", result.bad.level,
                                           label(file.level_names, level, "level"), result.bad.row,
                                           label(level < file.row_names.size() ? file.row_names[level] : std::vector<std::string>{},
                                                 static_cast<std::size_t>(result.bad.row), "row"));
    if (cli.json) {
      fmt::print("{}\n", nlohmann::json{{"status", "bad_input"},
                                        {"level", result.bad.level},
                                        {"row", result.bad.row},
                                        {"reason", hqp::to_string(result.bad.reason)}}.dump(2));
    } else {
      fmt::print(stderr, "apple: bad input: {}: {} at {}\n", cli.file, hqp::to_string(result.bad.reason), where);
    }
    return kExitUsage;
  }

  if (cli.json) {
    nlohmann::json levels = nlohmann::json::array();
    for (std::size_t p = 0; p < stack.levels.size(); ++p) {
      nlohmann::json active = nlohmann::json::array();
      for (const hqp::RowState s : result.active_set(static_cast<int>(p))) active.push_back(hqp::to_string(s));
      levels.push_back({{"name", label(file.level_names, p, "level")},
                        {"violation", result.violation[p]},
                        {"iterations", result.level_iterations[p]},
                        {"row_state", active}});
    }
    nlohmann::json x = nlohmann::json::object();
    for (std::size_t j = 0; j < result.x.size(); ++j) x[label(file.variable_names, j, "x")] = result.x[j];
    fmt::print("{}\n", nlohmann::json{{"status", hqp::to_string(result.status)},
                                      {"x", x},
                                      {"levels", levels},
                                      {"iterations", result.iterations},
                                      {"repeat", cli.repeat},
                                      {"median_cold_ns", cold_ns},
                                      {"median_warm_ns", warm_ns}}.dump(2));
  } else {
    fmt::print("status: {} ({} iterations)\n", hqp::to_string(result.status), result.iterations);
    fmt::print("solution:\n");
    for (std::size_t j = 0; j < result.x.size(); ++j) {
      fmt::print("  {:<12} {: .9g}\n", label(file.variable_names, j, "x"), result.x[j]);
    }
    fmt::print("levels:\n");
    for (std::size_t p = 0; p < stack.levels.size(); ++p) {
      int active = 0;
      for (const hqp::RowState s : result.active_set(static_cast<int>(p))) active += s != hqp::RowState::kInactive ? 1 : 0;
      fmt::print("  {:<12} violation {:.9g}  ({} of {} rows active)\n", label(file.level_names, p, "level"),
                 result.violation[p], active, stack.levels[p].rows());
    }
    fmt::print("time per solve (median of {}): cold {:.0f} ns, warm {:.0f} ns\n", cli.repeat, cold_ns, warm_ns);
  }
  return result.status == hqp::HqpStatus::kSolved ? kExitOk : kExitNotFound;
}

}  // namespace

void add_hqp_command(CLI::App& app, int& exit_code) {
  auto* hqp = app.add_subcommand("hqp", "The hierarchical QP solver");
  hqp->require_subcommand(1);
  auto* solve = hqp->add_subcommand("solve", "Solve a stack file (format: docs/hqp.md)");
  // Shared with the callback, which CLI11 keeps after this function returns.
  auto cli = std::make_shared<SolveOptionsCli>();
  solve->add_option("FILE", cli->file, "Stack file (JSON)")->required();
  solve->add_option("--repeat", cli->repeat, "Solves to time (median reported)")->default_val(1)->check(CLI::Range(1, 10000000));
  solve->add_flag("--json", cli->json, "Print one JSON object");
  solve->callback([cli, &exit_code] { exit_code = run_solve(*cli); });
}

}  // namespace apple::cli
