#include "hall_commands.hpp"

#include <fmt/core.h>

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <system_error>
#include <utility>

#include "apple/core/data_root.hpp"
#include "apple/eval/mapping_drive.hpp"
#include "apple/eval/plan_queries.hpp"
#include "apple/sim/warehouse.hpp"
#include "apple/sim/world.hpp"

namespace apple::cli {

sim::Scenario load_base_scenario(const std::string& scenario, const std::string& root) {
  const std::filesystem::path data = root.empty() ? data_root() : std::filesystem::path(root);
  const std::filesystem::path file = scenario.empty() ? data / "scenarios/warehouse.yaml" : std::filesystem::path(scenario);
  return sim::load_scenario_file(file, data);
}

Eigen::Vector2d parse_hall_size(const std::string& text, double max_m) {
  double w = 0.0;
  double h = 0.0;
  char x = 0;
  std::istringstream in(text);
  if (!(in >> w >> x >> h) || x != 'x' || !in.eof() || !(w >= 22.0 && h >= 16.0 && w <= max_m && h <= max_m)) {
    throw std::invalid_argument(fmt::format("--size '{}': expected WxH in m, each in [22, {:.0f}] x [16, {:.0f}] (e.g. 50x30)", text, max_m, max_m));
  }
  return {w, h};
}

bool create_output_folder(const std::filesystem::path& out, std::string& error) {
  std::error_code code;
  std::filesystem::create_directories(out, code);
  if (!code && std::filesystem::is_directory(out)) return true;
  error = code ? code.message() : "not a folder";
  return false;
}

void add_mapped_hall_options(CLI::App& cmd, MappedHallOptions& options, const std::string& seed_help) {
  cmd.add_option("--scenario", options.scenario, "Scenario YAML the hall starts from (default: scenarios/warehouse.yaml)")->check(CLI::ExistingFile);
  cmd.add_option("--size", options.size, "Hall size WxH in m (default: the scenario's), e.g. 30x20");
  cmd.add_option("--seed", options.seed, seed_help);
  cmd.add_option("--out", options.out, "Output folder (created)");
  cmd.add_option("--root", options.root, "Folder that holds models/ and scenarios/")->check(CLI::ExistingDirectory);
  cmd.add_flag("--json", options.json, "Print one JSON object instead of text");
}

std::optional<MappedHall> open_mapped_hall(const MappedHallOptions& options, std::string_view command, Log& log) {
  const sim::Scenario base = load_base_scenario(options.scenario, options.root);
  const Eigen::Vector2d size = options.size.empty() ? base.hall_size_m : parse_hall_size(options.size, 200.0);
  if (std::string error; !create_output_folder(options.out, error)) {
    log.error("{}: cannot create the output folder '{}': {}", command, options.out, error);
    return std::nullopt;
  }
  MappedHall mapped{.hall = eval::generated_hall(base, options.seed, size), .size_m = size, .mapper = nullptr};
  log.info("{}: hall of {:.0f} x {:.0f} m (seed {}), mapping it along its survey route", command, size.x(), size.y(), options.seed);
  sim::World world(mapped.hall);
  eval::MappingDriveConfig mapping;
  mapping.mapper = eval::mapper_config_for(mapped.hall);
  mapped.mapper = std::make_unique<nav::NdtMapper>(mapping.mapper, mapped.hall.truck);
  const eval::MappingDriveResult drive = eval::run_mapping_drive(world, sim::survey_route(mapped.hall), *mapped.mapper, mapping);
  log.info("  mapped: {:.0f} m, {} scans, mapping RMSE {:.1f} cm", drive.distance_m, drive.samples.size(),
           100.0 * eval::trajectory_error(drive.samples).position_rmse_m);
  return mapped;
}

void append(plot::Series& series, double x, double y) {
  series.x.push_back(x);
  series.y.push_back(y);
}

void gap(plot::Series& series) { append(series, std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN()); }

plot::Series hall_outline(const sim::Scenario& s) {
  plot::Series out{.name = "walls, racks, columns, pallets"};
  auto rectangle = [&](double cx, double cy, double hx, double hy, double theta) {
    const double c = std::cos(theta);
    const double sn = std::sin(theta);
    for (const auto& [u, v] : {std::pair{-1.0, -1.0}, {1.0, -1.0}, {1.0, 1.0}, {-1.0, 1.0}, {-1.0, -1.0}}) {
      out.x.push_back(cx + c * u * hx - sn * v * hy);
      out.y.push_back(cy + sn * u * hx + c * v * hy);
    }
    out.x.push_back(std::numeric_limits<double>::quiet_NaN());
    out.y.push_back(std::numeric_limits<double>::quiet_NaN());
  };
  rectangle(0.0, 0.0, 0.5 * s.hall_size_m.x(), 0.5 * s.hall_size_m.y(), 0.0);
  for (const Eigen::Vector2d& p : s.pillars) rectangle(p.x(), p.y(), 0.2, 0.2, 0.0);
  for (const sim::RackSpec& r : s.racks) rectangle(r.pose.x_m, r.pose.y_m, 0.5 * r.size_m.x(), 0.5 * r.size_m.y(), r.pose.theta_rad);
  for (const sim::PalletSpec& p : s.pallets) {
    rectangle(p.pose.x_m, p.pose.y_m, 0.5 * p.geometry.length_m, 0.5 * p.geometry.width_m, p.pose.theta_rad);
  }
  return out;
}

}  // namespace apple::cli
