// hqp::solve and the scale of its rows: the answer must not depend on how a constraint is written
// (a x = b or 10^k a x = 10^k b) wherever the problem itself does not, and a row whose numbers
// double cannot hold is reported, never "solved".

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "apple/hqp/solver.hpp"
#include "apple/testing/random_stacks.hpp"

namespace apple::hqp {
namespace {

Eigen::RowVectorXd row(std::initializer_list<double> values) {
  Eigen::RowVectorXd a(static_cast<Eigen::Index>(values.size()));
  Eigen::Index j = 0;
  for (const double v : values) a[j++] = v;
  return a;
}

/// Solves `stack` cold in a workspace of its own size; fails the test unless it is solved.
HqpResult solve_cold(const Stack& stack) {
  const apple::testing::StackShape shape = apple::testing::shape_of(stack);
  HqpWorkspace workspace(std::max(shape.n, 1), std::max(shape.rows_per_level, 1), std::max(shape.levels, 1));
  const HqpResult& result = solve(stack, workspace, {.warm_start = false});
  EXPECT_EQ(result.status, HqpStatus::kSolved) << to_string(result.bad.reason);
  return result;
}

/// Multiplies general row i of `level` and its bounds by `factor`.
void scale_row(Level& level, int i, double factor) {
  level.A.row(i) *= factor;
  level.lb[i] *= factor;
  level.ub[i] *= factor;
}

void expect_same_x(const HqpResult& a, const HqpResult& b, double tolerance, const std::string& what) {
  ASSERT_EQ(a.x.size(), b.x.size());
  for (std::size_t j = 0; j < a.x.size(); ++j) {
    EXPECT_NEAR(a.x[j], b.x[j], tolerance * (1.0 + std::abs(b.x[j]))) << what << ", x[" << j << "]";
  }
}

TEST(HqpScaling, RowsAtTheEdgesOfDoubleAreSolvedLikeUnitRows) {
  for (const double scale : {1e308, 1e-200, 1e-308, 4.9e-324 * 1e10}) {
    Stack stack;
    stack.n = 2;
    stack.levels.resize(1);
    stack.levels[0].add_row(row({scale, scale}), scale, scale);
    const HqpResult result = solve_cold(stack);
    EXPECT_NEAR(result.x[0], 0.5, 1e-12) << scale;
    EXPECT_NEAR(result.x[1], 0.5, 1e-12) << scale;
    EXPECT_LE(result.violation[0], 1e-12 * scale) << scale;
  }
}

TEST(HqpScaling, BoundsThatNeedAnUnrepresentableXAreReported) {
  struct Case {
    Eigen::RowVectorXd a;
    double lb, ub;
  };
  // a x = 1e200 with a = 1e-200 needs x = 1e400; a x >= 1e100 with a = 1e-300 needs x >= 1e400.
  for (const Case& c : {Case{row({1e-200, 0.0}), 1e200, 1e200}, Case{row({1e-300, 0.0}), 1e100, kInf},
                        Case{row({0.0, -1e-300}), -kInf, -1e100}}) {
    Stack stack;
    stack.n = 2;
    stack.levels.resize(2);
    stack.levels[0].add_bound(0, -1.0, 1.0);
    stack.levels[1].add_row(c.a, c.lb, c.ub);
    HqpWorkspace workspace(2, 2, 2);
    const HqpResult& result = solve(stack, workspace);
    EXPECT_EQ(result.status, HqpStatus::kBadInput);
    EXPECT_EQ(result.bad.reason, BadInputReason::kNotRepresentable);
    EXPECT_EQ(result.bad.level, 1);
    EXPECT_EQ(result.bad.row, 0);
    EXPECT_EQ(validate(stack).reason, BadInputReason::kNotRepresentable);
  }
}

TEST(HqpScaling, ABoundNoRepresentableXCanViolateIsNoBound) {
  Stack stack;
  stack.n = 1;
  stack.levels.resize(1);
  stack.levels[0].add_row(row({1e-300}), -kInf, 1e100);  // x <= 1e400: always met
  stack.x_ref = Eigen::VectorXd::Constant(1, 5.0);
  const HqpResult result = solve_cold(stack);
  EXPECT_DOUBLE_EQ(result.x[0], 5.0);
  EXPECT_EQ(result.violation[0], 0.0);
}

// In a feasible stack a row's scale is no weight at all: every 10^k gives the same x.
TEST(HqpScaling, AnyRowOfAFeasibleStackScaledBy10ToTheKGivesTheSameX) {
  std::mt19937 rng(2024);
  for (int trial = 0; trial < 40; ++trial) {
    const auto seed = 2024U + static_cast<std::uint32_t>(trial);
    const Stack stack = apple::testing::make_random_stack(apple::testing::StackFamily::kFeasible, 7, seed);
    const HqpResult unscaled = solve_cold(stack);
    const int level = std::uniform_int_distribution<int>(0, static_cast<int>(stack.levels.size()) - 1)(rng);
    const int i = std::uniform_int_distribution<int>(0, stack.levels[level].general_rows() - 1)(rng);
    for (int k = -150; k <= 150; k += 15) {
      Stack scaled = stack;
      scale_row(scaled.levels[level], i, std::pow(10.0, k));
      const HqpResult result = solve_cold(scaled);
      expect_same_x(result, unscaled, 1e-9, "trial " + std::to_string(trial) + ", level " +
                                              std::to_string(level) + " row " + std::to_string(i) + " x 1e" + std::to_string(k));
      // Rounding errors of a row scaled by 10^k are 10^k times larger in its own units.
      const double scale = std::max(1.0, std::pow(10.0, k));
      for (std::size_t p = 0; p < result.violation.size(); ++p) EXPECT_LE(result.violation[p], 1e-9 * scale);
    }
  }
}

// In an infeasible level the scale is the row's weight; scaling the whole level by 10^k keeps
// the weights' ratios, so x stays, and the level's violation scales by 10^k.
TEST(HqpScaling, AnInfeasibleLevelScaledBy10ToTheKGivesTheSameXAndScaledViolation) {
  std::mt19937 rng(77);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    Stack stack;
    stack.n = 3;
    stack.levels.resize(2);
    for (int j = 0; j < 3; ++j) stack.levels[0].add_bound(j, -0.5, 0.5);
    for (int i = 0; i < 5; ++i) {  // 5 equalities in 3 unknowns, targets out of reach
      const double target = 3.0 * unit(rng);
      stack.levels[1].add_row(row({unit(rng), unit(rng), unit(rng)}), target, target);
    }
    const HqpResult unscaled = solve_cold(stack);
    ASSERT_GT(unscaled.violation[1], 1e-3);
    for (int k = -150; k <= 150; k += 30) {
      Stack scaled = stack;
      const double factor = std::pow(10.0, k);
      for (int i = 0; i < 5; ++i) scale_row(scaled.levels[1], i, factor);
      const HqpResult result = solve_cold(scaled);
      expect_same_x(result, unscaled, 1e-9, "trial " + std::to_string(trial) + ", 1e" + std::to_string(k));
      EXPECT_NEAR(result.violation[1] / factor, unscaled.violation[1], 1e-9 * unscaled.violation[1]);
    }
  }
}

// Rows of one level whose scales differ by more than 2^20 are solved largest first: the weighted
// optimum tends to that as the ratio grows, and x moves continuously across the split.
TEST(HqpScaling, RowsOfVeryDifferentScaleInOneLevelTendToTheirPriorityOrder) {
  // Two conflicting equalities on x0 (x0 = 1 and x0 = -1), and x1 free.
  auto stack_with_ratio = [](double ratio) {
    Stack stack;
    stack.n = 2;
    stack.levels.resize(1);
    stack.levels[0].add_row(row({ratio, 0.0}), ratio, ratio);
    stack.levels[0].add_row(row({1.0, 0.0}), -1.0, -1.0);
    return stack;
  };
  // The weighted optimum is x0 = (r^2 - 1) / (r^2 + 1).
  for (const double ratio : {1.0, 10.0, 1e3, std::ldexp(1.0, 19), std::ldexp(1.0, 21), 1e10, 1e100}) {
    const HqpResult result = solve_cold(stack_with_ratio(ratio));
    const double r2 = ratio * ratio;
    const double expected = std::isfinite(r2) ? (r2 - 1.0) / (r2 + 1.0) : 1.0;
    EXPECT_NEAR(result.x[0], expected, 1e-12) << ratio;
    // The small row is violated by |x0 + 1| in its own units, the large one by r |x0 - 1|.
    EXPECT_NEAR(result.violation[0], std::hypot(std::abs(expected + 1.0), ratio * std::abs(expected - 1.0)), 1e-9) << ratio;
  }
}

}  // namespace
}  // namespace apple::hqp
