// The speed profile keeps every limit it names on random paths with cusps, stops at the cusps and
// the end, and its times and reference states agree with its points.

#include "apple/nav/timed_path.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "apple/nav/tricycle.hpp"

namespace apple::nav {
namespace {

// A drivable random path: arcs of random steering (changing at most 0.04 rad per 5 cm), with a
// reversal every few metres.
std::vector<PathPoint> random_path(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::vector<PathPoint> path{{.pose = {0.0, 0.0, 0.3}, .steering_rad = 0.0, .reverse = false}};
  bool reverse = false;
  double steering = 0.0;
  for (int i = 1; i < 400; ++i) {
    if (i % 130 == 0) reverse = !reverse;
    steering = std::clamp(steering + 0.04 * unit(rng), -1.1, 1.1);
    const double d = reverse ? -0.05 : 0.05;
    const Pose2 next = advance(path.back().pose, {.distance_m = d, .turn_rad = d * std::tan(steering) / 1.19});
    path.push_back({.pose = next, .steering_rad = steering, .reverse = reverse});
  }
  return path;
}

TEST(TimedPath, KeepsTheLimitsAndStopsAtCuspsAndTheEnd) {
  const interfaces::TricycleGeometry geometry;
  const interfaces::TricycleLimits limits;
  const SpeedProfileConfig config;
  std::mt19937_64 rng(31);
  for (int trial = 0; trial < 20; ++trial) {
    const std::vector<PathPoint> path = random_path(rng);
    const TimedPath timed(path, geometry, limits, config);
    const auto& p = timed.points();
    ASSERT_EQ(timed.segments().size(), 4u) << "reversals at points 130, 260, 390";
    for (const TimedPath::Segment& seg : timed.segments()) {
      EXPECT_EQ(p[static_cast<std::size_t>(seg.last)].speed_m_s, 0.0) << "a stop at every cusp and at the end";
    }
    const double a = config.acceleration_fraction * limits.max_acceleration_m_s2;
    for (std::size_t i = 0; i < p.size(); ++i) {
      const double v = std::abs(p[i].speed_m_s);
      const bool reverse = p[std::min(i + 1, p.size() - 1)].point.reverse;
      EXPECT_LE(v, (reverse ? config.reverse_speed_m_s : config.cruise_speed_m_s) + 1e-12);
      EXPECT_TRUE(v == 0.0 || (p[i].speed_m_s < 0.0) == reverse) << "point " << i << ": the speed's sign is the direction";
      EXPECT_LE(v * v * std::abs(std::tan(p[i].point.steering_rad)) / geometry.wheelbase_m,
                config.centripetal_fraction * limits.max_centripetal_m_s2 + 1e-9);
      if (i == 0) continue;
      const double ds = p[i].s_m - p[i - 1].s_m;
      const double v0 = std::abs(p[i - 1].speed_m_s);
      EXPECT_LE(std::abs(v * v - v0 * v0), 2.0 * a * ds + 1e-9) << "point " << i;  // a is the most: sharp angles take less
      EXPECT_GT(p[i].t_s, p[i - 1].t_s);
      // The steering rate while driving: the change over the step's time.
      const bool first_of_segment = p[i - 1].speed_m_s == 0.0;
      if (!first_of_segment) {
        EXPECT_LE(std::abs(p[i].point.steering_rad - p[i - 1].point.steering_rad) / (p[i].t_s - p[i - 1].t_s),
                  limits.max_steering_rate_rad_s * 1.01)
            << "point " << i;
      }
      // The turn rate changes within the yaw acceleration limit (the profile's shares of it sum
      // to 0.8, leaving room for the steps between points).
      auto turn_rate = [&](std::size_t k) { return p[k].speed_m_s * std::tan(p[k].point.steering_rad) / geometry.wheelbase_m; };
      EXPECT_LE(std::abs(turn_rate(i) - turn_rate(i - 1)) / (p[i].t_s - p[i - 1].t_s), max_yaw_acceleration_rad_s2(limits, geometry))
          << "point " << i;
      // The reference at a point's time is that point.
      const ReferenceState r = timed.at_time(p[i].t_s);
      EXPECT_NEAR(r.pose.x_m, p[i].point.pose.x_m, 1e-9);
      EXPECT_NEAR(r.speed_m_s, i + 1 == p.size() ? 0.0 : p[i].speed_m_s, 1e-9);
      EXPECT_NEAR(timed.time_at(p[i].s_m), p[i].t_s, 1e-9);
    }
  }
}

TEST(TimedPath, FindsTheFirstBlockedPoseAhead) {
  // A straight path along y = 2 m in an empty 20 x 4 m grid; a box across it from x = 8 m.
  CollisionGrid grid{.cell_m = 0.1, .origin_m = {0.0, 0.0}, .width = 200, .height = 40, .blocked = std::vector<std::uint8_t>(8000, 0)};
  std::vector<PathPoint> line;
  for (int i = 0; i <= 300; ++i) line.push_back({.pose = {1.0 + 0.05 * i, 2.0, 0.0}});
  const TimedPath path(line, {}, {});
  const Footprint truck = unloaded_footprint();
  EXPECT_TRUE(std::isinf(distance_to_blocked(path, 0.0, 20.0, grid, truck)));
  for (int y = 15; y < 25; ++y) {
    for (int x = 80; x < 85; ++x) grid.blocked[static_cast<std::size_t>(x + 200 * y)] = 1;
  }
  // The footprint reaches 1.9 m ahead of the reference point: the first pose touching x = 8 m is
  // at x = 6.1 m, 5.1 m along from the path's start.
  const double d = distance_to_blocked(path, 0.0, 20.0, grid, truck);
  EXPECT_NEAR(d, 5.1, 0.06);
  EXPECT_NEAR(distance_to_blocked(path, 2.0, 20.0, grid, truck), d - 2.0, 1e-9);
  EXPECT_TRUE(std::isinf(distance_to_blocked(path, 0.0, 4.0, grid, truck))) << "beyond the look-ahead";
  EXPECT_EQ(distance_to_blocked(path, 6.0, 20.0, grid, truck), 0.0) << "standing in it";
}

TEST(TimedPath, RefusesBadInput) {
  std::vector<PathPoint> path{{.pose = {0.0, 0.0, 0.0}}, {.pose = {0.05, 0.0, 0.0}}};
  EXPECT_NO_THROW(TimedPath(path, {}, {}));
  EXPECT_THROW(TimedPath(std::span(path).first(1), {}, {}), std::invalid_argument);
  path[1].pose.y_m = std::nan("");
  EXPECT_THROW(TimedPath(path, {}, {}), std::invalid_argument);
  path[1].pose.y_m = 0.0;
  EXPECT_THROW(TimedPath(path, {}, {}, {.acceleration_fraction = 1.5}), std::invalid_argument);
}

}  // namespace
}  // namespace apple::nav
