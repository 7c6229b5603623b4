// DrivePlanner's blocks: what is blocked goes into the grid grown by the clearance, and taking one
// block out leaves the others (also where they overlap) and the hall as they were.

#include "apple/skills/drive_planner.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "apple/nav/footprint.hpp"
#include "apple/nav/lattice.hpp"

namespace apple::skills {
namespace {

constexpr double kClearance_m = 0.1;

// An open 10 x 10 m floor with a wall along its south edge.
DrivePlanner open_floor() {
  nav::PrimitiveSet set = nav::generate_primitives({}, {}, {}, {nav::unloaded_footprint()});
  const double cell = set.collision_cell_m();
  const int n = static_cast<int>(std::lround(10.0 / cell));
  nav::CollisionGrid grid{.cell_m = cell, .origin_m = {0.0, 0.0}, .width = n, .height = n, .blocked = {}};
  grid.blocked.assign(static_cast<std::size_t>(n * n), 0);
  for (int x = 0; x < n; ++x) grid.blocked[static_cast<std::size_t>(x)] = 1;
  return DrivePlanner(std::move(set), std::move(grid), nav::unloaded_footprint(), {}, {}, {.clearance_m = kClearance_m});
}

bool blocked_at(const DrivePlanner& planner, double x_m, double y_m) {
  const nav::CollisionGrid& grid = planner.grid();
  return grid.is_blocked(static_cast<int>(std::floor((x_m - grid.origin_m.x()) / grid.cell_m)),
                         static_cast<int>(std::floor((y_m - grid.origin_m.y()) / grid.cell_m)));
}

TEST(DrivePlanner, BlocksAreGrownByTheClearanceAndTakenOutOneByOne) {
  DrivePlanner planner = open_floor();
  const DrivePlanner::BlockId a = planner.block({4.0, 5.0, 0.0}, {0.5, 0.5});
  const DrivePlanner::BlockId b = planner.block({4.8, 5.0, 0.0}, {0.5, 0.5});
  EXPECT_TRUE(blocked_at(planner, 3.45, 5.0)) << "a, within its clearance";
  EXPECT_FALSE(blocked_at(planner, 3.3, 5.0)) << "beyond a's clearance";
  EXPECT_TRUE(blocked_at(planner, 4.4, 5.0)) << "where a and b overlap";
  EXPECT_TRUE(blocked_at(planner, 5.35, 5.0)) << "b";

  planner.unblock(a);
  EXPECT_FALSE(blocked_at(planner, 3.45, 5.0)) << "a is gone";
  EXPECT_TRUE(blocked_at(planner, 4.4, 5.0)) << "b still covers the overlap";
  EXPECT_TRUE(blocked_at(planner, 5.35, 5.0));
  EXPECT_TRUE(blocked_at(planner, 5.0, 0.05)) << "the hall's wall stays";
  planner.unblock(a);  // unknown now: nothing happens
  EXPECT_TRUE(blocked_at(planner, 5.35, 5.0));

  planner.reset_grid();
  EXPECT_FALSE(blocked_at(planner, 5.35, 5.0));
  EXPECT_TRUE(blocked_at(planner, 5.0, 0.05));
  planner.unblock(b);  // removed by the reset: nothing happens
  EXPECT_TRUE(planner.free({7.0, 5.0, 0.0}));
}

TEST(DrivePlanner, PlansRoundABlockAndThroughWhereItWasOnceTakenOut) {
  DrivePlanner planner = open_floor();
  const Pose2 from{2.0, 5.0, 0.0}, goal{8.0, 5.0, 0.0};
  const PlannedDrive straight = planner.plan(from, goal, 0.0);
  ASSERT_EQ(straight.plan, nav::PlanStatus::kFound);
  const DrivePlanner::BlockId wall = planner.block({5.0, 6.0, 0.0}, {0.2, 3.0});
  const PlannedDrive round = planner.plan(from, goal, 0.0);
  ASSERT_EQ(round.plan, nav::PlanStatus::kFound);
  EXPECT_GT(round.length_m, straight.length_m + 1.0) << "round the block's south end";
  for (const nav::PathPoint& p : round.points) EXPECT_TRUE(planner.free(p.pose));
  planner.unblock(wall);
  const PlannedDrive again = planner.plan(from, goal, 0.0);
  ASSERT_EQ(again.plan, nav::PlanStatus::kFound);
  EXPECT_NEAR(again.length_m, straight.length_m, 0.05);
}

}  // namespace
}  // namespace apple::skills
