// The OMPL baseline of `apple bench plan` solves what it should, refuses what it cannot, and
// catches what OMPL throws.

#include "plan_ompl_baseline.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace apple::bench {
namespace {

nav::CollisionGrid open_hall() {
  return {.cell_m = 0.1, .origin_m = {0.0, 0.0}, .width = 200, .height = 100, .blocked = std::vector<std::uint8_t>(20000, 0)};
}

TEST(PlanOmplBaseline, EveryPlannerFindsAPathInAnOpenHallNoShorterThanTheStraightLine) {
  seed_ompl(3);
  const nav::CollisionGrid grid = open_hall();
  for (const OmplPlanner planner : {OmplPlanner::kBitStar, OmplPlanner::kInformedRrtStar, OmplPlanner::kRrtStar}) {
    const OmplResult r = plan_with_ompl(grid, nav::unloaded_footprint(),
                                        {.start = {3.0, 5.0, 0.0}, .goal = {15.0, 5.0, 0.0}, .budget_s = 0.3, .turning_radius_m = 1.0}, planner);
    ASSERT_TRUE(r.solved) << to_string(planner);
    EXPECT_GE(r.length_m, 12.0 - 1e-6) << to_string(planner);
    EXPECT_LT(r.length_m, 14.0) << to_string(planner);
    EXPECT_TRUE(std::isfinite(r.first_solution_s)) << to_string(planner);
  }
}

TEST(PlanOmplBaseline, AWalledOffGoalOrABlockedStartIsNotSolved) {
  seed_ompl(3);
  nav::CollisionGrid grid = open_hall();
  for (int y = 0; y < 100; ++y) {
    for (int x = 100; x < 104; ++x) grid.blocked[static_cast<std::size_t>(x + 200 * y)] = 1;
  }
  const OmplResult walled = plan_with_ompl(grid, nav::unloaded_footprint(),
                                           {.start = {3.0, 5.0, 0.0}, .goal = {15.0, 5.0, 0.0}, .budget_s = 0.2, .turning_radius_m = 1.0},
                                           OmplPlanner::kRrtStar);
  EXPECT_FALSE(walled.solved);
  EXPECT_FALSE(std::isfinite(walled.length_m));
  // The start inside the wall: OMPL refuses it (by status or by exception), reported as not solved.
  const OmplResult blocked = plan_with_ompl(grid, nav::unloaded_footprint(),
                                            {.start = {9.5, 5.0, 0.0}, .goal = {15.0, 5.0, 0.0}, .budget_s = 0.2, .turning_radius_m = 1.0},
                                            OmplPlanner::kBitStar);
  EXPECT_FALSE(blocked.solved);
}

}  // namespace
}  // namespace apple::bench
