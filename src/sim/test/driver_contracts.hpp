#pragma once
// Contract checks of the driver interfaces, written against the interfaces only, so a hardware
// adapter's test can call them too: each takes the driver and `advance(seconds)`, which lets time
// pass (World::step_for in simulation, a sleep on the robot).

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>

#include "apple/gripper/gripper_driver.hpp"
#include "apple/localization/lidar.hpp"
#include "apple/perception/depth_camera.hpp"
#include "apple/robot/arm_driver.hpp"

namespace apple::testing {

using Advance = std::function<void(double seconds)>;

inline void check_arm_driver_contract(robot::ArmDriver& arm, const Advance& advance) {
  const int n = arm.dof();
  ASSERT_GT(arm.period_s(), 0.0);
  ASSERT_LE(arm.period_s(), 0.01);
  robot::ArmState start;
  ASSERT_EQ(arm.read(start), robot::ArmStatus::kOk);
  ASSERT_EQ(start.q.size(), n);
  const robot::JointVector lower = arm.lower_limits(), upper = arm.upper_limits(), vmax = arm.velocity_limits();
  ASSERT_TRUE((vmax.array() > 0.0).all());

  // Invalid commands are rejected and change nothing.
  robot::ArmCommand bad{.mode = robot::ArmCommandMode::kPosition, .q = robot::JointVector::Zero(n - 1), .qd = {}};
  EXPECT_EQ(arm.command(bad), robot::ArmStatus::kWrongSize);
  bad.q = start.q;
  bad.q[0] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(arm.command(bad), robot::ArmStatus::kNotFinite);
  bad.q = start.q;
  bad.q[1] = upper[1] + 0.1;
  EXPECT_EQ(arm.command(bad), robot::ArmStatus::kPositionLimit);
  robot::ArmCommand too_fast{.mode = robot::ArmCommandMode::kVelocity, .q = {}, .qd = robot::JointVector::Zero(n)};
  too_fast.qd[2] = 1.5 * vmax[2];
  EXPECT_EQ(arm.command(too_fast), robot::ArmStatus::kVelocityLimit);
  advance(0.2);
  robot::ArmState held;
  ASSERT_EQ(arm.read(held), robot::ArmStatus::kOk);
  EXPECT_GE(held.stamp_s, start.stamp_s);
  EXPECT_LT((held.q - start.q).cwiseAbs().maxCoeff(), 0.01) << "a rejected command moved the arm";

  // A position command is reached and held.
  robot::JointVector target = held.q;
  for (int j = 0; j < n; ++j) target[j] = std::clamp(target[j] + (j % 2 == 0 ? 0.1 : -0.1), lower[j], upper[j]);
  ASSERT_EQ(arm.command({.mode = robot::ArmCommandMode::kPosition, .q = target, .qd = {}}), robot::ArmStatus::kOk);
  advance(1.5);
  robot::ArmState reached;
  ASSERT_EQ(arm.read(reached), robot::ArmStatus::kOk);
  EXPECT_LT((reached.q - target).cwiseAbs().maxCoeff(), 0.005);

  // A velocity command moves each joint in its direction; zero velocity then holds.
  robot::JointVector qd(n);
  for (int j = 0; j < n; ++j) qd[j] = (j % 2 == 0 ? -0.2 : 0.2) * vmax[j];
  ASSERT_EQ(arm.command({.mode = robot::ArmCommandMode::kVelocity, .q = {}, .qd = qd}), robot::ArmStatus::kOk);
  advance(0.5);
  robot::ArmState moved;
  ASSERT_EQ(arm.read(moved), robot::ArmStatus::kOk);
  for (int j = 0; j < n; ++j) EXPECT_GT((moved.q[j] - reached.q[j]) * qd[j], 0.0) << "joint " << j;
  ASSERT_EQ(arm.command({.mode = robot::ArmCommandMode::kVelocity, .q = {}, .qd = robot::JointVector::Zero(n)}),
            robot::ArmStatus::kOk);
  advance(0.5);
  robot::ArmState a, b;
  ASSERT_EQ(arm.read(a), robot::ArmStatus::kOk);
  advance(0.5);
  ASSERT_EQ(arm.read(b), robot::ArmStatus::kOk);
  EXPECT_LT((a.q - b.q).cwiseAbs().maxCoeff(), 1e-3);
  EXPECT_GT(b.stamp_s, a.stamp_s);
}

inline void check_gripper_driver_contract(gripper::GripperDriver& gripper, const Advance& advance) {
  const gripper::GripperLimits limits = gripper.limits();
  gripper::GripperCommand bad{.mode = gripper::OpeningMode::kCurrent,
                              .opening_current_mA = std::numeric_limits<double>::infinity()};
  EXPECT_EQ(gripper.command(bad), gripper::GripperStatus::kNotFinite);
  bad.opening_current_mA = limits.opening_current_cap_mA + 1.0;
  EXPECT_EQ(gripper.command(bad), gripper::GripperStatus::kCurrentAboveCap);
  bad.opening_current_mA = -1.0;
  EXPECT_EQ(gripper.command(bad), gripper::GripperStatus::kCurrentAboveCap);

  gripper::GripperState before, closed, open;
  ASSERT_EQ(gripper.read(before), gripper::GripperStatus::kOk);
  gripper::GripperCommand close{.mode = gripper::OpeningMode::kCurrent, .opening_current_mA = 400.0};
  close.belt_velocity_mm_s = {20.0, 20.0, -20.0, 0.0};
  ASSERT_EQ(gripper.command(close), gripper::GripperStatus::kOk);
  advance(1.0);
  ASSERT_EQ(gripper.read(closed), gripper::GripperStatus::kOk);
  EXPECT_GT(closed.opening_rad, limits.opening_max_rad - 0.1);
  EXPECT_GT(closed.stamp_s, before.stamp_s);
  EXPECT_NEAR(closed.belt_position_mm[0] - before.belt_position_mm[0], 20.0, 2.0);
  EXPECT_NEAR(closed.belt_position_mm[2] - before.belt_position_mm[2], -20.0, 2.0);
  EXPECT_NEAR(closed.belt_position_mm[3] - before.belt_position_mm[3], 0.0, 0.5);
  for (double c : closed.belt_current_mA) EXPECT_GE(c, 0.0);
  EXPECT_GE(closed.opening_current_mA, 0.0);
  EXPECT_LE(closed.opening_current_mA, limits.opening_current_cap_mA);

  ASSERT_EQ(gripper.command({.mode = gripper::OpeningMode::kPosition, .opening_current_mA = 400.0, .opening_rad = 0.0}),
            gripper::GripperStatus::kOk);
  advance(1.0);
  ASSERT_EQ(gripper.read(open), gripper::GripperStatus::kOk);
  EXPECT_LT(open.opening_rad, 0.05);
}

inline void check_depth_camera_contract(perception::DepthCamera& camera, const Advance& advance) {
  const perception::DepthCameraInfo info = camera.info();
  perception::DepthFrame first, second;
  ASSERT_EQ(camera.capture(first), perception::DepthCameraStatus::kOk);
  advance(0.05);
  ASSERT_EQ(camera.capture(second), perception::DepthCameraStatus::kOk);
  EXPECT_GE(second.stamp_s, first.stamp_s);
  const auto& cloud = second.cloud;
  ASSERT_TRUE(cloud.organized);
  ASSERT_EQ(cloud.width, info.width);
  ASSERT_EQ(cloud.height, info.height);
  EXPECT_NO_THROW(cloud.validate());
  std::size_t finite = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (!cloud.is_finite(i)) continue;
    ++finite;
    const double z = cloud.z[i];
    ASSERT_GE(z, info.min_range_m);
    ASSERT_LE(z, info.max_range_m);
    const double u = info.fx * cloud.x[i] / z + info.cx, v = info.fy * cloud.y[i] / z + info.cy;
    const double col = static_cast<double>(i % cloud.width) + 0.5, row = static_cast<double>(i / cloud.width) + 0.5;
    ASSERT_LT(std::abs(u - col), 1.0);
    ASSERT_LT(std::abs(v - row), 1.0);
  }
  EXPECT_GT(finite, 0U);
  const Eigen::Matrix3d R = second.T_base_camera.linear();
  EXPECT_LT((R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), 1e-9);
  EXPECT_NEAR(R.determinant(), 1.0, 1e-9);
}

inline void check_lidar_contract(localization::Lidar& lidar, const Advance& advance) {
  const localization::LidarInfo info = lidar.info();
  ASSERT_EQ(info.elevation_rad.size(), info.beams);
  for (std::size_t b = 1; b < info.beams; ++b) EXPECT_LT(info.elevation_rad[b], info.elevation_rad[b - 1]);
  localization::LidarScan first, second;
  ASSERT_EQ(lidar.capture(first), localization::LidarStatus::kOk);
  advance(1.0 / info.rate_hz);
  ASSERT_EQ(lidar.capture(second), localization::LidarStatus::kOk);
  EXPECT_GT(second.stamp_s, first.stamp_s);
  ASSERT_EQ(second.range_m.size(), static_cast<std::size_t>(info.beams) * info.azimuth_steps);
  std::size_t returns = 0;
  for (float r : second.range_m) {
    if (std::isnan(r)) continue;
    ++returns;
    ASSERT_GE(r, info.min_range_m);
    ASSERT_LE(r, info.max_range_m);
  }
  EXPECT_GT(returns, 0U);
}

}  // namespace apple::testing
