#pragma once
// What the planner's, the smoother's and the tracker's tests share: the default primitive set
// (both footprints) with its free-space costs, built once per test program, and seeded random
// halls with free poses in them.

#include <cstdint>
#include <memory>
#include <numbers>
#include <random>

#include "apple/core/pose2.hpp"
#include "apple/nav/collision_grid.hpp"
#include "apple/nav/footprint.hpp"
#include "apple/nav/free_space_costs.hpp"
#include "apple/nav/lattice.hpp"

namespace apple::nav {

inline const PrimitiveSet& primitive_set() {
  static const PrimitiveSet set = generate_primitives({}, {}, {}, {unloaded_footprint(), loaded_footprint()});
  return set;
}

/// The set's free-space costs, built once for all the planners of a test program.
inline const std::shared_ptr<const FreeSpaceCosts>& costs() {
  static const auto shared = std::make_shared<const FreeSpaceCosts>(primitive_set());
  return shared;
}

/// A hall of 30 x 20 m at 0.1 m, its border blocked, with `racks` random axis-aligned blocks
/// (1 x 2..8 m, either way round) drawn by `rng`.
inline CollisionGrid random_hall(std::mt19937_64& rng, int racks) {
  CollisionGrid grid{.cell_m = 0.1, .origin_m = {-15.0, -10.0}, .width = 300, .height = 200, .blocked = {}};
  grid.blocked.assign(300 * 200, 0);
  auto block = [&](int x, int y) {
    if (x >= 0 && y >= 0 && x < 300 && y < 200) grid.blocked[static_cast<std::size_t>(x + 300 * y)] = 1;
  };
  for (int x = 0; x < 300; ++x) {
    block(x, 0);
    block(x, 199);
  }
  for (int y = 0; y < 200; ++y) {
    block(0, y);
    block(299, y);
  }
  std::uniform_int_distribution<int> at_x(10, 280);
  std::uniform_int_distribution<int> at_y(10, 180);
  std::uniform_int_distribution<int> length(20, 80);
  for (int k = 0; k < racks; ++k) {
    const int x0 = at_x(rng);
    const int y0 = at_y(rng);
    const bool along_x = rng() % 2 == 0;
    const int w = along_x ? length(rng) : 10;
    const int h = along_x ? 10 : length(rng);
    for (int y = y0; y < y0 + h; ++y) {
      for (int x = x0; x < x0 + w; ++x) block(x, y);
    }
  }
  return grid;
}

/// A pose anywhere in the hall (not on the lattice) where `footprint` is free.
inline Pose2 free_pose(std::mt19937_64& rng, const CollisionGrid& grid, const Footprint& footprint) {
  std::uniform_real_distribution<double> x(-14.0, 14.0);
  std::uniform_real_distribution<double> y(-9.0, 9.0);
  std::uniform_real_distribution<double> theta(-std::numbers::pi, std::numbers::pi);
  for (;;) {
    const Pose2 p{x(rng), y(rng), theta(rng)};
    if (!footprint_blocked(grid, footprint, p)) return p;
  }
}

}  // namespace apple::nav
