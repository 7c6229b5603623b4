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

}  // namespace apple::nav
