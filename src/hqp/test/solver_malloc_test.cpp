// solve() allocates nothing once its workspace is built: Eigen's runtime malloc check is armed
// (this target compiles the solver with EIGEN_RUNTIME_NO_MALLOC), and apple_test_support's replaced
// global operator new counts every other heap allocation.

#include <gtest/gtest.h>

#include "apple/testing/allocation_counter.hpp"
#include "apple/testing/example_stacks.hpp"
#include "apple/hqp/solver.hpp"

namespace apple::hqp {
namespace {

std::int64_t allocations_during(const auto& body) {
  const std::int64_t before = apple::testing::allocation_count();
  Eigen::internal::set_is_malloc_allowed(false);
  body();
  Eigen::internal::set_is_malloc_allowed(true);
  return apple::testing::allocation_count() - before;
}

TEST(HqpSolveAllocation, NoHeapAllocationAfterTheWorkspaceIsBuilt) {
  const Stack stacks[] = {apple::testing::make_stack_a(), apple::testing::make_stack_b(), apple::testing::make_grasp_like_stack(), apple::testing::make_stack_a(7)};
  // 7 variables run the fixed-length variant of the solver, 10 the run-time-length one.
  // Vectors of 8, 16 and 32 entries, and of run-time length (40).
  HqpWorkspace workspace_8(7, 30, 6);
  HqpWorkspace workspace_16(10, 30, 6);
  HqpWorkspace workspace_32(20, 30, 6);
  HqpWorkspace workspace_40(40, 30, 6);
  for (HqpWorkspace* ws : {&workspace_8, &workspace_16, &workspace_32, &workspace_40}) {
    for (const Stack& stack : stacks) {
      for (const bool warm : {false, true, true}) {
        int iterations = 0;
        HqpStatus status = HqpStatus::kBadInput;
        const std::int64_t count = allocations_during([&] {
          const HqpResult& result = solve(stack, *ws, {.warm_start = warm});
          status = result.status;
          iterations = result.iterations;
        });
        EXPECT_EQ(status, HqpStatus::kSolved);
        EXPECT_GT(iterations, 0);
        EXPECT_EQ(count, 0);
      }
    }
  }
  // Bad input is reported without allocating either.
  Stack bad = apple::testing::make_stack_b();
  bad.levels[1].lb[0] = std::nan("");
  const std::int64_t count = allocations_during([&] { EXPECT_EQ(solve(bad, workspace_16).status, HqpStatus::kBadInput); });
  EXPECT_EQ(count, 0);
}

TEST(HqpSolveAllocation, TheCheckIsArmed) {
  // Guards the test itself: an Eigen allocation while disallowed must be caught.
  EXPECT_DEATH(
      {
        Eigen::internal::set_is_malloc_allowed(false);
        Eigen::VectorXd v(100);
        v.setZero();
      },
      "");
}

}  // namespace
}  // namespace apple::hqp
