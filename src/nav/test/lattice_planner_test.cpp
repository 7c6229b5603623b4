#include "apple/nav/lattice_planner.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <memory>
#include <limits>
#include <queue>
#include <random>
#include <vector>

#include "planning_fixtures.hpp"

namespace apple::nav {
namespace {

/// A hall of `width_m` x `height_m` at 0.1 m, its border blocked, with axis-aligned boxes
/// (x_min, y_min, x_max, y_max in m) blocked.
struct Box {
  double x0, y0, x1, y1;
};
CollisionGrid hall(double width_m, double height_m, const std::vector<Box>& boxes = {}) {
  CollisionGrid grid{.cell_m = 0.1, .origin_m = Eigen::Vector2d::Zero(), .width = static_cast<int>(std::lround(width_m / 0.1)),
                     .height = static_cast<int>(std::lround(height_m / 0.1)), .blocked = {}};
  grid.blocked.assign(static_cast<std::size_t>(grid.width) * static_cast<std::size_t>(grid.height), 0);
  auto block = [&](int x, int y) { grid.blocked[static_cast<std::size_t>(x) + static_cast<std::size_t>(grid.width) * static_cast<std::size_t>(y)] = 1; };
  for (int x = 0; x < grid.width; ++x) {
    block(x, 0);
    block(x, grid.height - 1);
  }
  for (int y = 0; y < grid.height; ++y) {
    block(0, y);
    block(grid.width - 1, y);
  }
  for (const Box& b : boxes) {
    for (int y = static_cast<int>(std::floor(b.y0 / 0.1)); y < static_cast<int>(std::ceil(b.y1 / 0.1)); ++y) {
      for (int x = static_cast<int>(std::floor(b.x0 / 0.1)); x < static_cast<int>(std::ceil(b.x1 / 0.1)); ++x) {
        if (x >= 0 && y >= 0 && x < grid.width && y < grid.height) block(x, y);
      }
    }
  }
  return grid;
}

/// The reference: plain Dijkstra over the same lattice, checking every swept cell of every
/// primitive against the grid. Returns the optimal cost, or +inf.
double dijkstra_cost(const PrimitiveSet& set, const CollisionGrid& grid, const LatticeState& start, const LatticeState& goal, int footprint) {
  const int k = set.config.collision_cells_per_lattice_cell;
  const int w = grid.width / k + 1;
  const int h = grid.height / k + 1;
  const int headings = set.config.headings;
  std::vector<double> cost(static_cast<std::size_t>(w * h * headings), std::numeric_limits<double>::infinity());
  auto index = [&](int x, int y, int hd) { return static_cast<std::size_t>((y * w + x) * headings + hd); };
  using Entry = std::pair<double, LatticeState>;
  auto greater = [](const Entry& a, const Entry& b) { return a.first > b.first; };
  std::priority_queue<Entry, std::vector<Entry>, decltype(greater)> open(greater);
  cost[index(start.x, start.y, start.heading)] = 0.0;
  open.push({0.0, start});
  while (!open.empty()) {
    const auto [c, s] = open.top();
    open.pop();
    if (c > cost[index(s.x, s.y, s.heading)]) continue;
    if (s == goal) return c;
    for (int p = set.heading_begin[s.heading]; p < set.heading_begin[s.heading + 1]; ++p) {
      const MotionPrimitive& m = set.primitives[static_cast<std::size_t>(p)];
      const LatticeState n{.x = s.x + m.dx, .y = s.y + m.dy, .heading = m.end_heading};
      if (n.x < 0 || n.y < 0 || n.x >= w || n.y >= h) continue;
      bool free = true;
      for (const CellRun& run : m.swept[static_cast<std::size_t>(footprint)]) {
        for (int x = run.dx_begin; x < run.dx_end && free; ++x) free = !grid.is_blocked(s.x * k + x, s.y * k + run.dy);
      }
      if (!free || c + m.cost >= cost[index(n.x, n.y, n.heading)]) continue;
      cost[index(n.x, n.y, n.heading)] = c + m.cost;
      open.push({c + m.cost, n});
    }
  }
  return std::numeric_limits<double>::infinity();
}

/// Points of the footprint every 5 cm at each pose of the path lie in free cells: a check of the
/// path itself, independent of the swept cells.
void expect_collision_free(const PlannedPath& path, const PrimitiveSet& set, const CollisionGrid& grid, int footprint) {
  for (const PathPoint& point : path_points(path, set, grid)) {
    const double c = std::cos(point.pose.theta_rad);
    const double s = std::sin(point.pose.theta_rad);
    for (const Rectangle& r : set.footprints[static_cast<std::size_t>(footprint)].parts) {
      for (double bx = r.x_min_m; bx <= r.x_max_m + 1e-9; bx += 0.05) {
        for (double by = r.y_min_m; by <= r.y_max_m + 1e-9; by += 0.05) {
          const double x = point.pose.x_m + c * bx - s * by - grid.origin_m.x();
          const double y = point.pose.y_m + s * bx + c * by - grid.origin_m.y();
          ASSERT_FALSE(grid.is_blocked(static_cast<int>(std::floor(x / grid.cell_m)), static_cast<int>(std::floor(y / grid.cell_m))))
              << "footprint point (" << x << ", " << y << ") m at path pose (" << point.pose.x_m << ", " << point.pose.y_m << ")";
        }
      }
    }
  }
}

void expect_chained(const PlannedPath& path, const PrimitiveSet& set) {
  ASSERT_EQ(path.states.size(), path.primitives.size() + 1);
  EXPECT_EQ(path.states.front(), path.start);
  EXPECT_EQ(path.states.back(), path.goal);
  double cost = 0.0;
  for (std::size_t j = 0; j < path.primitives.size(); ++j) {
    const MotionPrimitive& m = set.primitives[static_cast<std::size_t>(path.primitives[j])];
    EXPECT_EQ(m.start_heading, path.states[j].heading);
    EXPECT_EQ(path.states[j + 1], (LatticeState{.x = path.states[j].x + m.dx, .y = path.states[j].y + m.dy, .heading = m.end_heading}));
    cost += m.cost;
  }
  EXPECT_NEAR(cost, path.cost, 1e-9);
}

/// A random free lattice state of `planner`'s grid.
LatticeState random_free_state(const LatticePlanner& planner, const CollisionGrid& grid, std::mt19937& rng) {
  std::uniform_int_distribution<int> x(0, grid.width / 2);
  std::uniform_int_distribution<int> y(0, grid.height / 2);
  std::uniform_int_distribution<int> heading(0, 15);
  while (true) {
    const LatticeState s{.x = x(rng), .y = y(rng), .heading = heading(rng)};
    if (!planner.is_blocked(s)) return s;
  }
}

constexpr PlannerConfig kOptimal{.time_budget_s = 60.0, .initial_epsilon = 1.0};

TEST(LatticePlanner, AtEpsilonOneItsCostIsDijkstrasOptimum) {
  // An empty hall and one with seeded random boxes; seeded random queries in each.
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> x(1.0, 13.0);
  std::uniform_real_distribution<double> y(1.0, 7.0);
  std::vector<Box> boxes;
  for (int i = 0; i < 6; ++i) {
    const double bx = x(rng);
    const double by = y(rng);
    boxes.push_back({bx, by, bx + 1.2, by + 0.8});
  }
  for (const CollisionGrid& grid : {hall(14.0, 8.0), hall(14.0, 8.0, boxes)}) {
    LatticePlanner planner(primitive_set(), grid, kOptimal, costs());
    for (int query = 0; query < 6; ++query) {
      const LatticeState a = random_free_state(planner, grid, rng);
      const LatticeState b = random_free_state(planner, grid, rng);
      const PlannedPath path = planner.plan(planner.pose_of(a), planner.pose_of(b));
      const double optimum = dijkstra_cost(primitive_set(), grid, a, b, 0);
      if (!std::isfinite(optimum)) {
        EXPECT_EQ(path.status, PlanStatus::kUnreachable) << "query " << query;
        continue;
      }
      ASSERT_EQ(path.status, PlanStatus::kFound) << "query " << query << ": " << to_string(path.status);
      EXPECT_NEAR(path.cost, optimum, 1e-9) << "query " << query;
      EXPECT_DOUBLE_EQ(path.epsilon, 1.0);
      expect_chained(path, primitive_set());
      expect_collision_free(path, primitive_set(), grid, 0);
    }
  }
}

TEST(LatticePlanner, AnInflatedRoundIsWithinItsEpsilonOfTheOptimum) {
  const CollisionGrid grid = hall(20.0, 10.0, {{6.0, 0.0, 7.0, 6.5}, {12.0, 3.5, 13.0, 10.0}});
  const Pose2 start{.x_m = 2.0, .y_m = 2.0, .theta_rad = 0.0};
  const Pose2 goal{.x_m = 17.0, .y_m = 6.5, .theta_rad = 1.5707963267948966};
  // Bounded by expansions, not by the clock (a budget no run reaches).
  LatticePlanner greedy(primitive_set(), grid, {.time_budget_s = 600.0, .initial_epsilon = 3.0, .max_expansions = 400}, costs());
  const PlannedPath first = greedy.plan(start, goal);
  LatticePlanner optimal(primitive_set(), grid, kOptimal, costs());
  const PlannedPath best = optimal.plan(start, goal);
  ASSERT_EQ(best.status, PlanStatus::kFound);
  ASSERT_EQ(first.status, PlanStatus::kFound) << to_string(first.status);
  EXPECT_GE(first.epsilon, 1.0);
  EXPECT_LE(first.cost, first.epsilon * best.cost + 1e-9);
  EXPECT_GE(first.cost, best.cost - 1e-9);
  expect_chained(first, primitive_set());
  expect_collision_free(first, primitive_set(), grid, 0);
  // With the time to finish every round, ARA* ends optimal.
  LatticePlanner patient(primitive_set(), grid, {.time_budget_s = 60.0});
  const PlannedPath last = patient.plan(start, goal);
  EXPECT_NEAR(last.cost, best.cost, 1e-9);
  EXPECT_DOUBLE_EQ(last.epsilon, 1.0);
}

TEST(LatticePlanner, TheLoadedFootprintNeedsTheWiderGap) {
  // A gap of 1.2 m between two walls: the unloaded truck (0.6 m wide) passes, the loaded one
  // (1.0 m) does not, so it must go round.
  const CollisionGrid grid = hall(16.0, 10.0, {{7.5, 0.0, 8.5, 4.4}, {7.5, 5.6, 8.5, 8.0}});
  const Pose2 start{.x_m = 3.0, .y_m = 5.0, .theta_rad = 0.0};
  const Pose2 goal{.x_m = 13.0, .y_m = 5.0, .theta_rad = 0.0};
  LatticePlanner unloaded(primitive_set(), grid, kOptimal, costs());
  PlannerConfig loaded_config = kOptimal;
  loaded_config.footprint = 1;
  LatticePlanner loaded(primitive_set(), grid, loaded_config, costs());
  const PlannedPath a = unloaded.plan(start, goal);
  const PlannedPath b = loaded.plan(start, goal);
  ASSERT_EQ(a.status, PlanStatus::kFound);
  ASSERT_EQ(b.status, PlanStatus::kFound);
  EXPECT_NEAR(a.length_m, 10.0, 0.5);
  EXPECT_GT(b.length_m, a.length_m + 3.0);
  expect_collision_free(b, primitive_set(), grid, 1);
}

TEST(LatticePlanner, BacksOutOfADeadEnd) {
  // The truck stands in a dead-end bay 1.4 m wide, facing its closed end; the goal is outside.
  const CollisionGrid grid = hall(16.0, 10.0, {{6.0, 0.0, 16.0, 4.3}, {6.0, 5.7, 16.0, 10.0}});
  LatticePlanner planner(primitive_set(), grid, kOptimal, costs());
  const PlannedPath path = planner.plan({.x_m = 10.0, .y_m = 5.0, .theta_rad = 0.0}, {.x_m = 3.0, .y_m = 5.0, .theta_rad = 3.14159});
  ASSERT_EQ(path.status, PlanStatus::kFound);
  EXPECT_TRUE(primitive_set().primitives[static_cast<std::size_t>(path.primitives.front())].reverse);
  expect_collision_free(path, primitive_set(), grid, 0);
}

TEST(LatticePlanner, ReplansAroundWhatBlocksItsPath) {
  CollisionGrid grid = hall(20.0, 10.0);
  LatticePlanner planner(primitive_set(), grid, kOptimal, costs());
  const Pose2 start{.x_m = 2.0, .y_m = 5.0, .theta_rad = 0.0};
  const Pose2 goal{.x_m = 16.0, .y_m = 5.0, .theta_rad = 0.0};
  const PlannedPath first = planner.plan(start, goal);
  ASSERT_EQ(first.status, PlanStatus::kFound);
  // A pallet appears on the straight path.
  for (int y = 40; y < 60; ++y) {
    for (int x = 95; x < 105; ++x) grid.blocked[static_cast<std::size_t>(x + grid.width * y)] = 1;
  }
  planner.grid_changed();
  const PlannedPath second = planner.plan(start, goal);
  ASSERT_EQ(second.status, PlanStatus::kFound);
  EXPECT_GT(second.cost, first.cost);
  expect_collision_free(second, primitive_set(), grid, 0);
}

TEST(LatticePlanner, ImpossibleQueriesGetTheirStatusInBoundedTime) {
  // The goal's room is walled in.
  const CollisionGrid grid = hall(16.0, 10.0, {{10.0, 0.0, 10.4, 10.0}, {1.0, 1.0, 2.0, 2.0}});
  LatticePlanner planner(primitive_set(), grid, {.time_budget_s = 60.0});
  const Pose2 start{.x_m = 4.0, .y_m = 5.0, .theta_rad = 0.0};
  EXPECT_EQ(planner.plan(start, {.x_m = 13.0, .y_m = 5.0, .theta_rad = 0.0}).status, PlanStatus::kUnreachable);
  EXPECT_EQ(planner.plan(start, {.x_m = 1.5, .y_m = 1.5, .theta_rad = 0.0}).status, PlanStatus::kGoalBlocked);
  EXPECT_EQ(planner.plan({.x_m = 10.2, .y_m = 5.0, .theta_rad = 0.0}, start).status, PlanStatus::kStartBlocked);
  EXPECT_EQ(planner.plan(start, {.x_m = 40.0, .y_m = 5.0, .theta_rad = 0.0}).status, PlanStatus::kOutOfGrid);
  EXPECT_EQ(planner.plan(start, {.x_m = 1e300, .y_m = -1e300, .theta_rad = 0.0}).status, PlanStatus::kOutOfGrid);
  EXPECT_EQ(planner.plan({.x_m = std::nan(""), .y_m = 5.0, .theta_rad = 0.0}, start).status, PlanStatus::kNotFinite);
  EXPECT_EQ(planner.plan(start, {.x_m = 6.0, .y_m = 5.0, .theta_rad = INFINITY}).status, PlanStatus::kNotFinite);
  // A budget of a few expansions ends the search without a path.
  LatticePlanner hasty(primitive_set(), grid, {.max_expansions = 3}, costs());
  EXPECT_EQ(hasty.plan(start, {.x_m = 8.0, .y_m = 8.0, .theta_rad = 0.0}).status, PlanStatus::kBudgetSpent);
}

TEST(FreeSpaceCosts, AreALowerBoundOnTheOptimumForEveryGoalHeadingAndAtTheWindowsEdge) {
  // Against plain Dijkstra in an open hall (walls only raise its optimum), with a 2 m window so
  // that many states lie at its edge, where the cheapest chain may leave the window; goals of
  // several headings, so that the lookup through the symmetries is checked too.
  ASSERT_TRUE(costs()->symmetric());
  const FreeSpaceCosts narrow(primitive_set(), 2.0);
  const CollisionGrid grid = hall(16.0, 16.0);
  std::mt19937 rng(8);
  std::uniform_int_distribution<int> offset(-11, 11);
  std::uniform_int_distribution<int> heading(0, 15);
  int in_window = 0;
  for (int goal_heading = 0; goal_heading < 8; ++goal_heading) {
    const LatticeState goal{.x = 40, .y = 40, .heading = goal_heading};
    const FreeSpaceCosts::ToGoal to_goal = narrow.to_goal(goal_heading);
    for (int trial = 0; trial < 3; ++trial) {
      const LatticeState s{.x = goal.x + offset(rng), .y = goal.y + offset(rng), .heading = heading(rng)};
      const double bound = to_goal.cost(s.x - goal.x, s.y - goal.y, s.heading);
      if (bound == 0.0) continue;  // outside the window (or the goal itself): nothing to check
      const double optimum = dijkstra_cost(primitive_set(), grid, s, goal, 0);
      EXPECT_LE(bound, optimum + 1e-9) << "goal heading " << goal_heading << ", state (" << s.x - goal.x << ", " << s.y - goal.y
                                       << ", " << s.heading << ")";
      ++in_window;
    }
  }
  EXPECT_GT(in_window, 8);
  // Near the goal, where the best chain stays inside the default 10 m window, the table is the optimum.
  const LatticeState goal{.x = 40, .y = 40, .heading = 5};
  const LatticeState near{.x = 43, .y = 38, .heading = 13};
  EXPECT_NEAR(costs()->to_goal(5).cost(3, -2, 13), dijkstra_cost(primitive_set(), grid, near, goal, 0), 1e-9);
  EXPECT_THROW(FreeSpaceCosts(primitive_set(), -1.0), std::invalid_argument);
}

TEST(LatticePlanner, RefusesAGridOfAnotherCellSize) {
  CollisionGrid grid = hall(4.0, 4.0);
  grid.cell_m = 0.2;
  EXPECT_THROW(LatticePlanner(primitive_set(), grid), std::invalid_argument);
  EXPECT_THROW(LatticePlanner(primitive_set(), hall(4.0, 4.0), {.footprint = 2}), std::invalid_argument);
  // Costs of another set (an equal copy is another set: the costs hold the one they were built for).
  const PrimitiveSet copy = primitive_set();
  EXPECT_THROW(LatticePlanner(copy, hall(4.0, 4.0), {}, costs()), std::invalid_argument);
}

}  // namespace
}  // namespace apple::nav
