// The clearance field against the brute-force distance from a point to the blocked cells (as
// squares), its sign, its gradient against central differences, and the discs that cover a
// footprint.

#include "apple/nav/clearance_field.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

#include "apple/nav/footprint.hpp"

namespace apple::nav {
namespace {

CollisionGrid random_grid(std::mt19937_64& rng) {
  CollisionGrid grid{.cell_m = 0.1, .origin_m = {-1.0, 2.0}, .width = 60, .height = 40, .blocked = {}};
  grid.blocked.assign(60 * 40, 0);
  for (int k = 0; k < 8; ++k) {
    const int x0 = static_cast<int>(rng() % 55);
    const int y0 = static_cast<int>(rng() % 35);
    for (int y = y0; y < y0 + 1 + static_cast<int>(rng() % 5); ++y) {
      for (int x = x0; x < x0 + 1 + static_cast<int>(rng() % 5); ++x) grid.blocked[static_cast<std::size_t>(x + 60 * y)] = 1;
    }
  }
  return grid;
}

// Distance from p to the nearest blocked cell's square, the cells off the grid included (a ring
// of them suffices: nothing is nearer than the edge beyond it).
double brute_force_distance(const CollisionGrid& grid, const Eigen::Vector2d& p) {
  double best = std::numeric_limits<double>::infinity();
  for (int y = -1; y <= grid.height; ++y) {
    for (int x = -1; x <= grid.width; ++x) {
      if (!grid.is_blocked(x, y)) continue;
      const Eigen::Vector2d lo = grid.origin_m + Eigen::Vector2d(x, y) * grid.cell_m;
      const Eigen::Vector2d hi = lo + Eigen::Vector2d::Constant(grid.cell_m);
      best = std::min(best, (p - p.cwiseMax(lo).cwiseMin(hi)).norm());
    }
  }
  return best;
}

TEST(ClearanceField, IsAtMostFourTenthsOfACellOptimistic) {
  // The field is the distance between cell centres, less half a cell, interpolated: exact across
  // a straight edge, up to (sqrt(2) - 1) / 2 cells optimistic towards a corner and somewhat
  // pessimistic between centres. The smoother's clearance margin covers the optimistic part.
  std::mt19937_64 rng(11);
  double most_optimistic = -1.0;
  double most_pessimistic = 1.0;
  for (int trial = 0; trial < 4; ++trial) {
    const CollisionGrid grid = random_grid(rng);
    const ClearanceField field(grid);
    std::uniform_real_distribution<double> x(-1.0, 5.0);
    std::uniform_real_distribution<double> y(2.0, 6.0);
    for (int k = 0; k < 3000; ++k) {
      const Eigen::Vector2d p(x(rng), y(rng));
      const int cx = static_cast<int>(std::floor((p.x() - grid.origin_m.x()) / grid.cell_m));
      const int cy = static_cast<int>(std::floor((p.y() - grid.origin_m.y()) / grid.cell_m));
      const double value = field.at(p).distance_m;
      if (grid.is_blocked(cx, cy)) {
        EXPECT_LT(value, 0.5 * grid.cell_m) << "in a blocked cell at (" << p.x() << ", " << p.y() << ")";
        continue;
      }
      const double error = value - brute_force_distance(grid, p);
      most_optimistic = std::max(most_optimistic, error);
      most_pessimistic = std::min(most_pessimistic, error);
      EXPECT_LE(error, 0.4 * grid.cell_m) << "at (" << p.x() << ", " << p.y() << "), trial " << trial;
      EXPECT_GE(error, -0.6 * grid.cell_m) << "at (" << p.x() << ", " << p.y() << "), trial " << trial;
    }
  }
  std::printf("field - distance: from %.4f to %.4f m\n", most_pessimistic, most_optimistic);
}

TEST(ClearanceField, GradientMatchesCentralDifferences) {
  std::mt19937_64 rng(12);
  const CollisionGrid grid = random_grid(rng);
  const ClearanceField field(grid);
  std::uniform_real_distribution<double> x(-1.5, 5.5);  // also off the grid
  std::uniform_real_distribution<double> y(1.5, 6.5);
  const double h = 1e-7;
  for (int k = 0; k < 500; ++k) {
    const Eigen::Vector2d p(x(rng), y(rng));
    const Clearance c = field.at(p);
    const double dx = (field.at(p + Eigen::Vector2d(h, 0.0)).distance_m - field.at(p - Eigen::Vector2d(h, 0.0)).distance_m) / (2.0 * h);
    const double dy = (field.at(p + Eigen::Vector2d(0.0, h)).distance_m - field.at(p - Eigen::Vector2d(0.0, h)).distance_m) / (2.0 * h);
    EXPECT_NEAR(c.gradient.x(), dx, 1e-5) << "at (" << p.x() << ", " << p.y() << ")";
    EXPECT_NEAR(c.gradient.y(), dy, 1e-5) << "at (" << p.x() << ", " << p.y() << ")";
  }
}

TEST(ClearanceField, FallsOffBeyondTheGrid) {
  CollisionGrid grid{.cell_m = 0.1, .origin_m = {0.0, 0.0}, .width = 20, .height = 20, .blocked = std::vector<std::uint8_t>(400, 0)};
  const ClearanceField field(grid);
  EXPECT_NEAR(field.at({0.55, 1.05}).distance_m, 0.55, 1e-6) << "a cell centre of a free 2 x 2 m grid, 0.55 m from its edge";
  EXPECT_LT(field.at({-0.5, 1.0}).distance_m, -0.4);
  EXPECT_LT(field.at({5.0, 5.0}).distance_m, field.at({3.0, 3.0}).distance_m);
}

TEST(CoveringCircles, CoverEachRectangleAndBulgeNoMoreThanAsked) {
  std::mt19937_64 rng(13);
  for (const Footprint& f : {unloaded_footprint(), loaded_footprint()}) {
    for (const double bulge : {0.02, 0.05, 0.1}) {
      std::size_t total = 0;
      for (const Rectangle& r : f.parts) {
        const std::vector<FootprintCircle> circles = covering_circles({.name = f.name, .parts = {r}}, bulge);
        total += circles.size();
        std::uniform_real_distribution<double> x(r.x_min_m, r.x_max_m);
        std::uniform_real_distribution<double> y(r.y_min_m, r.y_max_m);
        for (int k = 0; k < 2000; ++k) {
          const double px = x(rng);
          const double py = y(rng);
          const bool covered = std::any_of(circles.begin(), circles.end(), [&](const FootprintCircle& c) {
            return std::hypot(px - c.x_m, py - c.y_m) <= c.radius_m + 1e-12;
          });
          ASSERT_TRUE(covered) << f.name << ", bulge " << bulge << ": (" << px << ", " << py << ")";
        }
        for (const FootprintCircle& c : circles) EXPECT_LE(c.radius_m - 0.5 * (r.y_max_m - r.y_min_m), bulge + 1e-12) << f.name;
      }
      EXPECT_EQ(covering_circles(f, bulge).size(), total) << "the footprint's circles are its rectangles' circles";
    }
  }
  EXPECT_THROW((void)covering_circles(unloaded_footprint(), 0.0), std::invalid_argument);
}

}  // namespace
}  // namespace apple::nav
