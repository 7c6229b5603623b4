// hqp::solve against the SVD oracle on seeded random stacks, plus its contract: priorities,
// warm start, bad input.

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

#include "apple/testing/example_stacks.hpp"
#include "apple/hqp/reference.hpp"
#include "apple/hqp/solver.hpp"

namespace apple::hqp {
namespace {

enum class Kind { feasible, infeasible, rank_deficient, redundant, equality_only };

const char* kind_name(Kind kind) {
  switch (kind) {
    case Kind::feasible: return "feasible";
    case Kind::infeasible: return "infeasible";
    case Kind::rank_deficient: return "rank_deficient";
    case Kind::redundant: return "redundant";
    case Kind::equality_only: return "equality_only";
  }
  return "?";
}

/// A random stack of `kind`: 1 to 6 levels, 1 to 8 variables, at most 60 rows, every row type.
Stack random_stack(std::uint32_t seed, Kind kind) {
  std::mt19937 rng(seed);
  auto uniform = [&rng](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
  auto integer = [&rng](int a, int b) { return std::uniform_int_distribution<int>(a, b)(rng); };
  // Eigen's Random() draws from std::rand(); every number here comes from the seeded rng.
  auto matrix = [&uniform](int rows, int cols) {
    Eigen::MatrixXd m(rows, cols);
    for (int j = 0; j < cols; ++j) {
      for (int i = 0; i < rows; ++i) m(i, j) = uniform(-1.0, 1.0);
    }
    return m;
  };
  Stack stack;
  stack.n = integer(1, 8);
  const int n = stack.n;
  const int levels = integer(1, 6);
  const int max_total = integer(levels, 60);
  // Rank-deficient stacks draw every row from a low-dimensional row space.
  const int rank = kind == Kind::rank_deficient ? integer(1, std::max(1, n - 1)) : n;
  const Eigen::MatrixXd basis = matrix(rank, n);
  const Eigen::VectorXd x_star = matrix(n, 1) * 2.0;  // feasible point
  if (integer(0, 3) == 0) stack.x_ref = matrix(n, 1);
  std::vector<Eigen::RowVectorXd> previous_rows;
  int total = 0;
  for (int p = 0; p < levels; ++p) {
    Level level;
    const int remaining = max_total - total - (levels - p - 1);
    const int rows = p == levels - 1 ? remaining : integer(1, std::max(1, std::min(remaining, 2 * max_total / levels)));
    for (int i = 0; i < rows; ++i, ++total) {
      const int type = kind == Kind::equality_only ? 0 : integer(0, 5);
      if (type == 5) {  // variable bound
        const int j = integer(0, n - 1);
        const double c = kind == Kind::feasible ? x_star[j] : uniform(-2.0, 2.0);
        const double lo = c - uniform(0.0, 1.0);
        const double hi = c + uniform(0.0, 1.0);
        const int side = integer(0, 2);
        level.add_bound(j, side == 1 ? -kInf : lo, side == 2 ? kInf : hi);
        continue;
      }
      Eigen::RowVectorXd a = matrix(1, rank) * basis;
      if (kind == Kind::redundant && !previous_rows.empty() && integer(0, 1) == 0) {
        a = previous_rows[static_cast<std::size_t>(integer(0, static_cast<int>(previous_rows.size()) - 1))] * uniform(-2.0, 2.0);
        if (a.norm() < 1e-3) a = previous_rows.back();
      }
      previous_rows.push_back(a);
      const double value = kind == Kind::feasible ? a.dot(x_star) : uniform(-3.0, 3.0);
      switch (type) {
        case 0: level.add_row(a, value, value); break;
        case 1: level.add_row(a, value - uniform(0.0, 1.0), kInf); break;
        case 2: level.add_row(a, -kInf, value + uniform(0.0, 1.0)); break;
        case 3: level.add_row(a, value - uniform(0.0, 1.0), value + uniform(0.0, 1.0)); break;
        default: level.add_row(a, value - uniform(0.0, 0.1), value + uniform(0.0, 0.1)); break;
      }
    }
    stack.levels.push_back(level);
  }
  return stack;
}

Stack truncated(const Stack& stack, int levels) {
  Stack out = stack;
  out.levels.resize(static_cast<std::size_t>(levels));
  return out;
}

double scale_of(const std::vector<double>& v) {
  double s = 1.0;
  for (double e : v) s = std::max(s, std::abs(e));
  return s;
}

constexpr int kStacks = 1000;
constexpr double kTolerance = 1e-6;

TEST(HqpSolve, MatchesOracleOnRandomStacks) {
  HqpWorkspace workspace(8, 60, 6);
  int infeasible_levels = 0;
  for (int i = 0; i < kStacks; ++i) {
    const auto seed = static_cast<std::uint32_t>(1000 + i);
    const Kind kind = static_cast<Kind>(i % 5);
    SCOPED_TRACE("seed " + std::to_string(seed) + " kind " + kind_name(kind));
    const Stack stack = random_stack(seed, kind);
    workspace.reset_warm_start();
    const HqpResult& result = solve(stack, workspace, {.warm_start = false});
    ASSERT_EQ(result.status, HqpStatus::kSolved);
    const ReferenceResult oracle = solve_reference(stack);
    ASSERT_TRUE(oracle.converged);
    const std::vector<double> fast = level_violations(stack, result.x_vector());
    for (std::size_t p = 0; p < fast.size(); ++p) {
      SCOPED_TRACE("level " + std::to_string(p));
      ASSERT_TRUE(std::isfinite(result.violation[p]));
      EXPECT_NEAR(result.violation[p], fast[p], 1e-12);
      EXPECT_NEAR(fast[p], oracle.violation[p], kTolerance * scale_of(oracle.violation));
      if (oracle.violation[p] > 1e-3) ++infeasible_levels;
    }
    // The regularisation makes x unique.
    EXPECT_LT((result.x_vector() - oracle.x).lpNorm<Eigen::Infinity>(), 1e-5 * (1.0 + oracle.x.norm()));
  }
  // The generator does produce infeasible levels.
  EXPECT_GT(infeasible_levels, kStacks / 4);
}

class HqpWideWorkspace : public ::testing::TestWithParam<int> {};

TEST_P(HqpWideWorkspace, MatchesTheOracle) {
  // Workspaces of 12 and 24 variables run the solver with vectors of 16 and 32 entries, one of
  // 40 the run-time-length variant (docs/hqp.md, "Implementation"); the same stacks of up to 8
  // variables must give the oracle's answer in each.
  HqpWorkspace workspace(GetParam(), 60, 6);
  for (int i = 0; i < kStacks / 4; ++i) {
    const auto seed = static_cast<std::uint32_t>(13000 + i);
    const Kind kind = static_cast<Kind>(i % 5);
    SCOPED_TRACE("seed " + std::to_string(seed) + " kind " + kind_name(kind));
    const Stack stack = random_stack(seed, kind);
    const HqpResult& result = solve(stack, workspace, {.warm_start = i % 2 == 0});
    ASSERT_EQ(result.status, HqpStatus::kSolved);
    const ReferenceResult oracle = solve_reference(stack);
    ASSERT_TRUE(oracle.converged);
    const std::vector<double> fast = level_violations(stack, result.x_vector());
    for (std::size_t p = 0; p < fast.size(); ++p) {
      SCOPED_TRACE("level " + std::to_string(p));
      EXPECT_NEAR(result.violation[p], fast[p], 1e-12);
      EXPECT_NEAR(fast[p], oracle.violation[p], kTolerance * scale_of(oracle.violation));
    }
    EXPECT_LT((result.x_vector() - oracle.x).lpNorm<Eigen::Infinity>(), 1e-5 * (1.0 + oracle.x.norm()));
  }
}

INSTANTIATE_TEST_SUITE_P(Widths, HqpWideWorkspace, ::testing::Values(12, 24, 40));

TEST(HqpSolve, LowerLevelsNeverDegradeHigherOnes) {
  HqpWorkspace full_workspace(8, 60, 6);
  HqpWorkspace part_workspace(8, 60, 6);
  for (int i = 0; i < kStacks; ++i) {
    const auto seed = static_cast<std::uint32_t>(5000 + i);
    const Kind kind = static_cast<Kind>(i % 5);
    SCOPED_TRACE("seed " + std::to_string(seed) + " kind " + kind_name(kind));
    const Stack stack = random_stack(seed, kind);
    const HqpResult& full = solve(stack, full_workspace, {.warm_start = false});
    ASSERT_EQ(full.status, HqpStatus::kSolved);
    const std::vector<double> full_violation = full.violation;
    for (int levels = 1; levels < static_cast<int>(stack.levels.size()); ++levels) {
      const HqpResult& part = solve(truncated(stack, levels), part_workspace, {.warm_start = false});
      ASSERT_EQ(part.status, HqpStatus::kSolved);
      for (int p = 0; p < levels; ++p) {
        SCOPED_TRACE("truncated to " + std::to_string(levels) + " levels, level " + std::to_string(p));
        EXPECT_NEAR(full_violation[static_cast<std::size_t>(p)], part.violation[static_cast<std::size_t>(p)],
                    kTolerance * scale_of(full_violation));
      }
    }
  }
}

TEST(HqpSolve, WarmStartGivesTheColdAnswer) {
  HqpWorkspace warm_workspace(8, 60, 6);
  HqpWorkspace cold_workspace(8, 60, 6);
  for (int i = 0; i < kStacks; ++i) {
    const auto seed = static_cast<std::uint32_t>(9000 + i);
    const Kind kind = static_cast<Kind>(i % 5);
    SCOPED_TRACE("seed " + std::to_string(seed) + " kind " + kind_name(kind));
    Stack stack = random_stack(seed, kind);
    // Tick 1 fills the warm start; tick 2 re-solves it; tick 3 solves a perturbed stack.
    ASSERT_EQ(solve(stack, warm_workspace).status, HqpStatus::kSolved);
    for (int tick = 2; tick <= 3; ++tick) {
      SCOPED_TRACE("tick " + std::to_string(tick));
      if (tick == 3) {
        std::mt19937 rng(seed);
        std::normal_distribution<double> noise(0.0, 0.01);
        for (Level& level : stack.levels) {
          for (Eigen::Index r = 0; r < level.A.rows(); ++r) {
            for (Eigen::Index c = 0; c < level.A.cols(); ++c) level.A(r, c) += noise(rng);
          }
        }
      }
      const HqpResult& warm = solve(stack, warm_workspace);
      ASSERT_EQ(warm.status, HqpStatus::kSolved);
      const std::vector<double> warm_violation = warm.violation;
      const Eigen::VectorXd warm_x = warm.x_vector();
      const HqpResult& cold = solve(stack, cold_workspace, {.warm_start = false});
      ASSERT_EQ(cold.status, HqpStatus::kSolved);
      for (std::size_t p = 0; p < warm_violation.size(); ++p) {
        EXPECT_NEAR(warm_violation[p], cold.violation[p], kTolerance * scale_of(cold.violation));
      }
      EXPECT_LT((warm_x - cold.x_vector()).lpNorm<Eigen::Infinity>(), 1e-5 * (1.0 + warm_x.norm()));
    }
  }
}

TEST(HqpSolve, WarmStartFollowsAPerturbationSequence) {
  // A controller's tick sequence: the same stack drifting a little every tick, solved warm from the
  // last tick and cold; the two agree on every tick.
  HqpWorkspace warm_workspace(8, 60, 6);
  HqpWorkspace cold_workspace(8, 60, 6);
  for (int i = 0; i < 50; ++i) {
    const auto seed = static_cast<std::uint32_t>(12000 + i);
    const Kind kind = static_cast<Kind>(i % 5);
    SCOPED_TRACE("seed " + std::to_string(seed) + " kind " + kind_name(kind));
    Stack stack = random_stack(seed, kind);
    std::mt19937 rng(seed);
    std::normal_distribution<double> drift(0.0, 0.002);
    warm_workspace.reset_warm_start();
    for (int tick = 0; tick < 40; ++tick) {
      for (Level& level : stack.levels) {
        for (Eigen::Index r = 0; r < level.A.rows(); ++r) {
          for (Eigen::Index c = 0; c < level.A.cols(); ++c) level.A(r, c) += drift(rng);
          const double shift = drift(rng);
          level.lb[r] += shift;
          level.ub[r] += shift;
        }
      }
      const HqpResult& warm = solve(stack, warm_workspace);
      ASSERT_EQ(warm.status, HqpStatus::kSolved) << "tick " << tick;
      const Eigen::VectorXd warm_x = warm.x_vector();
      const HqpResult& cold = solve(stack, cold_workspace, {.warm_start = false});
      ASSERT_EQ(cold.status, HqpStatus::kSolved) << "tick " << tick;
      EXPECT_LT((warm_x - cold.x_vector()).lpNorm<Eigen::Infinity>(), 1e-5 * (1.0 + warm_x.norm())) << "tick " << tick;
    }
  }
}

TEST(HqpSolve, TwoConflictingLevelsByHand) {
  // Level 0: x0 + x1 = 2 and x0 - x1 <= 0 ... ; level 1: x0 = 3 (conflicts), x1 free.
  Stack stack;
  stack.n = 2;
  Level top;
  top.add_row(Eigen::RowVector2d(1.0, 1.0), 2.0, 2.0);
  top.add_bound(0, -kInf, 0.5);
  Level bottom;
  bottom.add_row(Eigen::RowVector2d(1.0, 0.0), 3.0, 3.0);
  stack.levels = {top, bottom};
  HqpWorkspace workspace(2, 4, 2);
  const HqpResult& result = solve(stack, workspace);
  ASSERT_EQ(result.status, HqpStatus::kSolved);
  EXPECT_NEAR(result.x[0], 0.5, 1e-12);
  EXPECT_NEAR(result.x[1], 1.5, 1e-12);
  EXPECT_NEAR(result.violation[0], 0.0, 1e-12);
  EXPECT_NEAR(result.violation[1], 2.5, 1e-12);
  EXPECT_EQ(result.active_set(0)[0], RowState::kFixed);
  EXPECT_EQ(result.active_set(0)[1], RowState::kAtUpper);
  EXPECT_EQ(result.active_set(1)[0], RowState::kFixed);
}

TEST(HqpSolve, InfeasibleTopLevelIsMetInTheLeastSquaresSense) {
  // x = 1 and x = 3 at one level: x = 2, violation sqrt(2); the level below cannot move it.
  Stack stack;
  stack.n = 1;
  Level top;
  top.add_row(Eigen::RowVectorXd::Constant(1, 1.0), 1.0, 1.0);
  top.add_row(Eigen::RowVectorXd::Constant(1, 1.0), 3.0, 3.0);
  Level bottom;
  bottom.add_bound(0, 10.0, kInf);
  stack.levels = {top, bottom};
  HqpWorkspace workspace(1, 2, 2);
  const HqpResult& result = solve(stack, workspace);
  ASSERT_EQ(result.status, HqpStatus::kSolved);
  EXPECT_NEAR(result.x[0], 2.0, 1e-12);
  EXPECT_NEAR(result.violation[0], std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(result.violation[1], 8.0, 1e-12);
}

TEST(HqpSolve, ExampleStacksMatchTheOracle) {
  HqpWorkspace workspace(7, 20, 4);
  for (const Stack& stack : {apple::testing::make_stack_a(), apple::testing::make_stack_b(), apple::testing::make_grasp_like_stack()}) {
    const HqpResult& result = solve(stack, workspace, {.warm_start = false});
    ASSERT_EQ(result.status, HqpStatus::kSolved);
    const ReferenceResult oracle = solve_reference(stack);
    const ReferenceResult cascade = solve_plain_cascade(stack);
    for (std::size_t p = 0; p < stack.levels.size(); ++p) {
      EXPECT_NEAR(result.violation[p], oracle.violation[p], kTolerance);
      EXPECT_NEAR(cascade.violation[p], oracle.violation[p], kTolerance);
    }
  }
}

TEST(HqpSolve, MaxIterationsIsReported) {
  HqpWorkspace workspace(7, 20, 4);
  const HqpResult& result = solve(apple::testing::make_grasp_like_stack(), workspace, {.max_iterations = 2});
  EXPECT_EQ(result.status, HqpStatus::kMaxIterations);
  EXPECT_EQ(result.iterations, 2);
}

struct BadCase {
  const char* what;
  int level;
  int row;
  BadInputReason reason;
};

TEST(HqpSolve, BadInputNamesLevelAndRow) {
  HqpWorkspace workspace(7, 20, 4);
  const BadCase cases[] = {
      {"nan in A", 2, 1, BadInputReason::kNonFiniteCoefficient},
      {"inf in A", 1, 0, BadInputReason::kNonFiniteCoefficient},
      {"nan lb", 1, 2, BadInputReason::kNanBound},
      {"lb > ub", 3, 4, BadInputReason::kLowerAboveUpper},
      {"bound lb > ub", 0, 3, BadInputReason::kLowerAboveUpper},
      {"bound variable", 0, 5, BadInputReason::kVariableOutOfRange},
      {"columns", 2, -1, BadInputReason::kSizeMismatch},
      {"x_ref", -1, -1, BadInputReason::kSizeMismatch},
      {"too many rows", 1, -1, BadInputReason::kExceedsWorkspace},
  };
  for (const BadCase& c : cases) {
    SCOPED_TRACE(c.what);
    Stack stack = apple::testing::make_stack_a();
    const std::string what = c.what;
    if (what == "nan in A") stack.levels[2].A(1, 3) = std::nan("");
    if (what == "inf in A") stack.levels[1].A(0, 0) = kInf;
    if (what == "nan lb") stack.levels[1].lb[2] = std::nan("");
    if (what == "lb > ub") stack.levels[3].lb[4] = stack.levels[3].ub[4] + 1.0;
    if (what == "bound lb > ub") stack.levels[0].bound_lb[3] = 5.0;
    if (what == "bound variable") stack.levels[0].bound_variable[5] = 7;
    if (what == "columns") stack.levels[2].A.conservativeResize(3, 6);
    if (what == "x_ref") stack.x_ref = Eigen::VectorXd::Zero(3);
    if (what == "too many rows") {
      for (int i = 0; i < 20; ++i) stack.levels[1].add_row(Eigen::RowVectorXd::Zero(7), 0.0, 0.0);
    }
    const HqpResult& result = solve(stack, workspace);
    EXPECT_EQ(result.status, HqpStatus::kBadInput);
    EXPECT_EQ(result.bad.level, c.level);
    EXPECT_EQ(result.bad.row, c.row);
    EXPECT_EQ(result.bad.reason, c.reason);
  }
  // The workspace still solves good stacks afterwards.
  EXPECT_EQ(solve(apple::testing::make_stack_a(), workspace).status, HqpStatus::kSolved);
}

TEST(HqpWorkspace, RejectsEmptySizes) { EXPECT_THROW(HqpWorkspace(0, 1, 1), std::invalid_argument); }

}  // namespace
}  // namespace apple::hqp
