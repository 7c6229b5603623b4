// The docking's line follower and insertion on the kinematic tricycle (steering rate and
// acceleration limits applied by nav::limit_command): they converge onto the line from seeded
// offsets, stop at its end, reject jumping measurements and refuse to enter a pocket they would
// miss.

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "apple/nav/pallet_docking.hpp"
#include "apple/nav/tricycle.hpp"

namespace apple::nav {
namespace {

constexpr double kDt = 0.02;
const interfaces::TricycleGeometry kGeometry{};
const interfaces::TricycleLimits kLimits{};

// The truck driving `command` for one tick from `state` (its speed and steering).
Pose2 drive(const Pose2& pose, interfaces::DriveCommand& state, const interfaces::DriveCommand& command) {
  state = limit_command(state, command, kDt, kGeometry, kLimits);
  const double wheel_m = state.speed_m_s * kDt / std::cos(state.steering_rad);
  return advance(pose, arc_step(wheel_m, state.steering_rad, kGeometry));
}

TEST(LineFollower, ConvergesOntoTheLineAndStopsAtItsEndBothWays) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> lateral(-0.08, 0.08), heading(-0.06, 0.06), end_heading(-3.0, 3.0);
  for (int trial = 0; trial < 40; ++trial) {
    const bool forwards = trial % 2 == 0;
    const Pose2 end{1.0, -2.0, end_heading(rng)};
    // 2 m before the end, off the line.
    Pose2 pose = compose(end, {forwards ? -2.0 : 2.0, lateral(rng), heading(rng)});
    interfaces::DriveCommand state;
    LineCommand c;
    int ticks = 0;
    double worst_late_lateral_m = 0.0;
    for (; ticks < 5000; ++ticks) {
      c = follow_line(pose, end, forwards, kGeometry, {});
      if (c.status != LineStatus::kFollowing) break;
      if (c.remaining_m < 0.8) worst_late_lateral_m = std::max(worst_late_lateral_m, std::abs(c.lateral_m));
      pose = drive(pose, state, c.drive);
    }
    ASSERT_EQ(c.status, LineStatus::kArrived) << "trial " << trial;
    // After 1.2 m of travel the critically damped error (e0 + (e0' + w e0) s) exp(-w s), w = 4 /m,
    // is below 4.5 mm for the largest start errors; the steering's rate limit delays it a little.
    EXPECT_LT(worst_late_lateral_m, 0.008) << "trial " << trial;
    const Pose2 error = relative_pose(end, pose);
    EXPECT_LT(std::abs(error.x_m), 0.01) << "trial " << trial;
    EXPECT_LT(std::abs(error.y_m), 0.002) << "trial " << trial;
    EXPECT_LT(std::abs(wrap_angle(error.theta_rad)), 0.004) << "trial " << trial;
  }
}

TEST(LineFollower, NonFinitePoseIsAStop) {
  const LineCommand c = follow_line({std::nan(""), 0.0, 0.0}, {}, true, kGeometry, {});
  EXPECT_EQ(c.status, LineStatus::kNotFinite);
  EXPECT_EQ(c.drive.speed_m_s, 0.0);
}

TEST(PalletDocking, DockedAndApproachPosesFollowFromTheGeometry) {
  const DockingGeometry geometry{.backrest_x_m = 1.14, .fork_length_m = 1.34, .pallet_depth_m = 0.8, .pocket_clearance_m = 0.025};
  const DockingConfig config{.approach_gap_m = 0.7, .backrest_gap_m = 0.02};
  const Pose2 pallet{3.0, 1.0, 0.4};  // the forks enter it along 0.4 rad
  const Pose2 docked = docked_pose(pallet, geometry, config);
  const Pose2 centre = relative_pose(docked, pallet);
  EXPECT_NEAR(centre.x_m, 1.14 - 0.02 - 0.4, 1e-12);  // the pallet's face 2 cm short of the backrest
  EXPECT_NEAR(centre.y_m, 0.0, 1e-12);
  EXPECT_NEAR(wrap_angle(docked.theta_rad - 0.4), std::numbers::pi, 1e-12);  // facing away from it
  const Pose2 approach = relative_pose(docked, approach_pose(pallet, geometry, config));
  // The fork tips (backrest - 1.34) 0.7 m in front of the face (pallet centre + 0.4): 2.02 m on.
  EXPECT_NEAR(approach.x_m, 1.34 - 0.02 + 0.7, 1e-12);
  EXPECT_NEAR(approach.y_m, 0.0, 1e-12);
  EXPECT_NEAR(approach.theta_rad, 0.0, 1e-12);
}

TEST(PalletDocking, RejectsJumpsAndBlendsTheRest) {
  PalletDocking docking(kGeometry, {}, {.max_jump_m = 0.2, .max_jump_rad = 0.2, .estimate_gain = 0.5});
  EXPECT_EQ(docking.command({}).status, DockStatus::kNoEstimate);
  EXPECT_TRUE(docking.observe({1.0, 0.0, 0.0}));
  EXPECT_FALSE(docking.observe({1.3, 0.0, 0.0}));    // 0.3 m away
  EXPECT_FALSE(docking.observe({1.0, 0.0, 0.25}));   // 0.25 rad
  EXPECT_FALSE(docking.observe({std::nan(""), 0.0, 0.0}));
  EXPECT_TRUE(docking.observe({1.1, 0.0, 0.1}));
  ASSERT_TRUE(docking.pallet().has_value());
  EXPECT_NEAR(docking.pallet()->x_m, 1.05, 1e-12);
  EXPECT_NEAR(docking.pallet()->theta_rad, 0.05, 1e-12);
  EXPECT_EQ(docking.accepted(), 2);
  EXPECT_EQ(docking.rejected(), 3);
  docking.reset();
  EXPECT_FALSE(docking.pallet().has_value());
}

// From the approach pose with seeded errors, the insertion ends at the docked pose.
TEST(PalletDocking, InsertsFromTheApproachPoseWithItsErrors) {
  const DockingGeometry geometry{};
  const DockingConfig config{};
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> lateral(-0.04, 0.04), heading(-0.03, 0.03), pallet_error(-0.01, 0.01);
  for (int trial = 0; trial < 20; ++trial) {
    const Pose2 pallet{0.0, 0.0, 0.3 * trial};
    PalletDocking docking(kGeometry, geometry, config);
    // A first measurement off by up to 1 cm, then the truth: the estimate moves towards it.
    ASSERT_TRUE(docking.observe({pallet.x_m + pallet_error(rng), pallet.y_m + pallet_error(rng), pallet.theta_rad + pallet_error(rng)}));
    Pose2 pose = compose(approach_pose(pallet, geometry, config), {0.0, lateral(rng), heading(rng)});
    interfaces::DriveCommand state;
    DockCommand c;
    for (int tick = 0; tick < 5000; ++tick) {
      if (tick % 10 == 0) (void)docking.observe(pallet);
      c = docking.command(pose);
      if (c.status != DockStatus::kInserting) break;
      pose = drive(pose, state, c.drive);
    }
    ASSERT_EQ(c.status, DockStatus::kDocked) << "trial " << trial << ", tip offset " << c.tip_offset_m;
    const Pose2 centre = relative_pose(pose, pallet);
    EXPECT_NEAR(centre.x_m, geometry.backrest_x_m - config.backrest_gap_m - 0.5 * geometry.pallet_depth_m, 0.01);
    EXPECT_LT(std::abs(centre.y_m), 0.003) << "trial " << trial;
    EXPECT_LT(std::abs(wrap_angle(centre.theta_rad - std::numbers::pi)), 0.005) << "trial " << trial;
  }
}

TEST(PalletDocking, StopsShortOfAPocketItWouldMiss) {
  const DockingGeometry geometry{};
  DockingConfig config{};
  config.approach_gap_m = 0.1;  // no room to correct 6 cm before the tips reach the face
  PalletDocking docking(kGeometry, geometry, config);
  const Pose2 pallet{};
  ASSERT_TRUE(docking.observe(pallet));
  Pose2 pose = compose(approach_pose(pallet, geometry, config), {0.0, 0.06, 0.0});
  interfaces::DriveCommand state;
  DockCommand c;
  for (int tick = 0; tick < 5000; ++tick) {
    c = docking.command(pose);
    if (c.status != DockStatus::kInserting) break;
    pose = drive(pose, state, c.drive);
  }
  EXPECT_EQ(c.status, DockStatus::kMisaligned);
  EXPECT_GT(std::abs(c.tip_offset_m), geometry.pocket_clearance_m - config.entry_margin_m);
  EXPECT_EQ(c.drive.speed_m_s, 0.0);
  // Stopped before the tips reached the face.
  EXPECT_GT(relative_pose(pose, pallet).x_m, geometry.backrest_x_m - geometry.fork_length_m - 0.5 * geometry.pallet_depth_m - 0.4);
}

TEST(PalletDocking, RejectsBadConfiguration) {
  DockingConfig config;
  config.estimate_gain = 0.0;
  EXPECT_THROW(PalletDocking(kGeometry, {}, config), std::invalid_argument);
  config = {};
  config.line.speed_m_s = -0.1;
  EXPECT_THROW(PalletDocking(kGeometry, {}, config), std::invalid_argument);
  EXPECT_THROW(PalletDocking(kGeometry, {.pallet_depth_m = 0.0}, {}), std::invalid_argument);
}

}  // namespace
}  // namespace apple::nav
