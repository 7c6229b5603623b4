#include "apple/nav/footprint.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace apple::nav {

Footprint unloaded_footprint() {
  return {.name = "unloaded", .parts = {{.x_min_m = -0.2, .x_max_m = 1.9, .y_min_m = -0.3, .y_max_m = 0.3}}};
}

Footprint loaded_footprint() {
  return {.name = "loaded",
          .parts = {{.x_min_m = -0.2, .x_max_m = 1.9, .y_min_m = -0.3, .y_max_m = 0.3},
                    {.x_min_m = 0.2, .x_max_m = 1.8, .y_min_m = -0.5, .y_max_m = 0.5}}};
}

double footprint_radius_m(const Footprint& footprint) {
  double radius = 0.0;
  for (const Rectangle& r : footprint.parts) {
    const double x = std::max(std::abs(r.x_min_m), std::abs(r.x_max_m));
    const double y = std::max(std::abs(r.y_min_m), std::abs(r.y_max_m));
    radius = std::max(radius, std::hypot(x, y));
  }
  return radius;
}

void validate_footprint(const Footprint& footprint) {
  if (footprint.parts.empty()) throw std::invalid_argument(fmt::format("footprint '{}': no rectangle", footprint.name));
  for (std::size_t i = 0; i < footprint.parts.size(); ++i) {
    const Rectangle& r = footprint.parts[i];
    const bool finite = std::isfinite(r.x_min_m) && std::isfinite(r.x_max_m) && std::isfinite(r.y_min_m) && std::isfinite(r.y_max_m);
    if (!finite || !(r.x_min_m < r.x_max_m) || !(r.y_min_m < r.y_max_m)) {
      throw std::invalid_argument(fmt::format("footprint '{}', rectangle {}: x [{}, {}] m, y [{}, {}] m is not a finite rectangle with area",
                                              footprint.name, i, r.x_min_m, r.x_max_m, r.y_min_m, r.y_max_m));
    }
  }
}

std::vector<FootprintCircle> covering_circles(const Footprint& footprint, double max_bulge_m) {
  validate_footprint(footprint);
  if (!(max_bulge_m > 0.0)) throw std::invalid_argument(fmt::format("covering_circles: max_bulge_m {} is not > 0", max_bulge_m));
  std::vector<FootprintCircle> circles;
  for (const Rectangle& r : footprint.parts) {
    const double length = r.x_max_m - r.x_min_m;
    const double half_width = 0.5 * (r.y_max_m - r.y_min_m);
    // A piece of length l has the circumscribed radius hypot(l / 2, half_width); solve for l.
    const double max_piece = 2.0 * std::sqrt(max_bulge_m * (max_bulge_m + 2.0 * half_width));
    const int pieces = static_cast<int>(std::ceil(length / max_piece - 1e-9));
    const double piece = length / pieces;
    for (int k = 0; k < pieces; ++k) {
      circles.push_back({.x_m = r.x_min_m + (k + 0.5) * piece, .y_m = 0.5 * (r.y_min_m + r.y_max_m), .radius_m = std::hypot(0.5 * piece, half_width)});
    }
  }
  return circles;
}

}  // namespace apple::nav
