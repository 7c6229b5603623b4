#include "apple/nav/collision_grid.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>

namespace apple::nav {
namespace {

TEST(CollisionGrid, FromAnOccupancyGridEachCoarseCellBecomesItsFineCells) {
  OccupancyGrid2D coarse{.resolution_m = 0.4, .origin_m = {-1.0, 2.0}, .width = 2, .height = 2,
                         .cells = {GridCell::kFree, GridCell::kOccupied, GridCell::kUnknown, GridCell::kFree}};
  const CollisionGrid strict = collision_grid_from(coarse, 0.1);
  ASSERT_EQ(strict.width, 8);
  ASSERT_EQ(strict.height, 8);
  EXPECT_EQ(strict.origin_m, coarse.origin_m);
  EXPECT_FALSE(strict.is_blocked(0, 0));
  EXPECT_TRUE(strict.is_blocked(4, 0));   // occupied
  EXPECT_TRUE(strict.is_blocked(3, 7));   // unknown, blocked by default
  EXPECT_FALSE(strict.is_blocked(7, 7));
  EXPECT_TRUE(strict.is_blocked(8, 0));   // off the grid
  EXPECT_FALSE(collision_grid_from(coarse, 0.1, false).is_blocked(3, 7));
  EXPECT_THROW((void)collision_grid_from(coarse, 0.3), std::invalid_argument);
  EXPECT_THROW((void)collision_grid_from(coarse, 0.0), std::invalid_argument);
}

TEST(CollisionGrid, TheFootprintTestAgreesWithPointsOfTheFootprint) {
  // One blocked cell; random poses near it. Blocked when a point of the footprint lies in the cell;
  // not blocked when the footprint grown by 1 cm misses it.
  CollisionGrid grid{.cell_m = 0.1, .origin_m = {0.0, 0.0}, .width = 80, .height = 80, .blocked = {}};
  grid.blocked.assign(80 * 80, 0);
  grid.blocked[40 + 80 * 40] = 1;  // [4.0, 4.1] x [4.0, 4.1] m
  const Footprint footprint = loaded_footprint();
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> position(2.0, 6.0);
  std::uniform_real_distribution<double> heading(-3.14159, 3.14159);
  int hits = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const Pose2 pose{.x_m = position(rng), .y_m = position(rng), .theta_rad = heading(rng)};
    auto touches = [&](double grow) {
      const double c = std::cos(pose.theta_rad);
      const double s = std::sin(pose.theta_rad);
      for (const Rectangle& r : footprint.parts) {
        for (double bx = r.x_min_m - grow; bx <= r.x_max_m + grow + 1e-12; bx += 0.004) {
          for (double by = r.y_min_m - grow; by <= r.y_max_m + grow + 1e-12; by += 0.004) {
            const double x = pose.x_m + c * bx - s * by;
            const double y = pose.y_m + s * bx + c * by;
            if (x >= 4.0 && x < 4.1 && y >= 4.0 && y < 4.1) return true;
          }
        }
      }
      return false;
    };
    const bool blocked = footprint_blocked(grid, footprint, pose);
    if (touches(0.0)) {
      EXPECT_TRUE(blocked) << "trial " << trial;
    }
    if (!touches(0.01)) {
      EXPECT_FALSE(blocked) << "trial " << trial;
    }
    hits += blocked ? 1 : 0;
  }
  EXPECT_GT(hits, 20);
  // Leaving the grid counts as blocked.
  EXPECT_TRUE(footprint_blocked(grid, footprint, {.x_m = 0.1, .y_m = 4.0, .theta_rad = 0.0}));
}

}  // namespace
}  // namespace apple::nav
