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

/// A disc of the floor in the base frame.
struct FootprintCircle {
  double x_m = 0.0;
  double y_m = 0.0;
  double radius_m = 0.0;
};

/// Discs whose union covers the footprint, for clearance tests against a distance field: each
/// rectangle cut along x into the fewest equal pieces whose circumscribed circles bulge at most
/// `max_bulge_m` beyond its sides. Throws std::invalid_argument for a bulge not > 0 or an invalid
/// footprint.
[[nodiscard]] std::vector<FootprintCircle> covering_circles(const Footprint& footprint, double max_bulge_m = 0.05);

/// Throws std::invalid_argument naming the footprint and the rectangle for an empty footprint, a
/// non-finite bound or a rectangle without area.
void validate_footprint(const Footprint& footprint);

}  // namespace apple::nav
