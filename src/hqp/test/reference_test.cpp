// The oracle and the plain cascade on problems with known answers, and against each other.

#include <gtest/gtest.h>

#include "apple/hqp/reference.hpp"

namespace apple::hqp {
namespace {

TEST(Reference, LeastNormSolutionOfOneEquality) {
  // x0 + x1 = 2: least norm (1, 1).
  Stack stack;
  stack.n = 2;
  Level level;
  level.add_row(Eigen::RowVector2d(1.0, 1.0), 2.0, 2.0);
  stack.levels = {level};
  for (const auto& result : {solve_reference(stack), solve_plain_cascade(stack)}) {
    EXPECT_NEAR(result.x[0], 1.0, 1e-8);
    EXPECT_NEAR(result.x[1], 1.0, 1e-8);
    EXPECT_NEAR(result.violation[0], 0.0, 1e-8);
  }
}

TEST(Reference, FrozenSlackOfAnInfeasibleInequality) {
  // Level 0: x0 >= 2 and x0 <= 1 (violations split 0.5 / 0.5); level 1: x0 = 5 must not move it.
  Stack stack;
  stack.n = 2;
  Level top;
  top.add_bound(0, 2.0, kInf);
  top.add_bound(0, -kInf, 1.0);
  Level bottom;
  bottom.add_row(Eigen::RowVector2d(1.0, 1.0), 5.0, 5.0);
  stack.levels = {top, bottom};
  for (const auto& result : {solve_reference(stack), solve_plain_cascade(stack)}) {
    EXPECT_NEAR(result.x[0], 1.5, 1e-8);
    EXPECT_NEAR(result.x[1], 3.5, 1e-8);
    EXPECT_NEAR(result.violation[0], std::sqrt(0.5), 1e-8);
    EXPECT_NEAR(result.violation[1], 0.0, 1e-8);
  }
}

TEST(Reference, RegularisesTowardsXRef) {
  Stack stack;
  stack.n = 3;
  Level level;
  level.add_row(Eigen::RowVector3d(0.0, 0.0, 1.0), 1.0, 1.0);
  stack.levels = {level};
  stack.x_ref = Eigen::Vector3d(4.0, -2.0, 0.0);
  const ReferenceResult result = solve_reference(stack);
  EXPECT_NEAR((result.x - Eigen::Vector3d(4.0, -2.0, 1.0)).norm(), 0.0, 1e-8);
}

}  // namespace
}  // namespace apple::hqp
