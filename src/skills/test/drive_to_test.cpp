// DriveToSkill with the real planning chain (lattice, smoother, MPC) on a kinematic truck in a
// walled hall with a block in the middle: it arrives at seeded goals; it ends at once inside a
// given goal region; it backs out of the planner's clearance before planning; a goal inside an
// obstacle fails with the planner's status in a bounded number of ticks.

#include "apple/skills/drive_to.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "apple/nav/footprint.hpp"
#include "apple/nav/lattice.hpp"
#include "kinematic_truck.hpp"

namespace apple::skills {
namespace {

using testing::KinematicTruck;
using testing::run_skill;

constexpr double kClearance_m = 0.1;

// A 20 x 14 m hall (origin at its south-west corner) walled, with a 2 x 4 m block in its middle,
// the walls and the block grown by the clearance.
DrivePlanner hall_planner() {
  const nav::Footprint footprint = nav::unloaded_footprint();
  nav::PrimitiveSet set = nav::generate_primitives({}, {}, {}, {footprint});
  const double cell = set.collision_cell_m();
  nav::CollisionGrid grid{.cell_m = cell, .origin_m = {0.0, 0.0}, .width = static_cast<int>(std::lround(20.0 / cell)),
                          .height = static_cast<int>(std::lround(14.0 / cell)), .blocked = {}};
  grid.blocked.assign(static_cast<std::size_t>(grid.width * grid.height), 0);
  const int wall = static_cast<int>(std::ceil(kClearance_m / cell));
  for (int y = 0; y < grid.height; ++y) {
    for (int x = 0; x < grid.width; ++x) {
      if (x < wall || y < wall || x >= grid.width - wall || y >= grid.height - wall) grid.blocked[static_cast<std::size_t>(x + grid.width * y)] = 1;
    }
  }
  nav::block_rectangle(grid, {10.0, 7.0, 0.0}, Eigen::Vector2d(1.0 + kClearance_m, 2.0 + kClearance_m));
  return DrivePlanner(std::move(set), std::move(grid), footprint, {}, {}, {.clearance_m = kClearance_m, .plan_budget_s = 0.3});
}

TEST(DriveToSkill, ArrivesAtSeededGoalsAroundTheBlock) {
  DrivePlanner planner = hall_planner();
  runtime::JobRunner jobs(runtime::JobMode::kDeterministic);
  const DriveToConfig config;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> y(3.0, 11.0), theta(-0.5, 0.5);
  for (int trial = 0; trial < 4; ++trial) {
    KinematicTruck truck;
    const bool east = trial % 2 == 0;
    truck.pose = {east ? 4.0 : 16.0, y(rng), (east ? 0.0 : std::numbers::pi) + theta(rng)};
    const Pose2 goal{east ? 16.0 : 4.0, y(rng), (east ? 0.0 : std::numbers::pi) + theta(rng)};
    DriveToSkill skill(planner, jobs, truck.geometry, truck.limits, config);
    skill.start(goal);
    ASSERT_EQ(run_skill(skill, truck, jobs, 120.0), SkillStatus::kSucceeded) << "trial " << trial << ": " << skill.result().reason;
    EXPECT_EQ(skill.result().end, nav::TrackStatus::kArrived);
    EXPECT_GE(skill.result().drives, 1);
    // The smoothed path ends on the goal; the tracker stops within its tolerance of the path's end.
    const Pose2 error = relative_pose(goal, truck.pose);
    EXPECT_LT(std::hypot(error.x_m, error.y_m), config.mpc.goal_tolerance_m + 0.01) << "trial " << trial;
    EXPECT_NEAR(truck.driving.speed_m_s, 0.0, 1e-9);
  }
}

TEST(DriveToSkill, InsideTheGoalRegionItSucceedsWithoutDriving) {
  DrivePlanner planner = hall_planner();
  runtime::JobRunner jobs(runtime::JobMode::kDeterministic);
  KinematicTruck truck;
  // 2 m ahead of the goal, near its line.
  truck.pose = {8.0, 3.1, 0.05};
  const Pose2 goal{6.0, 3.0, 0.0};
  const GoalRegion region{.lateral_m = 0.2, .heading_rad = 0.1, .behind_m = 0.2};
  DriveToSkill skill(planner, jobs, truck.geometry, truck.limits);
  skill.start(goal, region);
  EXPECT_EQ(run_skill(skill, truck, jobs, 1.0), SkillStatus::kSucceeded);
  EXPECT_EQ(skill.result().drives, 0);
  EXPECT_EQ(truck.pose.x_m, 8.0);
  // Behind the goal by more than behind_m, off its line, or turned: outside.
  EXPECT_FALSE(region.contains(goal, {5.7, 3.0, 0.0}));
  EXPECT_FALSE(region.contains(goal, {8.0, 3.3, 0.0}));
  EXPECT_FALSE(region.contains(goal, {8.0, 3.0, -0.2}));
}

TEST(DriveToSkill, BacksOutOfTheClearanceBeforePlanning) {
  DrivePlanner planner = hall_planner();
  runtime::JobRunner jobs(runtime::JobMode::kDeterministic);
  KinematicTruck truck;
  // Heading west towards the block, its steer wheel end 5 cm inside the block's clearance.
  const nav::Footprint footprint = nav::unloaded_footprint();
  double front = 0.0;
  for (const nav::Rectangle& part : footprint.parts) front = std::max(front, part.x_max_m);
  truck.pose = {11.0 + kClearance_m - 0.05 + front, 7.0, std::numbers::pi};
  ASSERT_FALSE(planner.free(truck.pose));
  DriveToSkill skill(planner, jobs, truck.geometry, truck.limits);
  skill.start({16.0, 11.0, 0.0});
  EXPECT_EQ(run_skill(skill, truck, jobs, 120.0), SkillStatus::kSucceeded) << skill.result().reason;
  EXPECT_TRUE(skill.result().backed_off);
}

TEST(DriveToSkill, BrakesForWhatBlocksItsPathAndPlansRoundIt) {
  DrivePlanner planner = hall_planner();
  runtime::JobRunner jobs(runtime::JobMode::kDeterministic);
  KinematicTruck truck;
  truck.pose = {3.0, 3.0, 0.0};
  const Pose2 goal{17.0, 3.0, 0.0};
  DriveToSkill skill(planner, jobs, truck.geometry, truck.limits);
  skill.start(goal);
  // Once it drives, a pallet is reported across its path 4 m ahead.
  const Eigen::Vector2d pallet_half(0.4, 0.6);
  nav::CollisionGrid contact = planner.grid();
  std::fill(contact.blocked.begin(), contact.blocked.end(), 0);
  bool placed = false, touched = false;
  SkillStatus status = SkillStatus::kRunning;
  for (int tick = 0; tick < 6000 && status == SkillStatus::kRunning; ++tick) {
    const TruckSkillOutput& out = skill.tick(truck.input());
    (void)jobs.run_pending();
    status = out.status;
    if (!placed && skill.tracking() && skill.last_command().progress_m > 1.0) {
      const nav::TimedPath& path = skill.tracker().path();
      const Pose2 at = path.at_time(path.time_at(skill.last_command().progress_m + 4.0)).pose;
      planner.block(at, pallet_half);
      nav::block_rectangle(contact, at, pallet_half);
      placed = true;
    }
    truck.apply(out, 0.02);
    touched = touched || nav::footprint_blocked(contact, planner.footprint(), truck.pose);
  }
  ASSERT_TRUE(placed);
  EXPECT_EQ(status, SkillStatus::kSucceeded) << skill.result().reason;
  EXPECT_GE(skill.result().replans, 1);
  EXPECT_FALSE(touched) << "it stopped before the pallet and drove round it";
  EXPECT_LT(std::hypot(truck.pose.x_m - goal.x_m, truck.pose.y_m - goal.y_m), 0.05);
}

TEST(DriveToSkill, AGoalInsideTheBlockFailsWithThePlannersStatus) {
  DrivePlanner planner = hall_planner();
  runtime::JobRunner jobs(runtime::JobMode::kDeterministic);
  KinematicTruck truck;
  truck.pose = {4.0, 3.0, 0.0};
  DriveToSkill skill(planner, jobs, truck.geometry, truck.limits);
  skill.start({10.0, 7.0, 0.0});
  EXPECT_EQ(run_skill(skill, truck, jobs, 1.0), SkillStatus::kFailed);
  EXPECT_EQ(skill.result().plan, nav::PlanStatus::kGoalBlocked);
  EXPECT_NE(skill.result().reason.find("goal_blocked"), std::string::npos) << skill.result().reason;
  EXPECT_EQ(skill.result().drives, 0);
}

TEST(DriveToSkill, ANonFiniteGoalFailsAndTheTruckStaysStopped) {
  DrivePlanner planner = hall_planner();
  runtime::JobRunner jobs(runtime::JobMode::kDeterministic);
  KinematicTruck truck;
  truck.pose = {4.0, 3.0, 0.0};
  DriveToSkill skill(planner, jobs, truck.geometry, truck.limits);
  skill.start({std::nan(""), 7.0, 0.0});
  EXPECT_EQ(run_skill(skill, truck, jobs, 1.0), SkillStatus::kFailed);
  EXPECT_EQ(skill.result().plan, nav::PlanStatus::kNotFinite);
  EXPECT_EQ(truck.driving.speed_m_s, 0.0);
}

}  // namespace
}  // namespace apple::skills
