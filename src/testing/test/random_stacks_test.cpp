// The random stack families and the MPC stack (random_stacks.hpp): deterministic, valid, of the
// documented shape, with the property each family claims; and hqp::solve agrees with the SVD
// oracle on them, cold and warm.

#include <gtest/gtest.h>

#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

#include "apple/hqp/reference.hpp"
#include "apple/hqp/solver.hpp"
#include "apple/testing/random_stacks.hpp"

namespace apple::testing {
namespace {

constexpr StackFamily kFamilies[] = {StackFamily::kFeasible, StackFamily::kInfeasible,
                                     StackFamily::kRankDeficient, StackFamily::kMixed};
constexpr std::uint32_t kSeed = 1;  // stack i of a family has seed kSeed + i
constexpr int kCount = 30;          // stacks per family and n
constexpr double kAgreement = 1e-6;  // |x - x_oracle|_inf and |violation - oracle's| per level

/// Same size and bit-identical entries.
template <typename Matrix>
bool identical(const Matrix& a, const Matrix& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() && (a.size() == 0 || a == b);
}

bool same_stack(const hqp::Stack& a, const hqp::Stack& b) {
  if (a.n != b.n || a.levels.size() != b.levels.size() || !identical(a.x_ref, b.x_ref)) return false;
  for (std::size_t p = 0; p < a.levels.size(); ++p) {
    const hqp::Level& l = a.levels[p];
    const hqp::Level& m = b.levels[p];
    if (!identical(l.A, m.A) || !identical(l.lb, m.lb) || !identical(l.ub, m.ub) ||
        !identical(l.bound_variable, m.bound_variable) || !identical(l.bound_lb, m.bound_lb) ||
        !identical(l.bound_ub, m.bound_ub)) {
      return false;
    }
  }
  return true;
}

std::string stack_call(StackFamily family, int n, std::uint32_t seed) {
  return "make_random_stack(" + std::string(to_string(family)) + ", n = " + std::to_string(n) + ", seed = " +
         std::to_string(seed) + ")";
}

int rank_of(const Eigen::MatrixXd& A) { return static_cast<int>(Eigen::FullPivLU<Eigen::MatrixXd>(A).rank()); }

/// Rank of all the stack's equality rows (general and bound) together.
int equality_rank(const hqp::Stack& stack) {
  Eigen::MatrixXd E(0, stack.n);
  auto append = [&E](const Eigen::RowVectorXd& a) {
    E.conservativeResize(E.rows() + 1, Eigen::NoChange);
    E.row(E.rows() - 1) = a;
  };
  for (const hqp::Level& level : stack.levels) {
    for (int i = 0; i < level.general_rows(); ++i) {
      if (level.lb[i] == level.ub[i]) append(level.A.row(i));
    }
    for (int i = 0; i < level.bound_rows(); ++i) {
      if (level.bound_lb[i] == level.bound_ub[i]) append(Eigen::RowVectorXd::Unit(stack.n, level.bound_variable[i]));
    }
  }
  return E.rows() == 0 ? 0 : rank_of(E);
}

double largest_gap(const std::vector<double>& a, const std::vector<double>& b) {
  double gap = 0.0;
  for (std::size_t p = 0; p < a.size(); ++p) gap = std::max(gap, std::abs(a[p] - b[p]));
  return gap;
}

double largest(const std::vector<double>& v) { return v.empty() ? 0.0 : *std::max_element(v.begin(), v.end()); }

std::string full_precision(const Eigen::VectorXd& x) {
  std::ostringstream out;
  out.precision(17);
  for (Eigen::Index i = 0; i < x.size(); ++i) out << (i == 0 ? "" : " ") << x[i];
  return out.str();
}

std::string full_precision(const std::vector<double>& v) {
  return full_precision(Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size())));
}

TEST(RandomStacks, AreDeterministic) {
  for (const StackFamily family : kFamilies) {
    for (const int n : {4, 9, 30}) {
      SCOPED_TRACE(stack_call(family, n, 7));
      EXPECT_TRUE(same_stack(make_random_stack(family, n, 7), make_random_stack(family, n, 7)));
      EXPECT_FALSE(same_stack(make_random_stack(family, n, 7), make_random_stack(family, n, 8)));
      const std::vector<hqp::Stack> members = make_stack_family(family, n, 3, 7);
      ASSERT_EQ(members.size(), 3U);
      for (int i = 0; i < 3; ++i) {
        EXPECT_TRUE(same_stack(members[static_cast<std::size_t>(i)], make_random_stack(family, n, 7 + static_cast<std::uint32_t>(i))));
      }
    }
  }
  EXPECT_TRUE(same_stack(make_mpc_stack(3), make_mpc_stack(3)));
  EXPECT_FALSE(same_stack(make_mpc_stack(3), make_mpc_stack(4)));
}

TEST(RandomStacks, AreValidAndOfTheDocumentedShape) {
  for (const StackFamily family : kFamilies) {
    for (const int n : {4, 8, 14, 20, 30, 50}) {
      for (std::uint32_t seed = kSeed; seed < kSeed + 50; ++seed) {
        SCOPED_TRACE(stack_call(family, n, seed));
        const hqp::Stack stack = make_random_stack(family, n, seed);
        const StackShape shape = shape_of(stack);
        const StackShape max = max_random_shape(n);
        EXPECT_EQ(hqp::validate(stack, max.n, max.rows_per_level, max.levels).reason, hqp::BadInputReason::kNone);
        EXPECT_EQ(shape.n, n);
        EXPECT_GE(shape.levels, 1);
        for (std::size_t p = 0; p < stack.levels.size(); ++p) {
          const hqp::Level& level = stack.levels[p];
          EXPECT_GE(level.general_rows(), 1);
          EXPECT_LE(level.general_rows(), 2 * n);
          EXPECT_LE(level.bound_rows(), p == 0 ? n : 3);
          for (int i = 0; i < level.general_rows(); ++i) {
            // Unit-order coefficients: the documented row scales, and combinations of them.
            const double size = level.A.row(i).lpNorm<Eigen::Infinity>();
            EXPECT_GT(size, 1e-3);
            EXPECT_LT(size, 1e2);
          }
        }
      }
    }
  }
  EXPECT_THROW((void)make_random_stack(StackFamily::kFeasible, 3, kSeed), std::invalid_argument);
}

TEST(RandomStacks, FeasibleStacksMeetEveryLevel) {
  for (const int n : {8, 20}) {
    for (std::uint32_t seed = kSeed; seed < kSeed + kCount; ++seed) {
      SCOPED_TRACE(stack_call(StackFamily::kFeasible, n, seed));
      const hqp::Stack stack = make_random_stack(StackFamily::kFeasible, n, seed);
      EXPECT_LT(equality_rank(stack), n);
      const hqp::ReferenceResult oracle = hqp::solve_reference(stack);
      ASSERT_TRUE(oracle.converged);
      for (const double v : oracle.violation) EXPECT_LT(v, 1e-8);
    }
  }
}

TEST(RandomStacks, InfeasibleStacksViolateALevel) {
  for (const int n : {8, 20}) {
    for (std::uint32_t seed = kSeed; seed < kSeed + kCount; ++seed) {
      SCOPED_TRACE(stack_call(StackFamily::kInfeasible, n, seed));
      const hqp::ReferenceResult oracle = hqp::solve_reference(make_random_stack(StackFamily::kInfeasible, n, seed));
      ASSERT_TRUE(oracle.converged);
      EXPECT_GT(largest(oracle.violation), 1e-6);
    }
  }
}

TEST(RandomStacks, RankDeficientStacksHaveDependentRowsOnEveryLevel) {
  for (const int n : {4, 8, 20, 30}) {
    for (std::uint32_t seed = kSeed; seed < kSeed + kCount; ++seed) {
      SCOPED_TRACE(stack_call(StackFamily::kRankDeficient, n, seed));
      const hqp::Stack stack = make_random_stack(StackFamily::kRankDeficient, n, seed);
      for (const hqp::Level& level : stack.levels) EXPECT_LT(rank_of(level.A), level.general_rows());
    }
  }
}

TEST(RandomStacks, MixedStacksHoldBothInfeasibleAndDependentLevels) {
  for (const int n : {8, 20}) {
    SCOPED_TRACE("n = " + std::to_string(n));
    int violated = 0;
    int dependent = 0;
    for (const hqp::Stack& stack : make_stack_family(StackFamily::kMixed, n, kCount, kSeed)) {
      violated += largest(hqp::solve_reference(stack).violation) > 1e-6 ? 1 : 0;
      for (const hqp::Level& level : stack.levels) {
        if (rank_of(level.A) < level.general_rows()) {
          ++dependent;
          break;
        }
      }
    }
    EXPECT_GT(violated, 0);
    EXPECT_LT(violated, kCount);
    EXPECT_GT(dependent, 0);
  }
}

/// Largest disagreements with the oracle over a family.
struct Agreement {
  double x = 0.0;          // |x - x_oracle|_inf
  double violation = 0.0;  // |violation_p - oracle's|, largest over the levels
};

/// Checks one solve against the oracle; on disagreement the message holds everything needed to
/// reproduce it.
void expect_agreement(const hqp::HqpResult& result, const hqp::ReferenceResult& oracle, const std::string& what,
                      Agreement& worst) {
  ASSERT_EQ(result.status, hqp::HqpStatus::kSolved) << what;
  const double dx = (result.x_vector() - oracle.x).lpNorm<Eigen::Infinity>();
  const double dv = largest_gap(result.violation, oracle.violation);
  worst.x = std::max(worst.x, dx);
  worst.violation = std::max(worst.violation, dv);
  if (dx <= kAgreement && dv <= kAgreement) return;
  ADD_FAILURE() << what << ": |x - x_oracle| = " << dx << ", largest violation difference " << dv
                << "\n  x        = " << full_precision(result.x_vector())
                << "\n  x_oracle = " << full_precision(oracle.x)
                << "\n  violation        = " << full_precision(result.violation)
                << "\n  violation_oracle = " << full_precision(oracle.violation);
}

class SolverAgreement : public ::testing::TestWithParam<std::tuple<StackFamily, int>> {};

TEST_P(SolverAgreement, MatchesTheOracleColdAndWarm) {
  const auto [family, n] = GetParam();
  // The oracle takes up to about a second per stack at n = 30 (a dense SVD per active-set step):
  // 10 stacks there.
  const int count = n >= 30 ? 10 : kCount;
  const StackShape shape = max_random_shape(n);
  hqp::HqpWorkspace cold(shape.n, shape.rows_per_level, shape.levels);
  hqp::HqpWorkspace warm(shape.n, shape.rows_per_level, shape.levels);
  Agreement cold_worst;
  Agreement warm_worst;
  Agreement again_worst;
  for (std::uint32_t seed = kSeed; seed < kSeed + static_cast<std::uint32_t>(count); ++seed) {
    const std::string call = stack_call(family, n, seed);
    const hqp::Stack stack = make_random_stack(family, n, seed);
    const hqp::ReferenceResult oracle = hqp::solve_reference(stack);
    ASSERT_TRUE(oracle.converged) << call;
    expect_agreement(hqp::solve(stack, cold, {.warm_start = false}), oracle, call + " cold", cold_worst);
    // One workspace over the whole family, warm from the previous stack (the warm start applies
    // when the shapes match), then the same stack again: a warm start from its own solution.
    expect_agreement(hqp::solve(stack, warm), oracle, call + " warm after the previous stack", warm_worst);
    expect_agreement(hqp::solve(stack, warm), oracle, call + " warm again", again_worst);
  }
  std::printf("%s n=%d (%d stacks): max |x - x_oracle| cold %.1e, warm %.1e, warm again %.1e; "
              "max violation difference cold %.1e, warm %.1e, warm again %.1e\n",
              to_string(family), n, count, cold_worst.x, warm_worst.x, again_worst.x, cold_worst.violation,
              warm_worst.violation, again_worst.violation);
}

INSTANTIATE_TEST_SUITE_P(Families, SolverAgreement,
                         ::testing::Combine(::testing::ValuesIn(kFamilies), ::testing::Values(8, 14, 20, 30)),
                         [](const ::testing::TestParamInfo<SolverAgreement::ParamType>& param) {
                           return std::string(to_string(std::get<0>(param.param))) + "_n" +
                                  std::to_string(std::get<1>(param.param));
                         });

TEST(MpcStack, HasTheDocumentedShape) {
  const hqp::Stack stack = make_mpc_stack();
  const StackShape shape = shape_of(stack);
  EXPECT_EQ(shape.n, 60);
  EXPECT_EQ(shape.levels, 3);
  EXPECT_EQ(shape.rows_per_level, 160);
  ASSERT_EQ(stack.levels.size(), 3U);
  EXPECT_EQ(stack.levels[0].bound_rows(), 60);
  EXPECT_EQ(stack.levels[0].general_rows(), 100);
  EXPECT_EQ(stack.levels[1].rows(), 40);
  EXPECT_EQ(stack.levels[2].rows(), 60);
  for (int i = 0; i < stack.levels[0].bound_rows(); ++i) {
    EXPECT_TRUE(std::isfinite(stack.levels[0].bound_lb[i]) && std::isfinite(stack.levels[0].bound_ub[i]));
  }
  EXPECT_EQ(hqp::validate(stack).reason, hqp::BadInputReason::kNone);
}

TEST(MpcStack, MeetsTheHardLevelButNotTheTracking) {
  // Ticks of seeds 1..200 through one workspace, as a controller would (same shape, so each
  // solve starts warm from the last), and cold: the same answer, the hard level met, the tracking
  // level not.
  const StackShape shape = shape_of(make_mpc_stack());
  hqp::HqpWorkspace warm(shape.n, shape.rows_per_level, shape.levels);
  hqp::HqpWorkspace cold(shape.n, shape.rows_per_level, shape.levels);
  for (std::uint32_t seed = 1; seed <= 200; ++seed) {
    SCOPED_TRACE("make_mpc_stack(" + std::to_string(seed) + ")");
    const hqp::Stack stack = make_mpc_stack(seed);
    const hqp::HqpResult& cold_result = hqp::solve(stack, cold, {.warm_start = false});
    ASSERT_EQ(cold_result.status, hqp::HqpStatus::kSolved);
    EXPECT_LT(cold_result.violation[0], 1e-8);
    EXPECT_GT(cold_result.violation[1], 0.1);
    const Eigen::VectorXd cold_x = cold_result.x_vector();
    const hqp::HqpResult& warm_result = hqp::solve(stack, warm);
    ASSERT_EQ(warm_result.status, hqp::HqpStatus::kSolved);
    EXPECT_LT((warm_result.x_vector() - cold_x).lpNorm<Eigen::Infinity>(), kAgreement);
  }
}

TEST(MpcStack, MatchesTheOracle) {
  // About a second per oracle solve (160 rows over 60 variables at level 0).
  const StackShape shape = shape_of(make_mpc_stack());
  hqp::HqpWorkspace workspace(shape.n, shape.rows_per_level, shape.levels);
  for (const std::uint32_t seed : {1U, 2U}) {
    const hqp::Stack stack = make_mpc_stack(seed);
    const hqp::ReferenceResult oracle = hqp::solve_reference(stack);
    ASSERT_TRUE(oracle.converged);
    Agreement worst;
    expect_agreement(hqp::solve(stack, workspace, {.warm_start = false}), oracle,
                     "make_mpc_stack(" + std::to_string(seed) + ") cold", worst);
    std::printf("mpc seed %u: |x - x_oracle| %.1e, violation difference %.1e\n", seed, worst.x, worst.violation);
  }
}

}  // namespace
}  // namespace apple::testing
