// The Velvet Fingers 2 model: closing, underactuated wrapping, motor currents, holding a bottle
// while the arm moves at its velocity limits, slipping without holding current, belt pull-in.

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>

#include "apple/sim/world.hpp"
#include "test_scenarios.hpp"

namespace apple::sim {
namespace {

constexpr double kHoldingCurrent_mA = 1200.0;
constexpr double kContactCurrent_mA = 400.0;

Scenario bottle_scenario() {
  return testing::small_scenario("objects:\n  - {name: bottle, type: bottle, position: [3.0, 3.0, 0.0]}\n");
}

// Keeps the bottle at palm-frame x = 0.121 + a (between the fingers, axis along the palm z) for
// `seconds` while the gripper closes with `command`, then lets it go.
void close_on_bottle(World& world, double a, const interfaces::GripperCommand& command, double seconds = 0.4) {
  ASSERT_EQ(world.gripper().command(command), interfaces::GripperStatus::kOk);
  const long steps = std::lround(seconds / world.timestep_s());
  for (long i = 0; i < steps; ++i) {
    Eigen::Isometry3d T_palm_bottle = Eigen::Isometry3d::Identity();
    T_palm_bottle.translation() = Eigen::Vector3d(0.121 + a, 0.0, 0.0);
    world.set_free_body_pose("bottle", world.T_world_body("palm") * T_palm_bottle);
    world.step();
  }
}

Eigen::Vector3d bottle_in_palm(const World& world) {
  return (world.T_world_body("palm").inverse() * world.T_world_body("bottle")).translation();
}

interfaces::GripperCommand current(double mA) {
  return {.mode = interfaces::OpeningMode::kCurrent, .opening_current_mA = mA, .opening_rad = 0.0, .belt_velocity_mm_s = {}};
}

// Each joint's velocity follows v_max sin(2 pi t / T_j), T_j = 1.6 to 2.8 s: every joint reaches its
// velocity limit, with accelerations up to 5.8 rad/s^2.
void move_arm_at_velocity_limits(World& world, double seconds) {
  const JointVector v_max = world.arm().velocity_limits();
  const long steps = std::lround(seconds / world.timestep_s());
  for (long i = 0; i < steps; ++i) {
    const double t = static_cast<double>(i) * world.timestep_s();
    JointVector qd(7);
    for (int j = 0; j < 7; ++j) qd[j] = v_max[j] * std::sin(2.0 * 3.141592653589793 * t / (1.6 + 0.2 * j));
    ASSERT_EQ(world.arm().command({.mode = interfaces::ArmCommandMode::kVelocity, .q = {}, .qd = qd}), interfaces::ArmStatus::kOk);
    world.step();
  }
}

TEST(Gripper, EmptyGripperClosesFullyAndDrawsLittleCurrentWhileMoving) {
  World world(testing::small_scenario());
  ASSERT_EQ(world.gripper().command(current(kContactCurrent_mA)), interfaces::GripperStatus::kOk);
  world.step_for(0.05);
  interfaces::GripperState state;
  ASSERT_EQ(world.gripper().read(state), interfaces::GripperStatus::kOk);
  const double moving_current = state.opening_current_mA;
  world.step_for(1.0);
  ASSERT_EQ(world.gripper().read(state), interfaces::GripperStatus::kOk);
  EXPECT_GT(state.opening_rad, 1.5);
  EXPECT_NEAR(state.proximal_rad[0], state.proximal_rad[1], 1e-3);
  // Back-EMF: while the fingers swing freely the current stays below the set-point; at the stop it
  // reaches it (what makes the LT contact threshold meaningful).
  EXPECT_LT(moving_current, kContactCurrent_mA);
  EXPECT_NEAR(state.opening_current_mA, kContactCurrent_mA, 1.0);
}

TEST(Gripper, DistalPhalangesWrapOnlyOnceTheProximalOnesAreBlocked) {
  World world(bottle_scenario());
  close_on_bottle(world, 0.05, current(300.0));
  interfaces::GripperState low;
  ASSERT_EQ(world.gripper().read(low), interfaces::GripperStatus::kOk);
  EXPECT_LT(low.opening_rad, 1.2);                 // stopped by the bottle
  EXPECT_LT(std::abs(low.distal_rad[0]), 0.02);    // 300 mA: below the distal spring's preload
  close_on_bottle(world, 0.05, current(kHoldingCurrent_mA));
  interfaces::GripperState high;
  ASSERT_EQ(world.gripper().read(high), interfaces::GripperStatus::kOk);
  EXPECT_GT(high.distal_rad[0], 0.05);              // wrapped around the bottle
  EXPECT_GT(high.distal_rad[1], 0.05);
}

TEST(Gripper, BottleHeldWithHoldingCurrentStaysInHandAtArmVelocityLimits) {
  World world(bottle_scenario());
  close_on_bottle(world, 0.05, current(kHoldingCurrent_mA));
  const Eigen::Vector3d before = bottle_in_palm(world);
  move_arm_at_velocity_limits(world, 2.0);
  const Eigen::Vector3d after = bottle_in_palm(world);
  std::cout << "bottle moved " << (after - before).norm() * 1e3 << " mm in the palm frame\n";
  // Still grasped: it shifts by at most a few centimetres (the belt bristles and pad compliance) and
  // stays between the fingers.
  EXPECT_LT((after - before).norm(), 0.025);
  EXPECT_LT(std::abs(after.y()), 0.01);
  EXPECT_GT(after.x(), 0.121);
  EXPECT_LT(after.x(), 0.121 + 0.1);
}

TEST(Gripper, BottleSlipsOutWithoutHoldingCurrent) {
  World world(bottle_scenario());
  close_on_bottle(world, 0.05, current(0.0));
  const Eigen::Vector3d before = bottle_in_palm(world);
  move_arm_at_velocity_limits(world, 1.0);
  const Eigen::Vector3d after = bottle_in_palm(world);
  EXPECT_GT((after - before).norm(), 0.1);
}

TEST(Gripper, BeltPullInMovesABottleFromTheFingertipsTowardsThePalm) {
  // Held at the fingertips with the holding current (at the contact current alone a fingertip grasp
  // cannot carry the bottle's weight and it drops), the belts draw it in towards the palm.
  World world(bottle_scenario());
  close_on_bottle(world, 0.115, current(kHoldingCurrent_mA));
  const Eigen::Vector3d before = bottle_in_palm(world);
  interfaces::GripperCommand pull = current(kHoldingCurrent_mA);
  pull.belt_velocity_mm_s = {60.0, 60.0, 60.0, 60.0};
  ASSERT_EQ(world.gripper().command(pull), interfaces::GripperStatus::kOk);
  interfaces::GripperState state;
  double max_belt_current_mA = 0.0;
  const long steps = std::lround(1.0 / world.timestep_s());  // 1 s of pulling
  for (long i = 0; i < steps; ++i) {
    world.step();
    ASSERT_EQ(world.gripper().read(state), interfaces::GripperStatus::kOk);
    for (double c : state.belt_current_mA) max_belt_current_mA = std::max(max_belt_current_mA, c);
  }
  const Eigen::Vector3d after = bottle_in_palm(world);
  std::cout << "bottle in palm (" << before.transpose() << ") -> (" << after.transpose() << ") m, belts "
            << state.belt_position_mm[0] << " mm\n";
  EXPECT_LT(after.x(), before.x() - 0.03);   // pulled towards the palm
  EXPECT_GT(after.x(), 0.121 + 0.02);        // and still in front of it
  EXPECT_LT((after - before).tail<2>().norm(), 0.01);  // still in hand: neither dropped nor pushed aside
  EXPECT_GT(state.belt_position_mm[1], 10.0);
  EXPECT_GT(max_belt_current_mA, 100.0);  // the belts pull a load: more than their running friction
}

TEST(Gripper, FreeBeltsIntegrateTheirVelocity) {
  World world(testing::small_scenario());
  interfaces::GripperCommand command = current(0.0);
  command.belt_velocity_mm_s = {10.0, -20.0, 30.0, 0.0};
  ASSERT_EQ(world.gripper().command(command), interfaces::GripperStatus::kOk);
  world.step_for(1.0);
  interfaces::GripperState state;
  ASSERT_EQ(world.gripper().read(state), interfaces::GripperStatus::kOk);
  EXPECT_NEAR(state.belt_position_mm[0], 10.0, 0.1);
  EXPECT_NEAR(state.belt_position_mm[1], -20.0, 0.1);
  EXPECT_NEAR(state.belt_position_mm[2], 30.0, 0.1);
  EXPECT_NEAR(state.belt_position_mm[3], 0.0, 1e-12);
}

}  // namespace
}  // namespace apple::sim
