// The smoother's nonlinear program: its gradient and Jacobian against central differences on
// random problems over a random map, and its Hessian of the Lagrangian against differences of the
// Lagrangian's gradient where the clearance field is linear (beside a straight wall), the only
// place the field's own second derivatives, which the Hessian leaves out, are zero.

#include "../smoothing_problem.hpp"
#include "random_smoothing_problems.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>
#include <utility>
#include <vector>

namespace apple::nav::detail {
namespace {

std::vector<double> perturbed_point(const SmoothingProblem& p, std::mt19937_64& rng) {
  std::vector<double> x(static_cast<std::size_t>(p.variable_count()));
  p.initial_point(x);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (double& v : x) v += 0.01 * unit(rng);
  return x;
}

// The Jacobian as a dense (constraints x variables) matrix.
Eigen::MatrixXd dense_jacobian(const SmoothingProblem& p, const std::vector<double>& x) {
  std::vector<int> rows(static_cast<std::size_t>(p.jacobian_nonzeros()));
  std::vector<int> cols(rows.size());
  std::vector<double> values(rows.size());
  p.jacobian_structure(rows, cols);
  p.jacobian_values(x, values);
  Eigen::MatrixXd j = Eigen::MatrixXd::Zero(p.constraint_count(), p.variable_count());
  for (std::size_t k = 0; k < rows.size(); ++k) j(rows[k], cols[k]) += values[k];
  return j;
}

// The gradient of the Lagrangian sigma f + lambda' g.
Eigen::VectorXd lagrangian_gradient(const SmoothingProblem& p, const std::vector<double>& x, double sigma, const Eigen::VectorXd& lambda) {
  std::vector<double> g(static_cast<std::size_t>(p.variable_count()));
  p.objective_gradient(x, g);
  return sigma * Eigen::Map<Eigen::VectorXd>(g.data(), static_cast<Eigen::Index>(g.size())) + dense_jacobian(p, x).transpose() * lambda;
}

TEST(SmoothingProblem, GradientAndJacobianMatchCentralDifferences) {
  // A map with random blocks, so that the clearance field has corners and several obstacles.
  std::mt19937_64 rng(17);
  const CollisionGrid grid = random_blocks_grid(rng);
  const ClearanceField field(grid);
  for (int trial = 0; trial < 20; ++trial) {
    SCOPED_TRACE(::testing::Message() << "trial " << trial << " (seed 17)");
    const SmoothingProblem p = random_problem(rng, field, {0.5, 0.5});
    ASSERT_GT(p.collision_constraint_count(), 0);
    const std::vector<double> x = perturbed_point(p, rng);
    const Eigen::MatrixXd jacobian = dense_jacobian(p, x);
    std::vector<double> gradient(x.size());
    p.objective_gradient(x, gradient);
    const double step = 1e-6;
    for (std::size_t v = 0; v < x.size(); ++v) {
      std::vector<double> plus = x;
      std::vector<double> minus = x;
      plus[v] += step;
      minus[v] -= step;
      EXPECT_NEAR(gradient[v], (p.objective(plus) - p.objective(minus)) / (2.0 * step), 1e-5) << "variable " << v;
      std::vector<double> g_plus(static_cast<std::size_t>(p.constraint_count()));
      std::vector<double> g_minus(g_plus.size());
      p.constraints(plus, g_plus);
      p.constraints(minus, g_minus);
      for (int r = 0; r < p.constraint_count(); ++r) {
        EXPECT_NEAR(jacobian(r, static_cast<Eigen::Index>(v)), (g_plus[static_cast<std::size_t>(r)] - g_minus[static_cast<std::size_t>(r)]) / (2.0 * step), 1e-5)
            << "row " << r << ", variable " << v;
      }
    }
  }
}

TEST(SmoothingProblem, HessianOfTheLagrangianMatchesDifferencesOfItsGradient) {
  // Only the wall x < 0.5 m of a wide map is blocked (and the field's ring beyond its edges, far
  // away): beside the wall the clearance is exactly linear in x.
  CollisionGrid grid = empty_grid(400, 400);
  for (int y = 0; y < 400; ++y) {
    for (int x = 0; x < 25; ++x) grid.blocked[static_cast<std::size_t>(x + 400 * y)] = 1;
  }
  const ClearanceField field(grid);
  std::mt19937_64 rng(23);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    SCOPED_TRACE(::testing::Message() << "trial " << trial << " (seed 23)");
    const SmoothingProblem p = random_problem(rng, field, {3.0, 17.0});
    const std::vector<double> x = perturbed_point(p, rng);
    Eigen::VectorXd lambda(p.constraint_count());
    for (Eigen::Index r = 0; r < lambda.size(); ++r) lambda[r] = unit(rng);
    const double sigma = 0.7;

    std::vector<int> rows(static_cast<std::size_t>(p.hessian_nonzeros()));
    std::vector<int> cols(rows.size());
    std::vector<double> values(rows.size());
    p.hessian_structure(rows, cols);
    p.hessian_values(x, sigma, {lambda.data(), static_cast<std::size_t>(lambda.size())}, values);
    std::set<std::pair<int, int>> entries;
    Eigen::MatrixXd hessian = Eigen::MatrixXd::Zero(p.variable_count(), p.variable_count());
    for (std::size_t k = 0; k < rows.size(); ++k) {
      ASSERT_GE(rows[k], cols[k]) << "entry " << k << " is above the diagonal";
      ASSERT_TRUE(entries.insert({rows[k], cols[k]}).second) << "entry (" << rows[k] << ", " << cols[k] << ") twice";
      hessian(rows[k], cols[k]) = values[k];
      hessian(cols[k], rows[k]) = values[k];
    }
    const double step = 1e-6;
    for (std::size_t v = 0; v < x.size(); ++v) {
      std::vector<double> plus = x;
      std::vector<double> minus = x;
      plus[v] += step;
      minus[v] -= step;
      const Eigen::VectorXd column = (lagrangian_gradient(p, plus, sigma, lambda) - lagrangian_gradient(p, minus, sigma, lambda)) / (2.0 * step);
      for (Eigen::Index r = 0; r < column.size(); ++r) {
        EXPECT_NEAR(hessian(r, static_cast<Eigen::Index>(v)), column[r], 1e-4) << "(" << r << ", " << v << ")";
      }
    }
  }
}

TEST(SmoothingProblem, TheFixedEndsAreTheStartAndTheGoal) {
  const CollisionGrid grid = empty_grid(100, 100);
  const ClearanceField field(grid);
  std::mt19937_64 rng(5);
  const SmoothingProblem p(random_segments(rng, 2, {1.0, 1.0}), {1.0, 1.1, 0.2}, 0.3, {2.0, 2.5, -0.4}, true, {}, field, {}, {});
  std::vector<double> lower(static_cast<std::size_t>(p.variable_count()));
  std::vector<double> upper(lower.size());
  p.variable_bounds(lower, upper);
  const double expected[] = {1.0, 1.1, 0.2, 0.3};
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(lower[static_cast<std::size_t>(p.node_index(0, 0, k))], expected[k]);
    EXPECT_EQ(upper[static_cast<std::size_t>(p.node_index(0, 0, k))], expected[k]);
  }
  const int end = p.node_count(1) - 1;
  const double goal[] = {2.0, 2.5, -0.4, 0.0};  // the last curvature 0: end_straight
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(lower[static_cast<std::size_t>(p.node_index(1, end, k))], goal[k]);
    EXPECT_EQ(upper[static_cast<std::size_t>(p.node_index(1, end, k))], goal[k]);
  }
  EXPECT_EQ(p.collision_constraint_count(), 0);
}

}  // namespace
}  // namespace apple::nav::detail
