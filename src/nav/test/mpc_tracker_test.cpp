// The MPC tracker driving a simulated tricycle along smoothed paths in seeded random halls, with
// the plant's errors (steering offset, wheel radius, understeer) and a localization's noise: it
// arrives, stays on the path within the 3 cm and 1 deg, commands within the limits, and
// meets bad input with its status.

#include "apple/nav/mpc_tracker.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <numbers>
#include <random>
#include <vector>

#include "apple/core/statistics.hpp"
#include "apple/nav/lattice_planner.hpp"
#include "apple/nav/path_smoother.hpp"
#include "apple/nav/tricycle.hpp"
#include "planning_fixtures.hpp"

namespace apple::nav {
namespace {

// The truck as the tracker meets it: commands ramp within the limits; the encoders read the
// steering 4 mrad off and the wheel's distance 0.4 % short; the truck understeers with the
// centripetal acceleration; the pose comes from a localization with 1 cm and 0.1 deg of noise.
struct Plant {
  Pose2 pose;
  DriveCommand state;  // as the encoders read it
  static constexpr double kSteeringOffset_rad = 0.004;
  static constexpr double kRadiusError = 0.004;
  static constexpr double kUndersteer_rad_per_m_s2 = 0.004;

  void step(const DriveCommand& wanted, double dt, const TricycleGeometry& geometry, const TricycleLimits& limits) {
    state = limit_command(state, wanted, dt, geometry, limits);
    const double centripetal = state.speed_m_s * state.speed_m_s * std::tan(state.steering_rad) / geometry.wheelbase_m;
    const double true_steering = state.steering_rad - kSteeringOffset_rad - kUndersteer_rad_per_m_s2 * centripetal;
    const double distance = state.speed_m_s * dt * (1.0 + kRadiusError);
    pose = advance(pose, {.distance_m = distance, .turn_rad = distance * std::tan(true_steering) / geometry.wheelbase_m});
  }
};

struct DriveOutcome {
  TrackStatus status = TrackStatus::kTracking;
  std::vector<double> lateral_m;   // at every tick at normal speed (|v_ref| >= 0.5 m/s)
  std::vector<double> heading_rad;
  double end_error_m = 0.0;
  double max_abs_steering_rad = 0.0;
  double max_speed_m_s = 0.0;
  double min_speed_m_s = 0.0;
  double most_over_profile_m_s = 0.0;  // |command| - |the profile's speed at the progress|
  double worst_lateral_m = 0.0;        // at any speed, as the tracker sees it
  double steering_error_when_rolling_rad = 0.0;  // from the segment's first steering, as each segment starts to roll
};

DriveOutcome drive(const std::vector<PathPoint>& path, std::uint64_t seed, const MpcConfig& config = {}) {
  const TricycleGeometry geometry;
  const TricycleLimits limits;
  MpcTracker tracker(geometry, limits, config);
  tracker.set_path(path);
  Plant plant{.pose = path.front().pose, .state = {0.0, path.front().steering_rad}};
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> position_noise(0.0, 0.01);
  std::normal_distribution<double> heading_noise(0.0, 0.1 * std::numbers::pi / 180.0);
  constexpr double kPlantDt = 0.01;
  constexpr double kControlDt = 0.02;  // 50 Hz
  DriveOutcome out;
  DriveCommand command{0.0, plant.state.steering_rad};
  int rolling_segment = -1;
  const double time_limit = tracker.path().duration_s() + 30.0;
  for (double t = 0.0; t < time_limit; t += kControlDt) {
    const Pose2 estimate{plant.pose.x_m + position_noise(rng), plant.pose.y_m + position_noise(rng), plant.pose.theta_rad + heading_noise(rng)};
    const TrackCommand c = tracker.command(estimate, plant.state, kControlDt);
    out.status = c.status;
    if (c.status != TrackStatus::kTracking) break;
    command = c.drive;
    const double reference_speed = tracker.path().at_time(tracker.path().time_at(c.progress_m)).speed_m_s;
    out.most_over_profile_m_s = std::max(out.most_over_profile_m_s, std::abs(command.speed_m_s) - std::abs(reference_speed));
    out.worst_lateral_m = std::max(out.worst_lateral_m, std::abs(c.lateral_error_m));
    const TimedPath::Segment& seg = tracker.path().segments()[static_cast<std::size_t>(c.segment)];
    if (c.segment != rolling_segment && std::abs(plant.state.speed_m_s) > MpcConfig{}.stopped_m_s) {
      rolling_segment = c.segment;
      const double first = tracker.path().points()[static_cast<std::size_t>(seg.first + 1)].point.steering_rad;
      out.steering_error_when_rolling_rad = std::max(out.steering_error_when_rolling_rad, std::abs(plant.state.steering_rad - first));
    }
    if (std::abs(reference_speed) >= 0.5) {
      // The true pose against the path (the tracker sees only the noisy estimate).
      const TimedPath::Offset e = tracker.path().offset_of(plant.pose, c.progress_m, 0.5, &tracker.path().segments()[static_cast<std::size_t>(c.segment)]);
      out.lateral_m.push_back(std::abs(e.lateral_m));
      out.heading_rad.push_back(std::abs(e.heading_rad));
    }
    out.max_abs_steering_rad = std::max(out.max_abs_steering_rad, std::abs(command.steering_rad));
    out.max_speed_m_s = std::max(out.max_speed_m_s, command.speed_m_s);
    out.min_speed_m_s = std::min(out.min_speed_m_s, command.speed_m_s);
    for (double s = 0.0; s < kControlDt - 1e-9; s += kPlantDt) plant.step(command, kPlantDt, geometry, limits);
  }
  out.end_error_m = std::hypot(plant.pose.x_m - path.back().pose.x_m, plant.pose.y_m - path.back().pose.y_m);
  return out;
}

TEST(MpcTracker, FollowsSmoothedPathsInRandomHallsWithinThreeCentimetresAndOneDegree) {
  const PrimitiveSet& set = primitive_set();
  std::vector<double> lateral;
  std::vector<double> heading;
  int drives = 0;
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    std::mt19937_64 rng(seed);
    const CollisionGrid grid = random_hall(rng, 14);
    LatticePlanner planner(set, grid, {.time_budget_s = 0.2}, costs());
    PathSmoother smoother(grid, unloaded_footprint(), {}, {}, {.time_budget_s = 60.0});
    for (int q = 0; q < 4; ++q) {
      const Pose2 start = free_pose(rng, grid, unloaded_footprint());
      const Pose2 goal = free_pose(rng, grid, unloaded_footprint());
      const PlannedPath plan = planner.plan(start, goal);
      if (plan.status != PlanStatus::kFound) continue;
      const SmoothedPath smoothed = smoother.smooth(path_points(plan, set, grid), start, goal);
      if (smoothed.status != SmoothStatus::kSmoothed) continue;
      SCOPED_TRACE(::testing::Message() << "hall seed " << seed << ", query " << q << ": " << smoothed.length_m << " m");
      const DriveOutcome d = drive(smoothed.points, seed * 100 + static_cast<std::uint64_t>(q));
      ++drives;
      EXPECT_EQ(d.status, TrackStatus::kArrived) << to_string(d.status);
      EXPECT_LE(d.end_error_m, 0.05);
      EXPECT_LE(d.max_abs_steering_rad, TricycleLimits{}.max_steering_rad);
      EXPECT_LE(d.max_speed_m_s, TricycleLimits{}.max_forward_speed_m_s);
      EXPECT_GE(d.min_speed_m_s, -TricycleLimits{}.max_reverse_speed_m_s);
      // No faster than the profile by more than the margin (and the horizon's first step on it).
      EXPECT_LE(d.most_over_profile_m_s, MpcConfig{}.speed_margin_m_s + 0.05);
      lateral.insert(lateral.end(), d.lateral_m.begin(), d.lateral_m.end());
      heading.insert(heading.end(), d.heading_rad.begin(), d.heading_rad.end());
    }
  }
  ASSERT_GE(drives, 6);
  ASSERT_FALSE(lateral.empty());
  const double lateral_max = *std::max_element(lateral.begin(), lateral.end());
  const double heading_max = *std::max_element(heading.begin(), heading.end());
  std::printf("%d drives, %zu ticks at normal speed: lateral median %.1f mm, p99 %.1f mm, max %.1f mm; heading median %.2f deg, max %.2f deg\n",
              drives, lateral.size(), 1e3 * percentile(lateral, 0.5), 1e3 * percentile(lateral, 0.99), 1e3 * lateral_max,
              percentile(heading, 0.5) * 180.0 / std::numbers::pi, heading_max * 180.0 / std::numbers::pi);
  EXPECT_LE(lateral_max, 0.03);
  EXPECT_LE(heading_max, std::numbers::pi / 180.0);
}

// A path that does not start where the truck stands (a lattice path from the snapped start): the
// truck ends it beside its end, and the tracker says so instead of waiting there.
TEST(MpcTracker, ASharpReverseAfterAShortForwardPieceIsSteeredStandingFirst) {
  // 10 cm forwards, then backwards on a 1.1 rad arc back past the start (a smoothed path's start
  // can look like this): the standing truck projects some way into the reverse segment, and it
  // must still steer to 1.1 rad before it rolls, and then not turn by speeding up.
  const TricycleGeometry geometry;
  std::vector<PathPoint> path{{.pose = {0.0, 0.0, 0.0}, .steering_rad = 0.0, .reverse = false}};
  for (int i = 1; i <= 2; ++i) path.push_back({.pose = advance(path.back().pose, arc_step(0.05, 0.0, geometry)), .steering_rad = 0.0, .reverse = false});
  for (int i = 1; i <= 60; ++i) {
    path.push_back({.pose = advance(path.back().pose, arc_step(-0.05, -1.1, geometry)), .steering_rad = -1.1, .reverse = true});
  }
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    const DriveOutcome d = drive(path, seed);
    EXPECT_EQ(d.status, TrackStatus::kArrived) << "seed " << seed;
    EXPECT_LE(d.steering_error_when_rolling_rad, 0.1) << "seed " << seed;
    EXPECT_LE(d.most_over_profile_m_s, MpcConfig{}.speed_margin_m_s + 0.05) << "seed " << seed;
    EXPECT_LE(d.worst_lateral_m, 0.05) << "seed " << seed;
  }
}

TEST(MpcTracker, AnEndMissedBesideThePathIsReportedNotWaitedFor) {
  const TricycleGeometry geometry;
  const TricycleLimits limits;
  std::vector<PathPoint> line;
  for (int i = 0; i <= 24; ++i) line.push_back({.pose = {-0.05 * i, 0.0, 0.0}, .steering_rad = 0.0, .reverse = true});
  for (const double offset_m : {0.0, 0.08}) {
    MpcTracker tracker(geometry, limits);
    tracker.set_path(line);
    Plant plant{.pose = {0.0, offset_m, 0.0}, .state = {}};
    TrackCommand c;
    for (double t = 0.0; t < 30.0; t += 0.02) {
      c = tracker.command(plant.pose, plant.state, 0.02);
      if (c.status != TrackStatus::kTracking) break;
      plant.step(c.drive, 0.02, geometry, limits);
    }
    const double to_end = std::hypot(plant.pose.x_m - line.back().pose.x_m, plant.pose.y_m - line.back().pose.y_m);
    if (to_end <= MpcConfig{}.goal_tolerance_m) {
      EXPECT_EQ(c.status, TrackStatus::kArrived) << "offset " << offset_m;
    } else {
      EXPECT_EQ(c.status, TrackStatus::kEndMissed) << "offset " << offset_m << ", " << to_end << " m from the end";
    }
    EXPECT_EQ(c.drive.speed_m_s, 0.0);
  }
}

TEST(MpcTracker, BadInputGetsItsStatusAndAStop) {
  MpcTracker tracker({}, {});
  const TrackCommand none = tracker.command({0.0, 0.0, 0.0}, {0.5, 0.0}, 0.02);
  EXPECT_EQ(none.status, TrackStatus::kNoPath);
  EXPECT_EQ(none.drive.speed_m_s, 0.0);
  std::vector<PathPoint> line;
  for (int i = 0; i <= 100; ++i) line.push_back({.pose = {0.05 * i, 0.0, 0.0}, .steering_rad = 0.0, .reverse = false});
  tracker.set_path(line);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(tracker.command({nan, 0.0, 0.0}, {0.0, 0.0}, 0.02).status, TrackStatus::kNotFinite);
  EXPECT_EQ(tracker.command({0.0, 0.0, 0.0}, {nan, 0.0}, 0.02).status, TrackStatus::kNotFinite);
  EXPECT_EQ(tracker.command({0.0, 0.0, 0.0}, {0.0, 0.0}, 0.0).status, TrackStatus::kNotFinite);
  const TrackCommand off = tracker.command({1.0, 0.8, 0.0}, {0.3, 0.0}, 0.02);
  EXPECT_EQ(off.status, TrackStatus::kOffPath);
  EXPECT_EQ(off.drive.speed_m_s, 0.0);
  EXPECT_THROW(tracker.set_path(std::span(line).first(1)), std::invalid_argument);
  EXPECT_THROW(MpcTracker({}, {}, {.steps = 1}), std::invalid_argument);
  EXPECT_THROW(MpcTracker({}, {}, {.lateral_scale_m = 0.0}), std::invalid_argument);
  EXPECT_THROW(MpcTracker({}, {}, {.profile = {.cruise_speed_m_s = -1.0}}), std::invalid_argument);
}

}  // namespace
}  // namespace apple::nav
