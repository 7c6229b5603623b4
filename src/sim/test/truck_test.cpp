// The simulated truck's physics: it moves as its encoders say when they tell the truth, deviates
// from them as configured when they do not, carries a pallet by friction, leaves it behind when the
// forks are lowered, lifts it without shifting it, and stops at a wall.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "apple/core/se3.hpp"
#include "apple/nav/tricycle.hpp"
#include "apple/sim/world.hpp"
#include "test_scenarios.hpp"

namespace apple::sim {
namespace {

// An open hall: the truck at its centre, nothing within 10 m.
Scenario open_hall(bool half_pallet) {
  const std::string text = "name: open\nseed: 3\n" + testing::robot_block() + "truck: {pose: [0, 0, 0], half_pallet: " +
                           (half_pallet ? "true" : "false") + "}\nhall: {size: [30, 30]}\n";
  return load_scenario(ConfigNode::parse(text, "open.yaml"), testing::kRoot);
}

Pose2 truth(const World& world) { return planar_pose(world.T_world_base()); }

WorldConfig with_truck(const TruckModelConfig& truck) {
  WorldConfig config;
  config.truck = truck;
  return config;
}

// Steps `world` for `seconds`, integrating the encoders into `odometry` every step.
void drive(World& world, nav::WheelOdometry& odometry, double seconds) {
  const auto steps = static_cast<int>(std::lround(seconds / world.timestep_s()));
  interfaces::TruckState state;
  for (int i = 0; i < steps; ++i) {
    world.step();
    ASSERT_EQ(world.truck().read(state), interfaces::TruckStatus::kOk);
    ASSERT_EQ(odometry.update(state.drive_wheel_angle_rad, state.steering_rad), nav::OdometryStatus::kOk);
  }
}

nav::WheelOdometry start_odometry(World& world) {
  interfaces::TruckState state;
  EXPECT_EQ(world.truck().read(state), interfaces::TruckStatus::kOk);
  return {world.truck().info().geometry, truth(world), state.drive_wheel_angle_rad, state.steering_rad};
}

TEST(SimTruck, WithTruthfulEncodersTheOdometryIsTheTruth) {
  for (const std::uint32_t seed : {1U, 2U, 3U}) {
    World world(open_hall(false), with_truck(TruckModelConfig::ideal()));
    nav::WheelOdometry odometry = start_odometry(world);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> speed(-0.5, 1.0), steering(-1.0, 1.0);
    for (int leg = 0; leg < 6; ++leg) {
      ASSERT_EQ(world.truck().command({.speed_m_s = speed(rng), .steering_rad = steering(rng)}), interfaces::TruckStatus::kOk);
      drive(world, odometry, 1.5);
    }
    ASSERT_EQ(world.truck().command({}), interfaces::TruckStatus::kOk);
    drive(world, odometry, 2.0);
    const Pose2 p = truth(world), q = odometry.pose();
    EXPECT_GT(odometry.travelled_m(), 2.0) << "seed " << seed;
    EXPECT_NEAR(p.x_m, q.x_m, 5e-3) << "seed " << seed;
    EXPECT_NEAR(p.y_m, q.y_m, 5e-3) << "seed " << seed;
    EXPECT_NEAR(wrap_angle(p.theta_rad - q.theta_rad), 0.0, 5e-3) << "seed " << seed;
  }
}

// Sharp turns from standing, the steering near its limit, forwards and backwards, beyond what the
// traction gives at the acceleration limit: the fixed axle never slides sideways faster than the
// pose servo's few cm/s of lag. (Clamped one by one, the turn's torque was cut and the sideways
// force that goes with it was not: the truck slid at 2 to 4 m/s while its encoders said it turned.)
TEST(SimTruck, SharpTurnsFromStandingNeverSlideSideways) {
  for (const double steering : {-1.4, 1.3}) {
    for (const double speed : {-0.35, 0.5}) {
      World world(open_hall(false), with_truck(TruckModelConfig::ideal()));
      ASSERT_EQ(world.truck().command({.speed_m_s = 0.0, .steering_rad = steering}), interfaces::TruckStatus::kOk);
      world.step_for(2.0);
      ASSERT_EQ(world.truck().command({.speed_m_s = speed, .steering_rad = steering}), interfaces::TruckStatus::kOk);
      double worst_sideways_m_s = 0.0;
      Pose2 before = truth(world);
      const double start_heading = before.theta_rad;
      for (int i = 0; i < 750; ++i) {
        world.step();
        const Pose2 now = truth(world);
        const Pose2 moved = relative_pose(before, now);
        worst_sideways_m_s = std::max(worst_sideways_m_s, std::abs(moved.y_m) / world.timestep_s());
        before = now;
      }
      EXPECT_GT(std::abs(wrap_angle(before.theta_rad - start_heading)), 0.5) << "steering " << steering << ", speed " << speed;
      EXPECT_LT(worst_sideways_m_s, 0.1) << "steering " << steering << ", speed " << speed;
    }
  }
}

TEST(SimTruck, EncodersDeviateFromTheTruthAsConfigured) {
  // Gentle acceleration (no slip) and a straight command: the truck goes (1 + radius error) times
  // as far as the encoder says and, its steering really off by the offset, turns by
  // -d sin(offset) / L.
  TruckModelConfig errors = TruckModelConfig::ideal();
  errors.wheel_radius_error = 0.01;
  errors.steering_offset_rad = 0.01;
  World world(open_hall(false), with_truck(errors));
  nav::WheelOdometry odometry = start_odometry(world);
  ASSERT_EQ(world.truck().command({.speed_m_s = 0.5, .steering_rad = 0.0}), interfaces::TruckStatus::kOk);
  drive(world, odometry, 10.0);
  ASSERT_EQ(world.truck().command({}), interfaces::TruckStatus::kOk);
  drive(world, odometry, 1.5);
  const Pose2 p = truth(world);
  const double odometry_m = odometry.pose().x_m;
  const double turned_rad = p.theta_rad;
  const double expected_turn_rad = -odometry_m * (1.0 + errors.wheel_radius_error) * std::sin(errors.steering_offset_rad) / 1.19;
  EXPECT_NEAR(turned_rad, expected_turn_rad, 0.02 * std::abs(expected_turn_rad));
  const double travelled_m = std::hypot(p.x_m, p.y_m);  // chord of a gentle arc: shorter by < 1e-5
  EXPECT_NEAR(travelled_m / odometry_m, 1.0 + errors.wheel_radius_error, 1e-3);
}

TEST(SimTruck, HardAccelerationSlips) {
  // At the acceleration limit above the slip onset the truck falls behind its drive wheel.
  TruckModelConfig slip = TruckModelConfig::ideal();
  slip.slip_per_m_s2 = 0.2;
  World world(open_hall(false), with_truck(slip));
  nav::WheelOdometry odometry = start_odometry(world);
  ASSERT_EQ(world.truck().command({.speed_m_s = 1.0, .steering_rad = 0.0}), interfaces::TruckStatus::kOk);
  drive(world, odometry, 1.0);  // the ramp: 1 m/s2 for 1 s, 0.5 m on the encoder
  const double expected_deficit_m = 0.5 * slip.slip_per_m_s2 * (1.0 - slip.slip_onset_m_s2);  // of 0.5 m
  EXPECT_NEAR(odometry.pose().x_m - truth(world).x_m, expected_deficit_m, 0.1 * expected_deficit_m);
}

TEST(SimTruck, CarriesItsPalletByFriction) {
  World world(open_hall(true));
  nav::WheelOdometry odometry = start_odometry(world);
  drive(world, odometry, 0.5);  // settle onto the forks
  const Eigen::Isometry3d T_base_pallet_before = world.T_world_base().inverse() * world.T_world_body("half_pallet");
  interfaces::TruckState state;
  ASSERT_EQ(world.truck().read(state), interfaces::TruckStatus::kOk);
  EXPECT_NEAR(state.fork_load_kg, world.scenario().catalog.pallet("eur_half").mass_kg, 0.5);
  // At the limits: full acceleration, the sharpest turn the centripetal limit allows, braking.
  for (const interfaces::DriveCommand command : {interfaces::DriveCommand{.speed_m_s = 1.5, .steering_rad = 0.0},
                                                 interfaces::DriveCommand{.speed_m_s = 1.5, .steering_rad = 0.8},
                                                 interfaces::DriveCommand{.speed_m_s = -0.6, .steering_rad = -0.5},
                                                 interfaces::DriveCommand{}}) {
    ASSERT_EQ(world.truck().command(command), interfaces::TruckStatus::kOk);
    drive(world, odometry, 3.0);
  }
  EXPECT_GT(odometry.travelled_m(), 5.0);
  const Eigen::Isometry3d T_base_pallet = world.T_world_base().inverse() * world.T_world_body("half_pallet");
  EXPECT_LT((T_base_pallet.translation() - T_base_pallet_before.translation()).norm(), 5e-3);
  EXPECT_LT(Eigen::AngleAxisd(T_base_pallet.linear() * T_base_pallet_before.linear().transpose()).angle(), 0.01);
}

TEST(SimTruck, LowersThePalletAndDrivesOutOfIt) {
  World world(open_hall(true));
  nav::WheelOdometry odometry = start_odometry(world);
  const interfaces::TruckInfo info = world.truck().info();
  ASSERT_EQ(world.truck().command_forks(info.forks.lowest_m), interfaces::TruckStatus::kOk);
  drive(world, odometry, 2.0);
  const Eigen::Isometry3d T_world_pallet = world.T_world_body("half_pallet");
  EXPECT_NEAR(T_world_pallet.translation().z(), 0.0, 2e-3) << "the pallet stands on the floor";
  interfaces::TruckState state;
  ASSERT_EQ(world.truck().read(state), interfaces::TruckStatus::kOk);
  EXPECT_NEAR(state.fork_height_m, info.forks.lowest_m, 2e-3);
  EXPECT_LT(state.fork_load_kg, 0.5);
  // The forks point backwards: driving forwards pulls them out of the pockets.
  ASSERT_EQ(world.truck().command({.speed_m_s = 0.3, .steering_rad = 0.0}), interfaces::TruckStatus::kOk);
  drive(world, odometry, 6.0);
  ASSERT_EQ(world.truck().command({}), interfaces::TruckStatus::kOk);
  drive(world, odometry, 1.0);
  EXPECT_GT(truth(world).x_m, 1.5);
  EXPECT_LT((world.T_world_body("half_pallet").translation() - T_world_pallet.translation()).norm(), 0.01);
}

// The lift ramps into and out of its speed (the servo overshoots it by a few per cent when the
// load lands on the forks), and its strokes leave the pallet where it sits on them.
TEST(SimTruck, LiftsAndLowersThePalletWithoutShiftingIt) {
  World world(open_hall(true));
  nav::WheelOdometry odometry = start_odometry(world);
  const interfaces::TruckInfo info = world.truck().info();
  drive(world, odometry, 0.5);  // settle onto the forks
  const Eigen::Isometry3d T_base_pallet_before = world.T_world_base().inverse() * world.T_world_body("half_pallet");
  interfaces::TruckState state;
  ASSERT_EQ(world.truck().read(state), interfaces::TruckStatus::kOk);
  const double carrying_m = state.fork_height_m;
  double fastest_m_s = 0.0;
  for (int cycle = 0; cycle < 3; ++cycle) {
    for (const double height_m : {info.forks.lowest_m, carrying_m, info.forks.highest_m, carrying_m}) {
      ASSERT_EQ(world.truck().command_forks(height_m), interfaces::TruckStatus::kOk);
      const auto steps = static_cast<int>(std::lround(3.0 / world.timestep_s()));
      for (int i = 0; i < steps; ++i) {
        const double before_m = state.fork_height_m;
        world.step();
        ASSERT_EQ(world.truck().read(state), interfaces::TruckStatus::kOk);
        fastest_m_s = std::max(fastest_m_s, std::abs(state.fork_height_m - before_m) / world.timestep_s());
      }
      EXPECT_NEAR(state.fork_height_m, height_m, 2e-3);
    }
  }
  EXPECT_LT(fastest_m_s, 1.1 * info.forks.speed_m_s);
  const Eigen::Isometry3d T_base_pallet = world.T_world_base().inverse() * world.T_world_body("half_pallet");
  EXPECT_LT((T_base_pallet.translation() - T_base_pallet_before.translation()).norm(), 3e-3);
  EXPECT_LT(Eigen::AngleAxisd(T_base_pallet.linear() * T_base_pallet_before.linear().transpose()).angle(), 0.01);
}

TEST(SimTruck, StopsAtAWallWhileItsWheelSpins) {
  // The hall's +x wall is at 15 m; the drive unit's front 1.9 m ahead of the reference point.
  World world(open_hall(false));
  nav::WheelOdometry odometry = start_odometry(world);
  ASSERT_EQ(world.truck().command({.speed_m_s = 1.0, .steering_rad = 0.0}), interfaces::TruckStatus::kOk);
  drive(world, odometry, 18.0);
  const Pose2 p = truth(world);
  EXPECT_GT(p.x_m + 1.9, 14.9);
  EXPECT_LT(p.x_m + 1.9, 15.05) << "the truck went through the wall";
  EXPECT_GT(odometry.pose().x_m, 16.0) << "the encoder counts the spinning wheel";
  ASSERT_EQ(world.truck().command({.speed_m_s = -0.5, .steering_rad = 0.0}), interfaces::TruckStatus::kOk);
  drive(world, odometry, 3.0);
  EXPECT_LT(truth(world).x_m, p.x_m - 0.5) << "it backs away from the wall";
}

}  // namespace
}  // namespace apple::sim
