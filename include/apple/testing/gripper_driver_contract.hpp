#pragma once
// The contract of interfaces::GripperDriver (apple/interfaces/gripper_driver.hpp) as GoogleTest checks written against the interface
// only, so every adapter's test calls the same function: sim::World's drivers in
// src/sim/test/driver_contract_test.cpp, a hardware adapter's on the robot. `advance(seconds)` lets
// time pass (World::step_for in simulation, a sleep on the robot). Header-only; link GTest.

#include <gtest/gtest.h>

#include <functional>
#include <limits>

#include "apple/interfaces/gripper_driver.hpp"
#include "apple/testing/advance.hpp"

namespace apple::testing {

inline void check_gripper_driver_contract(interfaces::GripperDriver& gripper, const Advance& advance) {
  const interfaces::GripperLimits limits = gripper.limits();
  interfaces::GripperCommand bad{.mode = interfaces::OpeningMode::kCurrent,
                              .opening_current_mA = std::numeric_limits<double>::infinity()};
  EXPECT_EQ(gripper.command(bad), interfaces::GripperStatus::kNotFinite);
  bad.opening_current_mA = limits.opening_current_cap_mA + 1.0;
  EXPECT_EQ(gripper.command(bad), interfaces::GripperStatus::kCurrentAboveCap);
  bad.opening_current_mA = -1.0;
  EXPECT_EQ(gripper.command(bad), interfaces::GripperStatus::kCurrentAboveCap);

  interfaces::GripperState before, closed, open;
  ASSERT_EQ(gripper.read(before), interfaces::GripperStatus::kOk);
  interfaces::GripperCommand close{.mode = interfaces::OpeningMode::kCurrent, .opening_current_mA = 400.0};
  close.belt_velocity_mm_s = {20.0, 20.0, -20.0, 0.0};
  ASSERT_EQ(gripper.command(close), interfaces::GripperStatus::kOk);
  advance(1.0);
  ASSERT_EQ(gripper.read(closed), interfaces::GripperStatus::kOk);
  EXPECT_GT(closed.opening_rad, limits.opening_max_rad - 0.1);
  EXPECT_GT(closed.stamp_s, before.stamp_s);
  EXPECT_NEAR(closed.belt_position_mm[0] - before.belt_position_mm[0], 20.0, 2.0);
  EXPECT_NEAR(closed.belt_position_mm[2] - before.belt_position_mm[2], -20.0, 2.0);
  EXPECT_NEAR(closed.belt_position_mm[3] - before.belt_position_mm[3], 0.0, 0.5);
  for (double c : closed.belt_current_mA) EXPECT_GE(c, 0.0);
  EXPECT_GE(closed.opening_current_mA, 0.0);
  EXPECT_LE(closed.opening_current_mA, limits.opening_current_cap_mA);

  ASSERT_EQ(gripper.command({.mode = interfaces::OpeningMode::kPosition, .opening_current_mA = 400.0, .opening_rad = 0.0}),
            interfaces::GripperStatus::kOk);
  advance(1.0);
  ASSERT_EQ(gripper.read(open), interfaces::GripperStatus::kOk);
  EXPECT_LT(open.opening_rad, 0.05);
}

}  // namespace apple::testing
