#pragma once
// What the evaluations in generated halls (`apple eval plan`, `drive`, `dock`, `stands`) share: the
// scenario they start from, the hall size option, the output folder, the mapped hall, and the hall
// from above.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>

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
  std::unique_ptr<nav::NdtMapper> mapper;  // mapper->map() is the map, in the hall's frame
};
/// `base`'s warehouse generated with `seed` at `size`, and mapped along its survey route (the
/// drive, dock and stand evaluations' first step); logs it as `command` ("eval dock").
[[nodiscard]] MappedHall map_generated_hall(const sim::Scenario& base, std::uint64_t seed, const Eigen::Vector2d& size, std::string_view command,
                                            Log& log);

/// A point appended to a plot's series, and a break in its line.
void append(plot::Series& series, double x, double y);
void gap(plot::Series& series);

/// Outlines of the hall's walls, racks, columns and floor pallets as one series of closed
/// polylines (hall frame, m).
[[nodiscard]] plot::Series hall_outline(const sim::Scenario& scenario);

}  // namespace apple::cli
