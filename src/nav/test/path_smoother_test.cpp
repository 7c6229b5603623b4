// The path smoother on planned paths in seeded random halls: it ends at the exact goal, stays
// within the truck's steering limits, drives the tricycle's motion, keeps the footprint off
// blocked cells and is not longer than the lattice path; and every bad input gets its status.

#include "apple/nav/path_smoother.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <memory>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "apple/nav/lattice_planner.hpp"
#include "planning_fixtures.hpp"

namespace apple::nav {
namespace {

// Heading change predicted by the steering between consecutive points, against the one the poses show.
double worst_motion_error(const std::vector<PathPoint>& points, double wheelbase_m) {
  double worst = 0.0;
  for (std::size_t k = 1; k < points.size(); ++k) {
    const PathPoint& a = points[k - 1];
    const PathPoint& b = points[k];
    if (a.reverse != b.reverse) continue;  // a cusp: the truck stands while it steers
    const double ds = std::hypot(b.pose.x_m - a.pose.x_m, b.pose.y_m - a.pose.y_m);
    const double d = b.reverse ? -1.0 : 1.0;
    const double predicted = d * ds * 0.5 * (std::tan(a.steering_rad) + std::tan(b.steering_rad)) / wheelbase_m;
    worst = std::max(worst, std::abs(wrap_angle(b.pose.theta_rad - a.pose.theta_rad) - predicted));
    // The direction of travel is the heading (forwards) or against it (backwards).
    const double travel = std::atan2(b.pose.y_m - a.pose.y_m, b.pose.x_m - a.pose.x_m);
    const double mean_heading = a.pose.theta_rad + 0.5 * wrap_angle(b.pose.theta_rad - a.pose.theta_rad);
    if (ds > 1e-6) worst = std::max(worst, std::abs(wrap_angle(travel - mean_heading - (b.reverse ? std::numbers::pi : 0.0))));
  }
  return worst;
}

// Both solvers are held to the same properties on the same paths.
class PathSmootherWithSolver : public ::testing::TestWithParam<SmootherSolver> {};

TEST_P(PathSmootherWithSolver, PlannedPathsInRandomHallsEndAtTheExactGoalWithinTheLimitsAndOffObstacles) {
  const PrimitiveSet& set = primitive_set();
  const interfaces::TricycleGeometry geometry;
  const interfaces::TricycleLimits limits;
  int smoothed = 0;
  int paths = 0;
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    std::mt19937_64 rng(seed);
    const CollisionGrid grid = random_hall(rng, 14);
    for (int fp = 0; fp < 2; ++fp) {
      LatticePlanner planner(set, grid, {.footprint = fp, .time_budget_s = 0.2}, costs());
      // No time budget to speak of: what is smoothed depends on the iterations, not on the machine.
      PathSmoother smoother(grid, set.footprints[static_cast<std::size_t>(fp)], geometry, limits, {.solver = GetParam(), .time_budget_s = 60.0});
      for (int q = 0; q < 5; ++q) {
        const Pose2 start = free_pose(rng, grid, set.footprints[static_cast<std::size_t>(fp)]);
        const Pose2 goal = free_pose(rng, grid, set.footprints[static_cast<std::size_t>(fp)]);
        const PlannedPath plan = planner.plan(start, goal);
        if (plan.status != PlanStatus::kFound) continue;
        SCOPED_TRACE(::testing::Message() << "seed " << seed << ", footprint " << fp << ", query " << q << ": (" << start.x_m << ", "
                                          << start.y_m << ", " << start.theta_rad << ") to (" << goal.x_m << ", " << goal.y_m << ", "
                                          << goal.theta_rad << ")");
        ++paths;
        const std::vector<PathPoint> lattice = path_points(plan, set, grid);
        const SmoothedPath path = smoother.smooth(lattice, start, goal);
        if (path.status != SmoothStatus::kSmoothed) {
          EXPECT_TRUE(fell_back(path.status)) << to_string(path.status);
          EXPECT_EQ(path.points.size(), lattice.size()) << "a fallback returns the lattice path";
          continue;
        }
        ++smoothed;
        EXPECT_NEAR(path.points.front().pose.x_m, start.x_m, 1e-6);
        EXPECT_NEAR(path.points.front().pose.y_m, start.y_m, 1e-6);
        EXPECT_LE(path.end_position_error_m, 0.01);
        EXPECT_LE(path.end_heading_error_rad, 0.3 * std::numbers::pi / 180.0);
        EXPECT_LE(path.max_abs_steering_rad, SmootherConfig{}.max_steering_rad + 1e-6);
        EXPECT_LE(worst_motion_error(path.points, geometry.wheelbase_m), 2e-3) << "the points follow the tricycle's motion";
        for (const PathPoint& p : path.points) ASSERT_FALSE(footprint_blocked(grid, set.footprints[static_cast<std::size_t>(fp)], p.pose));
        // Shorter or about as long: the lattice ends near the goal, not at it.
        EXPECT_LE(path.length_m, plan.length_m + 1.0);
        for (std::size_t k = 1; k < path.points.size(); ++k) {
          EXPECT_LE(std::hypot(path.points[k].pose.x_m - path.points[k - 1].pose.x_m, path.points[k].pose.y_m - path.points[k - 1].pose.y_m),
                    SmootherConfig{}.output_spacing_m + 1e-9);
        }
      }
    }
  }
  std::printf("smoothed %d of %d paths (seeds 1-4)\n", smoothed, paths);
  ASSERT_GE(paths, 20);
  EXPECT_GE(smoothed, paths * 9 / 10);
}

INSTANTIATE_TEST_SUITE_P(Solvers, PathSmootherWithSolver, ::testing::Values(SmootherSolver::kInteriorPoint, SmootherSolver::kIpopt),
                         [](const ::testing::TestParamInfo<SmootherSolver>& solver) {
                           return solver.param == SmootherSolver::kIpopt ? std::string("Ipopt") : std::string("InteriorPoint");
                         });

/// A straight corridor along x, 1.2 m wide inside, `length_m` long, with walls of 0.1 m.
CollisionGrid corridor(double length_m) {
  CollisionGrid grid{.cell_m = 0.1, .origin_m = {0.0, 0.0}, .width = static_cast<int>(std::lround(length_m / 0.1)), .height = 14, .blocked = {}};
  grid.blocked.assign(static_cast<std::size_t>(grid.width * grid.height), 0);
  for (int x = 0; x < grid.width; ++x) {
    grid.blocked[static_cast<std::size_t>(x)] = 1;
    grid.blocked[static_cast<std::size_t>(x + grid.width * (grid.height - 1))] = 1;
  }
  return grid;
}

/// A straight forward path along the corridor's middle, every 0.05 m.
std::vector<PathPoint> straight(double from_m, double to_m, bool reverse = false) {
  std::vector<PathPoint> points;
  for (double x = from_m; x <= to_m + 1e-9; x += 0.05) points.push_back({.pose = {x, 0.7, 0.0}, .steering_rad = 0.0, .reverse = reverse});
  return points;
}

TEST(PathSmoother, AnOffsetGoalInACorridorIsReachedExactly) {
  const CollisionGrid grid = corridor(12.0);
  PathSmoother smoother(grid, unloaded_footprint(), {}, {});
  // The lattice ends 4 cm to the side and 2 deg off: the smoother ends where the goal is.
  const Pose2 goal{9.0, 0.74, 0.035};
  const SmoothedPath path = smoother.smooth(straight(1.0, 9.0), {1.0, 0.7, 0.0}, goal);
  ASSERT_EQ(path.status, SmoothStatus::kSmoothed) << path.solver_message;
  EXPECT_LE(path.end_position_error_m, 1e-4);
  EXPECT_LE(path.end_heading_error_rad, 1e-4);
  for (const PathPoint& p : path.points) ASSERT_FALSE(footprint_blocked(grid, unloaded_footprint(), p.pose));
}

TEST(PathSmoother, AGoalThatCannotBeReachedNearThePathFallsBackToIt) {
  // Forwards only, in a corridor too narrow to turn: a goal behind the path's end cannot be reached.
  const CollisionGrid grid = corridor(12.0);
  PathSmoother smoother(grid, unloaded_footprint(), {}, {}, {.time_budget_s = 1.0});
  const std::vector<PathPoint> lattice = straight(1.0, 8.0);
  const SmoothedPath path = smoother.smooth(lattice, {1.0, 0.7, 0.0}, {4.0, 0.7, std::numbers::pi});
  EXPECT_TRUE(fell_back(path.status)) << to_string(path.status);
  EXPECT_FALSE(path.solver_message.empty());
  ASSERT_EQ(path.points.size(), lattice.size());
  EXPECT_EQ(path.points.back().pose.x_m, lattice.back().pose.x_m);
  EXPECT_GT(path.end_position_error_m, 3.0) << "the fallback's end error is the lattice path's, reported as it is";
}

TEST(PathSmoother, BadInputGetsItsStatus) {
  const CollisionGrid grid = corridor(12.0);
  PathSmoother smoother(grid, unloaded_footprint(), {}, {});
  const std::vector<PathPoint> lattice = straight(1.0, 8.0);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(smoother.smooth(lattice, {nan, 0.7, 0.0}, {8.0, 0.7, 0.0}).status, SmoothStatus::kNotFinite);
  EXPECT_EQ(smoother.smooth(lattice, {1.0, 0.7, 0.0}, {8.0, 0.7, 0.0}, nan).status, SmoothStatus::kNotFinite);
  std::vector<PathPoint> broken = lattice;
  broken[3].pose.y_m = std::numeric_limits<double>::infinity();
  EXPECT_EQ(smoother.smooth(broken, {1.0, 0.7, 0.0}, {8.0, 0.7, 0.0}).status, SmoothStatus::kNotFinite);
  const SmoothedPath none = smoother.smooth(std::span(lattice).first(1), {1.0, 0.7, 0.0}, {8.0, 0.7, 0.0});
  EXPECT_EQ(none.status, SmoothStatus::kNoPath);
  EXPECT_TRUE(none.points.empty());
  EXPECT_THROW(PathSmoother(grid, unloaded_footprint(), {}, {}, {.node_spacing_m = 0.0}), std::invalid_argument);
  EXPECT_THROW(PathSmoother(grid, unloaded_footprint(), {.wheelbase_m = -1.0}, {}), std::invalid_argument);
  EXPECT_THROW(PathSmoother(grid, Footprint{.name = "none", .parts = {}}, {}, {}), std::invalid_argument);
}

TEST(PathSmoother, ACuspKeepsItsTwoDirections) {
  // Forwards 4 m, then backwards 3 m along the same line: the smoothed path keeps the reversal.
  const CollisionGrid grid = corridor(12.0);
  PathSmoother smoother(grid, unloaded_footprint(), {}, {});
  std::vector<PathPoint> lattice = straight(1.0, 5.0);
  for (double x = 4.95; x >= 2.0 - 1e-9; x -= 0.05) lattice.push_back({.pose = {x, 0.7, 0.0}, .steering_rad = 0.0, .reverse = true});
  const SmoothedPath path = smoother.smooth(lattice, {1.0, 0.7, 0.0}, {2.0, 0.72, 0.0});
  ASSERT_EQ(path.status, SmoothStatus::kSmoothed) << path.solver_message;
  int reversals = 0;
  for (std::size_t k = 1; k < path.points.size(); ++k) reversals += path.points[k].reverse != path.points[k - 1].reverse ? 1 : 0;
  EXPECT_EQ(reversals, 1);
  EXPECT_LE(path.end_position_error_m, 1e-4);
  EXPECT_LE(worst_motion_error(path.points, interfaces::TricycleGeometry{}.wheelbase_m), 2e-3);
}

}  // namespace
}  // namespace apple::nav
