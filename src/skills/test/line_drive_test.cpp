// LineDriveSkill on a kinematic truck: it ends on its line's end from seeded offsets, forwards and
// backwards, on either frame; it gives up with a reason when the truck cannot move or the pose is
// not finite.

#include "apple/skills/line_drive.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "kinematic_truck.hpp"

namespace apple::skills {
namespace {

using testing::KinematicTruck;
using testing::run_skill;

TEST(LineDriveSkill, EndsOnItsLineFromSeededOffsetsForwardsAndBackwards) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> lateral(-0.2, 0.2), heading(-0.15, 0.15), length(2.0, 4.0);
  runtime::JobRunner jobs(runtime::JobMode::kDeterministic);
  for (int trial = 0; trial < 20; ++trial) {
    const bool forwards = trial % 2 == 0;
    KinematicTruck truck;
    truck.pose = {0.0, lateral(rng), heading(rng)};
    const Pose2 end{(forwards ? 1.0 : -1.0) * length(rng), 0.0, 0.0};
    LineDriveSkill skill(truck.geometry);
    skill.start(end, forwards, trial % 4 < 2 ? LineFrame::kMap : LineFrame::kOdometry, {});
    ASSERT_EQ(run_skill(skill, truck, jobs, 60.0), SkillStatus::kSucceeded) << "trial " << trial << ": " << skill.event();
    EXPECT_TRUE(skill.arrived());
    const Pose2 error = relative_pose(end, truck.pose);
    const LineDriveConfig config;
    // Stopped at the end (the stop's ramp may carry it a little past the tolerance), on the line.
    EXPECT_LT(std::abs(error.x_m), 3.0 * config.line.stop_tolerance_m) << "trial " << trial;
    EXPECT_LT(std::abs(error.y_m), 0.02) << "trial " << trial;
    EXPECT_LT(std::abs(error.theta_rad), 0.05) << "trial " << trial;
    EXPECT_NEAR(truck.driving.speed_m_s, 0.0, 1e-9) << "trial " << trial;
  }
}

TEST(LineDriveSkill, GivesUpAfterItsTimeoutWhenTheTruckDoesNotMove) {
  runtime::JobRunner jobs(runtime::JobMode::kDeterministic);
  KinematicTruck truck;
  truck.stuck = true;
  LineDriveSkill skill(truck.geometry);
  LineDriveConfig config;
  config.timeout_s = 5.0;
  skill.start({2.0, 0.0, 0.0}, true, LineFrame::kMap, config);
  EXPECT_EQ(run_skill(skill, truck, jobs, 10.0), SkillStatus::kFailed);
  EXPECT_FALSE(skill.arrived());
  EXPECT_NE(skill.event().find("gave up after 5 s, 2.00 m short"), std::string::npos) << skill.event();
  EXPECT_GE(truck.now_s, 5.0);
}

TEST(LineDriveSkill, ANonFiniteEndStopsTheTruckAndFails) {
  runtime::JobRunner jobs(runtime::JobMode::kDeterministic);
  KinematicTruck truck;
  LineDriveSkill skill(truck.geometry);
  skill.start({std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0}, true, LineFrame::kMap, {});
  EXPECT_EQ(run_skill(skill, truck, jobs, 5.0), SkillStatus::kFailed);
  EXPECT_NE(skill.event().find("not finite"), std::string::npos) << skill.event();
  EXPECT_EQ(truck.driving.speed_m_s, 0.0);
}

TEST(LineDriveSkill, NotStartedItFails) {
  KinematicTruck truck;
  LineDriveSkill skill(truck.geometry);
  EXPECT_EQ(skill.tick(truck.input()).status, SkillStatus::kFailed);
}

}  // namespace
}  // namespace apple::skills
