#pragma once
// The contract of interfaces::DepthCamera (apple/interfaces/depth_camera.hpp) as GoogleTest checks written against the interface
// only, so every adapter's test calls the same function: sim::World's drivers in
// src/sim/test/driver_contract_test.cpp, a hardware adapter's on the robot. `advance(seconds)` lets
// time pass (World::step_for in simulation, a sleep on the robot). Header-only; link GTest.

#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <functional>

#include "apple/interfaces/depth_camera.hpp"
#include "apple/testing/advance.hpp"

namespace apple::testing {

inline void check_depth_camera_contract(interfaces::DepthCamera& camera, const Advance& advance) {
  const interfaces::DepthCameraInfo info = camera.info();
  interfaces::DepthFrame first, second;
  ASSERT_EQ(camera.capture(first), interfaces::DepthCameraStatus::kOk);
  advance(0.05);
  ASSERT_EQ(camera.capture(second), interfaces::DepthCameraStatus::kOk);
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

}  // namespace apple::testing
