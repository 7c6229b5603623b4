#pragma once
// The truck's outline on the floor, for collision checks of planned motions: a union of
// rectangles in the base frame (reference point at the middle of the fixed axle, x towards the
// steer wheel, y to the left).

#include <string>
#include <vector>

namespace apple::nav {

struct Rectangle {
  double x_min_m = 0.0;
  double x_max_m = 0.0;
  double y_min_m = 0.0;
  double y_max_m = 0.0;
};

struct Footprint {
  std::string name;
  std::vector<Rectangle> parts;  // their union; each with x_min < x_max and y_min < y_max
};

/// The empty CitiTruck: x in [-0.2, 1.9] m, y within +-0.3 m (../shared/FACTS.md).
[[nodiscard]] Footprint unloaded_footprint();

/// With a pallet on the forks: the truck, and +-0.5 m over x in [0.2, 1.8] m (FACTS.md).
[[nodiscard]] Footprint loaded_footprint();

/// The largest distance of the footprint's corners from the reference point, m.
[[nodiscard]] double footprint_radius_m(const Footprint& footprint);

/// Throws std::invalid_argument naming the footprint and the rectangle for an empty footprint, a
/// non-finite bound or a rectangle without area.
void validate_footprint(const Footprint& footprint);

}  // namespace apple::nav
