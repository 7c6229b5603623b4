// apple's interior-point solver of the smoothing problem against Ipopt as the oracle: on random
// problems over a map with obstacles (hard ones: perturbed nodes, every circle constrained; Ipopt
// solves 17 of the 40) it solves what Ipopt solves, to a point within every bound
// and constraint (checked here from the problem's own functions) and to Ipopt's objective; and
// its statuses: a non-finite start, the iteration limit, a spent time budget.

#include "../smoothing_interior_point.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <vector>

#include "../smoothing_ipopt.hpp"
#include "random_smoothing_problems.hpp"

namespace apple::nav::detail {
namespace {

using Clock = std::chrono::steady_clock;

constexpr double kTolerance = 1e-7;  // the path smoother's

// How far x lies outside the problem's variable bounds and constraint bounds (m, rad).
double worst_violation(const SmoothingProblem& p, const std::vector<double>& x) {
  const auto n = static_cast<std::size_t>(p.variable_count());
  const auto m = static_cast<std::size_t>(p.constraint_count());
  std::vector<double> lower(n), upper(n), g(m), g_lower(m), g_upper(m);
  p.variable_bounds(lower, upper);
  p.constraint_bounds(g_lower, g_upper);
  p.constraints(x, g);
  double worst = 0.0;
  for (std::size_t i = 0; i < n; ++i) worst = std::max({worst, lower[i] - x[i], x[i] - upper[i]});
  for (std::size_t r = 0; r < m; ++r) worst = std::max({worst, g_lower[r] - g[r], g[r] - g_upper[r]});
  return worst;
}

TEST(InteriorPointSmoothingSolver, SolvesWhatIpoptSolvesWithinTheConstraintsToItsObjective) {
  std::mt19937_64 rng(31);
  const CollisionGrid grid = random_blocks_grid(rng);
  const ClearanceField field(grid);
  InteriorPointSmoothingSolver ours(200, kTolerance);
  IpoptSmoothingSolver ipopt(200, kTolerance);
  const Clock::time_point no_deadline = Clock::now() + std::chrono::hours(1);
  int oracle_solved = 0;
  int both_solved = 0;
  int same_objective = 0;
  for (int trial = 0; trial < 40; ++trial) {
    SCOPED_TRACE(::testing::Message() << "trial " << trial << " (seed 31)");
    const SmoothingProblem p = random_problem(rng, field, {0.5, 0.5});
    const SmoothingSolve reference = ipopt.solve(p, no_deadline);
    const SmoothingSolve solve = ours.solve(p, no_deadline);
    if (solve.outcome == SmoothingSolve::Outcome::kSolved) {
      EXPECT_LE(worst_violation(p, solve.x), 10.0 * kTolerance) << "a solution within every bound and constraint";
    }
    if (reference.outcome != SmoothingSolve::Outcome::kSolved) continue;
    ++oracle_solved;
    if (solve.outcome != SmoothingSolve::Outcome::kSolved) {
      ADD_FAILURE() << "Ipopt solved it, ours: " << solve.message << " after " << solve.iterations << " iterations";
      continue;
    }
    ++both_solved;
    // A nonconvex problem may have other local optima; from the same start both should find the same one.
    const double f = p.objective(solve.x);
    const double f_reference = p.objective(reference.x);
    if (std::abs(f - f_reference) <= 1e-5 * std::max(1.0, std::abs(f_reference))) ++same_objective;
  }
  std::printf("Ipopt solved %d of 40, ours too: %d, to the same objective: %d\n", oracle_solved, both_solved, same_objective);
  EXPECT_GE(oracle_solved, 12) << "too few solvable problems to compare on";
  EXPECT_GE(same_objective, both_solved * 9 / 10);
}

TEST(InteriorPointSmoothingSolver, ANonFiniteStartFailsWithItsReason) {
  const CollisionGrid grid = empty_grid(100, 100);
  const ClearanceField field(grid);
  std::mt19937_64 rng(3);
  std::vector<SmoothingSegment> segments = random_segments(rng, 1, {2.0, 2.0});
  segments.front().nodes[1].w() = std::numeric_limits<double>::quiet_NaN();  // a curvature: the objective is NaN
  const Eigen::Vector4d first = segments.front().nodes.front();
  const Eigen::Vector4d last = segments.front().nodes.back();
  const SmoothingProblem p(std::move(segments), {first.x(), first.y(), first.z()}, 0.0, {last.x(), last.y(), last.z()}, true, {}, field, {}, {});
  InteriorPointSmoothingSolver solver(200, kTolerance);
  const SmoothingSolve solve = solver.solve(p, Clock::now() + std::chrono::hours(1));
  EXPECT_EQ(solve.outcome, SmoothingSolve::Outcome::kFailed);
  EXPECT_NE(solve.message.find("not finite"), std::string::npos) << solve.message;
}

TEST(InteriorPointSmoothingSolver, TheIterationLimitAndTheDeadlineSpendTheBudget) {
  std::mt19937_64 rng(7);
  const CollisionGrid grid = random_blocks_grid(rng);
  const ClearanceField field(grid);
  const SmoothingProblem p = random_problem(rng, field, {0.5, 0.5});
  InteriorPointSmoothingSolver one_iteration(1, kTolerance);
  const SmoothingSolve limited = one_iteration.solve(p, Clock::now() + std::chrono::hours(1));
  EXPECT_EQ(limited.outcome, SmoothingSolve::Outcome::kBudgetSpent) << limited.message;
  EXPECT_EQ(limited.iterations, 1);
  EXPECT_EQ(limited.x.size(), static_cast<std::size_t>(p.variable_count())) << "the last iterate comes back";
  InteriorPointSmoothingSolver solver(200, kTolerance);
  const SmoothingSolve late = solver.solve(p, Clock::now() - std::chrono::seconds(1));
  EXPECT_EQ(late.outcome, SmoothingSolve::Outcome::kBudgetSpent);
  EXPECT_EQ(late.message, "time budget spent");
}

}  // namespace
}  // namespace apple::nav::detail
