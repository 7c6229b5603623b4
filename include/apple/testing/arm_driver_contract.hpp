#pragma once
// The contract of interfaces::ArmDriver (apple/interfaces/arm_driver.hpp) as GoogleTest checks written against the interface
// only, so every adapter's test calls the same function: sim::World's drivers in
// src/sim/test/driver_contract_test.cpp, a hardware adapter's on the robot. `advance(seconds)` lets
// time pass (World::step_for in simulation, a sleep on the robot). Header-only; link GTest.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>

#include "apple/interfaces/arm_driver.hpp"
#include "apple/testing/advance.hpp"

namespace apple::testing {

inline void check_arm_driver_contract(interfaces::ArmDriver& arm, const Advance& advance) {
  const int n = arm.dof();
  ASSERT_GT(arm.period_s(), 0.0);
  ASSERT_LE(arm.period_s(), 0.01);
  interfaces::ArmState start;
  ASSERT_EQ(arm.read(start), interfaces::ArmStatus::kOk);
  ASSERT_EQ(start.q.size(), n);
  const JointVector lower = arm.lower_limits(), upper = arm.upper_limits(), vmax = arm.velocity_limits();
  ASSERT_TRUE((vmax.array() > 0.0).all());

  // Invalid commands are rejected and change nothing.
  interfaces::ArmCommand bad{.mode = interfaces::ArmCommandMode::kPosition, .q = JointVector::Zero(n - 1), .qd = {}};
  EXPECT_EQ(arm.command(bad), interfaces::ArmStatus::kWrongSize);
  bad.q = start.q;
  bad.q[0] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(arm.command(bad), interfaces::ArmStatus::kNotFinite);
  bad.q = start.q;
  bad.q[1] = upper[1] + 0.1;
  EXPECT_EQ(arm.command(bad), interfaces::ArmStatus::kPositionLimit);
  interfaces::ArmCommand too_fast{.mode = interfaces::ArmCommandMode::kVelocity, .q = {}, .qd = JointVector::Zero(n)};
  too_fast.qd[2] = 1.5 * vmax[2];
  EXPECT_EQ(arm.command(too_fast), interfaces::ArmStatus::kVelocityLimit);
  advance(0.2);
  interfaces::ArmState held;
  ASSERT_EQ(arm.read(held), interfaces::ArmStatus::kOk);
  EXPECT_GE(held.stamp_s, start.stamp_s);
  EXPECT_LT((held.q - start.q).cwiseAbs().maxCoeff(), 0.01) << "a rejected command moved the arm";

  // A position command is reached and held.
  JointVector target = held.q;
  for (int j = 0; j < n; ++j) target[j] = std::clamp(target[j] + (j % 2 == 0 ? 0.1 : -0.1), lower[j], upper[j]);
  ASSERT_EQ(arm.command({.mode = interfaces::ArmCommandMode::kPosition, .q = target, .qd = {}}), interfaces::ArmStatus::kOk);
  advance(1.5);
  interfaces::ArmState reached;
  ASSERT_EQ(arm.read(reached), interfaces::ArmStatus::kOk);
  EXPECT_LT((reached.q - target).cwiseAbs().maxCoeff(), 0.005);

  // A velocity command moves each joint in its direction; zero velocity then holds.
  JointVector qd(n);
  for (int j = 0; j < n; ++j) qd[j] = (j % 2 == 0 ? -0.2 : 0.2) * vmax[j];
  ASSERT_EQ(arm.command({.mode = interfaces::ArmCommandMode::kVelocity, .q = {}, .qd = qd}), interfaces::ArmStatus::kOk);
  advance(0.5);
  interfaces::ArmState moved;
  ASSERT_EQ(arm.read(moved), interfaces::ArmStatus::kOk);
  for (int j = 0; j < n; ++j) EXPECT_GT((moved.q[j] - reached.q[j]) * qd[j], 0.0) << "joint " << j;
  ASSERT_EQ(arm.command({.mode = interfaces::ArmCommandMode::kVelocity, .q = {}, .qd = JointVector::Zero(n)}),
            interfaces::ArmStatus::kOk);
  advance(0.5);
  interfaces::ArmState a, b;
  ASSERT_EQ(arm.read(a), interfaces::ArmStatus::kOk);
  advance(0.5);
  ASSERT_EQ(arm.read(b), interfaces::ArmStatus::kOk);
  EXPECT_LT((a.q - b.q).cwiseAbs().maxCoeff(), 1e-3);
  EXPECT_GT(b.stamp_s, a.stamp_s);
}

}  // namespace apple::testing
