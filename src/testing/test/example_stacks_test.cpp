// The benchmark stacks have the documented shapes, are deterministic, and exercise inequalities.

#include <gtest/gtest.h>

#include "apple/testing/example_stacks.hpp"
#include "apple/hqp/solver.hpp"

namespace apple::hqp {
namespace {

TEST(ExampleStacks, ShapesAreAsDocumented) {
  const Stack a = apple::testing::make_stack_a();
  ASSERT_EQ(a.levels.size(), 4U);
  EXPECT_EQ(a.n, 7);
  EXPECT_EQ(a.levels[0].bound_rows(), 7);
  EXPECT_EQ(a.levels[1].rows(), 3);
  EXPECT_EQ(a.levels[2].rows(), 3);
  EXPECT_EQ(a.levels[3].rows(), 7);
  const Stack b = apple::testing::make_stack_b();
  EXPECT_EQ(b.levels[1].rows(), 5);
  const Stack g = apple::testing::make_grasp_like_stack();
  ASSERT_EQ(g.levels.size(), 3U);
  EXPECT_EQ(g.levels[0].rows(), 17);
  EXPECT_EQ(g.levels[1].rows(), 6);
  EXPECT_EQ(g.levels[2].rows(), 7);
  EXPECT_EQ(validate(a).reason, BadInputReason::kNone);
  EXPECT_EQ(validate(b).reason, BadInputReason::kNone);
  EXPECT_EQ(validate(g).reason, BadInputReason::kNone);
}

TEST(ExampleStacks, AreDeterministic) {
  EXPECT_TRUE(apple::testing::make_stack_b(3).levels[1].A.isApprox(apple::testing::make_stack_b(3).levels[1].A));
  EXPECT_FALSE(apple::testing::make_stack_b(3).levels[1].A.isApprox(apple::testing::make_stack_b(4).levels[1].A));
}

TEST(ExampleStacks, InequalitiesAreActiveAtTheSolution) {
  HqpWorkspace workspace(7, 20, 4);
  auto count_active = [](const HqpResult& result, int level) {
    int active = 0;
    for (RowState s : result.active_set(level)) active += s == RowState::kAtLower || s == RowState::kAtUpper ? 1 : 0;
    return active;
  };
  const HqpResult& b = solve(apple::testing::make_stack_b(), workspace);
  EXPECT_GE(count_active(b, 0) + count_active(b, 1), 1);
  const HqpResult& g = solve(apple::testing::make_grasp_like_stack(), workspace);
  EXPECT_GE(count_active(g, 0) + count_active(g, 1), 1);
}

}  // namespace
}  // namespace apple::hqp
