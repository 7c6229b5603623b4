// apple lattice generate [--fine] [--headings N] [--out FILE] [--plot PNG]: generates the truck's
// lattice motion primitives from its model (docs/nav.md, "Lattice") and writes them as a lattice
// file, with a picture of the primitives leaving two headings.

#include <CLI/CLI.hpp>
#include <fmt/core.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>

#include "apple/core/log.hpp"
#include "apple/nav/lattice.hpp"
#include "apple/nav/lattice_io.hpp"
#include "apple/plot/line_plot.hpp"
#include "commands.hpp"
#include "exit_codes.hpp"

namespace apple::cli {
namespace {

struct LatticeGenerateOptions {
  bool fine = false;
  int headings = 16;
  std::string out = "lattice.json";
  std::string plot = "lattice.png";
};

/// The primitives leaving `heading`, forwards and backwards, as two series of polylines.
void add_heading(plot::LinePlot& plot, const nav::PrimitiveSet& set, int heading) {
  const double degrees = nav::heading_angle_rad(heading, set.config.headings) * 180.0 / std::numbers::pi;
  plot::Series forward{.name = fmt::format("forward from {:.1f} deg", degrees)};
  plot::Series reverse{.name = fmt::format("reverse from {:.1f} deg", degrees)};
  for (int i = set.heading_begin[heading]; i < set.heading_begin[heading + 1]; ++i) {
    const nav::MotionPrimitive& p = set.primitives[static_cast<std::size_t>(i)];
    plot::Series& s = p.reverse ? reverse : forward;
    for (const nav::PrimitiveSample& sample : p.samples) {
      s.x.push_back(sample.x_m);
      s.y.push_back(sample.y_m);
    }
    s.x.push_back(std::numeric_limits<double>::quiet_NaN());  // a gap between primitives
    s.y.push_back(std::numeric_limits<double>::quiet_NaN());
  }
  plot.series.push_back(std::move(forward));
  plot.series.push_back(std::move(reverse));
}

int run_lattice_generate(const LatticeGenerateOptions& options) {
  auto log = make_console_log();
  nav::LatticeConfig config = options.fine ? nav::fine_lattice_config() : nav::LatticeConfig{};
  config.headings = options.headings;
  config.max_heading_change = std::min(config.max_heading_change, options.headings / 4);
  const auto start = std::chrono::steady_clock::now();
  const nav::PrimitiveSet set = nav::generate_primitives(config, {}, {}, {nav::unloaded_footprint(), nav::loaded_footprint()});
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  double shortest = std::numeric_limits<double>::infinity();
  double longest = 0.0;
  int reverse = 0;
  for (const nav::MotionPrimitive& p : set.primitives) {
    shortest = std::min(shortest, p.length_m);
    longest = std::max(longest, p.length_m);
    reverse += p.reverse ? 1 : 0;
  }
  log->info("lattice: {} primitives ({} reverse) on a {:.2f} m grid with {} headings, {:.2f} to {:.2f} m long, generated in {:.2f} s",
            set.primitives.size(), reverse, config.resolution_m, config.headings, shortest, longest, seconds);
  try {
    nav::write_primitive_set(options.out, set);
  } catch (const nav::LatticeFileError& e) {
    log->error("{}", e.what());
    return kExitUsage;
  }
  plot::LinePlot plot{.title = fmt::format("Lattice primitives from one state ({:.2f} m grid)", config.resolution_m),
                      .x_label = "x [m]",
                      .y_label = "y [m]",
                      .width_px = 900,
                      .height_px = 700};
  add_heading(plot, set, 0);
  add_heading(plot, set, config.headings / 8);  // 45 degrees
  try {
    plot::write_line_plot_png(options.plot, plot);
  } catch (const std::runtime_error& e) {
    log->error("{}", e.what());
    return kExitUsage;
  }
  log->info("  wrote {} and {}", options.out, options.plot);
  return kExitOk;
}

}  // namespace

void add_lattice_command(CLI::App& app, int& exit_code) {
  auto* lattice = app.add_subcommand("lattice", "The truck's lattice motion primitives");
  lattice->require_subcommand(1);
  auto options = std::make_shared<LatticeGenerateOptions>();
  auto* generate = lattice->add_subcommand("generate", "Generate the primitives from the truck's model and write them as a lattice file");
  generate->add_flag("--fine", options->fine, "The fine docking set (0.1 m grid, 0.2 m/s) instead of the 0.2 m driving set");
  generate->add_option("--headings", options->headings, "Headings of the lattice")->check(CLI::IsMember({8, 16}));
  generate->add_option("--out", options->out, "Lattice file to write (JSON, docs/nav.md)");
  generate->add_option("--plot", options->plot, "Picture of the primitives from 0 and 45 degrees (PNG)");
  generate->callback([options, &exit_code] { exit_code = run_lattice_generate(*options); });
}

}  // namespace apple::cli
