#pragma once
// What the evaluations in generated halls (`apple eval plan`, `drive`, `dock`, `stands`) share: the
// scenario they start from, the hall size option, the output folder, the mapped hall, and the hall
// from above.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include <CLI/CLI.hpp>
#include <Eigen/Core>

#include "apple/core/log.hpp"
#include "apple/nav/ndt_mapper.hpp"
#include "apple/plot/line_plot.hpp"
#include "apple/sim/scenario.hpp"

namespace apple::cli {

/// The scenario file `scenario` (empty: scenarios/warehouse.yaml under `root`, or under the data
/// root when `root` is empty). Throws as sim::load_scenario_file does.
[[nodiscard]] sim::Scenario load_base_scenario(const std::string& scenario, const std::string& root);

/// "WxH" in m, each side in [22, max_m] x [16, max_m]. Throws std::invalid_argument naming the
/// option and the text otherwise.
[[nodiscard]] Eigen::Vector2d parse_hall_size(const std::string& text, double max_m);

/// Creates `out` (and its parents); false, with `error` saying why, when it cannot be made a
/// folder: an unwritable output is bad input, to be found before the work.
[[nodiscard]] bool create_output_folder(const std::filesystem::path& out, std::string& error);

/// A generated hall and the map its mapping drive made of it.
struct MappedHall {
  sim::Scenario hall;
  Eigen::Vector2d size_m = Eigen::Vector2d::Zero();
  std::unique_ptr<nav::NdtMapper> mapper;  // mapper->map() is the map, in the hall's frame
};

/// The options the evaluations in a mapped hall (`apple eval drive`, `dock`, `stands`) share.
struct MappedHallOptions {
  std::string scenario{};  // empty: scenarios/warehouse.yaml under the data root
  std::string root{};
  std::string size{};      // "WxH" m; empty: the scenario's hall
  std::uint64_t seed = 1;
  std::string out{};       // the output folder
  bool json = false;
};
/// --scenario, --size, --seed (described by `seed_help`), --out, --root and --json on `cmd`.
void add_mapped_hall_options(CLI::App& cmd, MappedHallOptions& options, const std::string& seed_help);
/// The hall of `options` (its scenario's warehouse generated with its seed at its size, at most
/// 200 x 200 m), mapped along its survey route, after its output folder was made; logs it as
/// `command` ("eval dock"). Nothing, with the reason logged, when the folder cannot be made.
/// Throws as load_base_scenario and parse_hall_size do.
[[nodiscard]] std::optional<MappedHall> open_mapped_hall(const MappedHallOptions& options, std::string_view command, Log& log);

/// A point appended to a plot's series, and a break in its line.
void append(plot::Series& series, double x, double y);
void gap(plot::Series& series);

/// Outlines of the hall's walls, racks, columns and floor pallets as one series of closed
/// polylines (hall frame, m).
[[nodiscard]] plot::Series hall_outline(const sim::Scenario& scenario);

}  // namespace apple::cli
