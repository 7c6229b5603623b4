#include "apple/nav/curvature_spiral.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

namespace apple::nav {
namespace {

/// The heading after arc length s: the integral of t (1 - t) (a + b t) over [0, s], t = s / L.
double heading(const CurvatureSpiral& spiral, double s_m) {
  const double t = s_m / spiral.length_m;
  return spiral.length_m * (spiral.a * (t * t / 2.0 - t * t * t / 3.0) + spiral.b * (t * t * t / 3.0 - t * t * t * t / 4.0));
}

/// The end pose by a plain composite Simpson rule with many intervals: the reference for the
/// Gauss-Legendre pieces.
Pose2 simpson_pose(const CurvatureSpiral& spiral, double s_m, int intervals) {
  const double h = s_m / intervals;
  double x = 0.0;
  double y = 0.0;
  for (int i = 0; i <= intervals; ++i) {
    const double w = (i == 0 || i == intervals) ? 1.0 : (i % 2 == 1 ? 4.0 : 2.0);
    x += w * std::cos(heading(spiral, i * h));
    y += w * std::sin(heading(spiral, i * h));
  }
  return {.x_m = x * h / 3.0, .y_m = y * h / 3.0, .theta_rad = heading(spiral, s_m)};
}

TEST(CurvatureSpiral, CurvatureVanishesAtBothEndsAndItsRateAndIntegralAgree) {
  const CurvatureSpiral spiral{.a = 3.0, .b = -2.0, .length_m = 2.5};
  // The heading is the curvature's integral (Simpson on the quartic is exact).
  for (double s = 0.0; s <= 2.5; s += 0.5) {
    const double mid = spiral.curvature(s / 2.0);
    EXPECT_NEAR(spiral_pose(spiral, s).theta_rad, s / 6.0 * (spiral.curvature(0.0) + 4.0 * mid + spiral.curvature(s)), 1e-12);
  }
  EXPECT_DOUBLE_EQ(spiral.curvature(0.0), 0.0);
  EXPECT_NEAR(spiral.curvature(spiral.length_m), 0.0, 1e-15);
  for (double s = 0.1; s < 2.5; s += 0.3) {
    const double h = 1e-6;
    EXPECT_NEAR(spiral.curvature_rate(s), (spiral.curvature(s + h) - spiral.curvature(s - h)) / (2.0 * h), 1e-7) << "s " << s;
  }
}

TEST(CurvatureSpiral, PoseMatchesAFineSimpsonIntegration) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> coefficient(-6.0, 6.0);
  std::uniform_real_distribution<double> length(0.1, 5.0);
  for (int trial = 0; trial < 50; ++trial) {
    const CurvatureSpiral spiral{.a = coefficient(rng), .b = coefficient(rng), .length_m = length(rng)};
    const Pose2 fast = spiral_pose(spiral, spiral.length_m);
    const Pose2 reference = simpson_pose(spiral, spiral.length_m, 4000);
    EXPECT_NEAR(fast.x_m, reference.x_m, 1e-10) << "trial " << trial;
    EXPECT_NEAR(fast.y_m, reference.y_m, 1e-10) << "trial " << trial;
    EXPECT_NEAR(fast.theta_rad, reference.theta_rad, 1e-10) << "trial " << trial;
    // The sampled poses end where the single integration does.
    const std::vector<Pose2> poses = spiral_poses(spiral, 37);
    ASSERT_EQ(poses.size(), 38u);
    EXPECT_NEAR(poses.back().x_m, fast.x_m, 1e-12);
    EXPECT_NEAR(poses.back().y_m, fast.y_m, 1e-12);
    EXPECT_NEAR(poses[20].x_m, spiral_pose(spiral, spiral.length_m * 20 / 37).x_m, 1e-12);
  }
}

TEST(CurvatureSpiral, SolvesReachableGoalsToTheirPose) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> forward(0.5, 4.0);
  std::uniform_real_distribution<double> side(-1.5, 1.5);
  std::uniform_real_distribution<double> turn(-std::numbers::pi / 2.0, std::numbers::pi / 2.0);
  int solved = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const Pose2 goal{.x_m = forward(rng), .y_m = side(rng), .theta_rad = turn(rng)};
    const SpiralSolve solve = solve_spiral(goal);
    if (solve.status != SpiralStatus::kSolved) continue;
    ++solved;
    const Pose2 end = simpson_pose(solve.spiral, solve.spiral.length_m, 4000);
    EXPECT_NEAR(end.x_m, goal.x_m, 1e-8) << "trial " << trial;
    EXPECT_NEAR(end.y_m, goal.y_m, 1e-8) << "trial " << trial;
    EXPECT_NEAR(end.theta_rad, goal.theta_rad, 1e-8) << "trial " << trial;
    EXPECT_GE(solve.spiral.length_m, std::hypot(goal.x_m, goal.y_m) - 1e-12);
  }
  // Goals whose heading turns against their offset need an S-curve, which two parameters of shape
  // cannot always give; most goals are reached.
  EXPECT_GE(solved, 150);
}

TEST(CurvatureSpiral, AStraightGoalIsAStraightLine) {
  const SpiralSolve solve = solve_spiral({.x_m = 2.0, .y_m = 0.0, .theta_rad = 0.0});
  ASSERT_EQ(solve.status, SpiralStatus::kSolved);
  EXPECT_NEAR(solve.spiral.length_m, 2.0, 1e-9);
  EXPECT_NEAR(solve.spiral.a, 0.0, 1e-7);
  EXPECT_NEAR(solve.spiral.b, 0.0, 1e-7);
}

TEST(CurvatureSpiral, GoalsOutOfReachAreNotConverged) {
  EXPECT_EQ(solve_spiral({.x_m = -1.0, .y_m = 0.0, .theta_rad = 0.0}).status, SpiralStatus::kNotConverged);  // behind
  EXPECT_EQ(solve_spiral({.x_m = 0.0, .y_m = 0.0, .theta_rad = 0.0}).status, SpiralStatus::kNotConverged);   // no chord
  EXPECT_EQ(solve_spiral({.x_m = 1.0, .y_m = 0.0, .theta_rad = 2.5}).status, SpiralStatus::kNotConverged);   // > quarter turn
  EXPECT_EQ(solve_spiral({.x_m = std::nan(""), .y_m = 0.0, .theta_rad = 0.0}).status, SpiralStatus::kNotConverged);
}

}  // namespace
}  // namespace apple::nav
