#include "apple/perception/geometry2d.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <numbers>
#include <random>

namespace apple::perception {
namespace {

// The oracle: the smallest axis-aligned box over rotations swept in 0.005 deg steps.
double brute_force_min_area(const std::vector<Vec2>& points) {
  double best = 1e18;
  for (int k = 0; k < 18000; ++k) {
    const double a = k * (std::numbers::pi / 2) / 18000.0;
    const Vec2 u(std::cos(a), std::sin(a)), v(-std::sin(a), std::cos(a));
    double u0 = 1e18, u1 = -1e18, v0 = 1e18, v1 = -1e18;
    for (const Vec2& p : points) {
      u0 = std::min(u0, p.dot(u));
      u1 = std::max(u1, p.dot(u));
      v0 = std::min(v0, p.dot(v));
      v1 = std::max(v1, p.dot(v));
    }
    best = std::min(best, (u1 - u0) * (v1 - v0));
  }
  return best;
}

std::vector<Vec2> random_points(std::uint64_t seed, int n) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  const double sx = 0.2 + std::abs(g(rng)), sy = 0.2 + std::abs(g(rng)), a = g(rng);
  const Eigen::Rotation2Dd R(a);
  std::vector<Vec2> points;
  for (int i = 0; i < n; ++i) points.push_back(R * Vec2(sx * g(rng), sy * g(rng)) + Vec2(3, -1));
  return points;
}

TEST(ConvexHull, ContainsEveryPointCounterClockwise) {
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    SCOPED_TRACE(::testing::Message() << "seed " << seed);
    const auto points = random_points(seed, 300);
    const auto hull = convex_hull(points);
    ASSERT_GE(hull.size(), 3u);
    for (std::size_t k = 0; k < hull.size(); ++k) {
      const Vec2 e = hull[(k + 1) % hull.size()] - hull[k];
      for (const Vec2& p : points) {
        const Vec2 d = p - hull[k];
        EXPECT_GE(e.x() * d.y() - e.y() * d.x(), -1e-9);
      }
    }
  }
}

TEST(MinAreaRectangle, MatchesBruteForceAngleSweep) {
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    SCOPED_TRACE(::testing::Message() << "seed " << seed);
    const auto points = random_points(seed, 200);
    const Rectangle2 rect = min_area_rectangle(points);
    const double oracle = brute_force_min_area(points);
    EXPECT_LE(rect.area(), oracle * (1.0 + 1e-9));
    EXPECT_GE(rect.area(), oracle * (1.0 - 1e-3));  // the sweep's step bounds its own error
    for (const Vec2& p : points) EXPECT_TRUE(rect.contains(p, 1e-9));
    EXPECT_NEAR(rect.axis_u.norm(), 1.0, 1e-12);
  }
}

TEST(MinAreaRectangle, RecoversARotatedPallet) {
  // Points filling a 1.2 x 0.8 rectangle turned by 30 deg, as a partly seen pallet top would not.
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-0.6, 0.6), v(-0.4, 0.4);
  const Eigen::Rotation2Dd R(std::numbers::pi / 6);
  std::vector<Vec2> points;
  for (int i = 0; i < 20000; ++i) points.push_back(R * Vec2(u(rng), v(rng)) + Vec2(1, 2));
  for (const Vec2& c : {Vec2(0.6, 0.4), Vec2(-0.6, 0.4), Vec2(0.6, -0.4), Vec2(-0.6, -0.4)}) points.push_back(R * c + Vec2(1, 2));
  const Rectangle2 rect = min_area_rectangle(points);
  EXPECT_NEAR(rect.area(), 0.96, 1e-9);
  EXPECT_NEAR(std::abs(rect.axis_u.dot(R * Vec2::UnitX())) + std::abs(rect.axis_u.dot(R * Vec2::UnitY())), 1.0, 1e-9);
  EXPECT_NEAR((rect.center - Vec2(1, 2)).norm(), 0.0, 1e-9);
}

TEST(MinAreaRectangle, DegenerateInputs) {
  EXPECT_THROW((void)min_area_rectangle(std::vector<Vec2>{}), std::invalid_argument);
  EXPECT_DOUBLE_EQ(min_area_rectangle(std::vector<Vec2>{Vec2(1, 1)}).area(), 0.0);
  const auto segment = min_area_rectangle(std::vector<Vec2>{Vec2(0, 0), Vec2(2, 0), Vec2(1, 0)});
  EXPECT_NEAR(segment.half_extents.x(), 1.0, 1e-12);
  EXPECT_NEAR(segment.area(), 0.0, 1e-12);
}

TEST(CircleFit, RecoversAnArcWithNoise) {
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    SCOPED_TRACE(::testing::Message() << "seed " << seed);
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> noise(0.0, 0.001);
    std::uniform_real_distribution<double> angle(0.0, std::numbers::pi * 0.6);  // a one-sided view
    const Vec2 c(0.3, -0.2);
    const double r = 0.035;
    std::vector<Vec2> rim, inside;
    for (int i = 0; i < 400; ++i) {
      const double a = angle(rng);
      rim.push_back(c + (r + noise(rng)) * Vec2(std::cos(a), std::sin(a)));
    }
    for (int i = 0; i < 400; ++i) inside.push_back(c + 0.9 * r * std::sqrt(std::abs(noise(rng)) * 1e3) * Vec2(1, 0) * 0.5);
    const Circle2 algebraic = fit_circle_algebraic(rim);
    const Circle2 geometric = fit_circle_geometric(rim, inside, algebraic);
    EXPECT_NEAR((geometric.center - c).norm(), 0.0, 0.002);
    EXPECT_NEAR(geometric.radius, r, 0.002);
    EXPECT_NEAR(geometric.rms_error, 0.001, 0.0003);
  }
}

TEST(CircleFit, InteriorPointsBoundTheRadiusFromBelow) {
  // Without a rim, the fit grows the circle until it holds the disc.
  std::vector<Vec2> disc;
  for (int i = -10; i <= 10; ++i) {
    for (int j = -10; j <= 10; ++j) {
      if (i * i + j * j <= 100) disc.emplace_back(0.003 * i, 0.003 * j);
    }
  }
  const Circle2 fit = fit_circle_geometric({}, disc, {.center = Vec2::Zero(), .radius = 0.01}, 50);
  EXPECT_NEAR(fit.radius, 0.03, 1e-3);
}

}  // namespace
}  // namespace apple::perception
