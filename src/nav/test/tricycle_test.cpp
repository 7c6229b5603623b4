#include "apple/nav/tricycle.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>

namespace apple::nav {
namespace {

constexpr double kMaxSteeringRad = 1.45;  // the CitiTruck's steering limit (FACTS.md)

void expect_pose_near(const Pose2& a, const Pose2& b, double tolerance, const char* what) {
  EXPECT_NEAR(a.x_m, b.x_m, tolerance) << what;
  EXPECT_NEAR(a.y_m, b.y_m, tolerance) << what;
  EXPECT_NEAR(a.theta_rad, b.theta_rad, tolerance) << what;
}

Pose2 random_pose(std::mt19937& rng) {
  std::uniform_real_distribution<double> position(-20.0, 20.0);
  std::uniform_real_distribution<double> heading(-std::numbers::pi, std::numbers::pi);
  return {.x_m = position(rng), .y_m = position(rng), .theta_rad = heading(rng)};
}

/// The tricycle's differential equation in the steer wheel's travel d, integrated by fourth-order
/// Runge-Kutta: dx/dd = cos(phi) cos(theta), dy/dd = cos(phi) sin(theta), dtheta/dd = sin(phi) / L.
Pose2 integrate_ode(Pose2 p, double wheel_distance_m, double steering_rad, double wheelbase_m, int steps) {
  const double h = wheel_distance_m / steps;
  const double c = std::cos(steering_rad);
  const double w = std::sin(steering_rad) / wheelbase_m;
  auto f = [&](double theta) { return Pose2{.x_m = c * std::cos(theta), .y_m = c * std::sin(theta), .theta_rad = w}; };
  for (int i = 0; i < steps; ++i) {
    const Pose2 k1 = f(p.theta_rad);
    const Pose2 k2 = f(p.theta_rad + 0.5 * h * k1.theta_rad);
    const Pose2 k3 = f(p.theta_rad + 0.5 * h * k2.theta_rad);
    const Pose2 k4 = f(p.theta_rad + h * k3.theta_rad);
    p.x_m += h / 6.0 * (k1.x_m + 2.0 * k2.x_m + 2.0 * k3.x_m + k4.x_m);
    p.y_m += h / 6.0 * (k1.y_m + 2.0 * k2.y_m + 2.0 * k3.y_m + k4.y_m);
    p.theta_rad += h * w;
  }
  return p;
}

TEST(Tricycle, ArcMatchesTheIntegratedDifferentialEquation) {
  std::mt19937 rng(1217);
  std::uniform_real_distribution<double> steering(-kMaxSteeringRad, kMaxSteeringRad);
  std::uniform_real_distribution<double> distance(-4.0, 4.0);
  const TricycleGeometry geometry;
  for (int trial = 0; trial < 200; ++trial) {
    const Pose2 start = random_pose(rng);
    const double phi = steering(rng);
    const double d = distance(rng);
    const Pose2 exact = advance(start, arc_step(d, phi, geometry));
    expect_pose_near(exact, integrate_ode(start, d, phi, geometry.wheelbase_m, 2000), 1e-9, "arc vs RK4");
  }
}

TEST(Tricycle, StraightTurnOnTheSpotAndReversal) {
  const TricycleGeometry geometry;
  const Pose2 start{.x_m = 1.0, .y_m = -2.0, .theta_rad = 0.3};
  const Pose2 straight = advance(start, arc_step(2.5, 0.0, geometry));
  expect_pose_near(straight, {.x_m = 1.0 + 2.5 * std::cos(0.3), .y_m = -2.0 + 2.5 * std::sin(0.3), .theta_rad = 0.3}, 1e-12,
                   "phi = 0 drives straight");
  // At +-pi/2 the steer wheel rolls sideways round the reference point.
  const Pose2 spun = advance(start, arc_step(0.5, std::numbers::pi / 2.0, geometry));
  expect_pose_near(spun, {.x_m = 1.0, .y_m = -2.0, .theta_rad = 0.3 + 0.5 / geometry.wheelbase_m}, 1e-12,
                   "phi = pi/2 turns on the spot");
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> steering(-kMaxSteeringRad, kMaxSteeringRad);
  for (int trial = 0; trial < 100; ++trial) {
    const Pose2 p = random_pose(rng);
    const double phi = steering(rng);
    const Pose2 back = advance(advance(p, arc_step(1.7, phi, geometry)), arc_step(-1.7, phi, geometry));
    expect_pose_near(back, p, 1e-12, "forwards then backwards at the same angle returns");
  }
}

TEST(WheelOdometry, ConstantSteeringIsIntegratedExactly) {
  const TricycleGeometry geometry;
  std::mt19937 rng(77);
  std::uniform_real_distribution<double> steering(-kMaxSteeringRad, kMaxSteeringRad);
  std::uniform_real_distribution<double> wheel_step(-0.5, 1.5);  // rad of the drive wheel per update
  for (int trial = 0; trial < 50; ++trial) {
    const Pose2 start = random_pose(rng);
    const double phi = steering(rng);
    WheelOdometry odometry(geometry, start, 3.0, phi);
    double angle = 3.0;
    double travelled = 0.0;
    for (int i = 0; i < 100; ++i) {
      const double step = wheel_step(rng);
      angle += step;
      travelled += std::abs(step * geometry.drive_wheel_radius_m * std::cos(phi));
      (void)odometry.update(angle, phi);
    }
    const Pose2 truth = advance(start, arc_step((angle - 3.0) * geometry.drive_wheel_radius_m, phi, geometry));
    expect_pose_near(odometry.pose(), truth, 1e-9, "odometry at a constant angle");
    EXPECT_NEAR(odometry.travelled_m(), travelled, 1e-9);
  }
}

TEST(WheelOdometry, IgnoresNonFiniteReadings) {
  const TricycleGeometry geometry;
  WheelOdometry odometry(geometry, {}, 0.0, 0.2);
  ASSERT_EQ(odometry.update(5.0, 0.2), OdometryStatus::kOk);
  const Pose2 before = odometry.pose();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(odometry.update(nan, 0.2), OdometryStatus::kNotFinite);
  EXPECT_EQ(odometry.update(6.0, std::numeric_limits<double>::infinity()), OdometryStatus::kNotFinite);
  expect_pose_near(odometry.pose(), before, 0.0, "a bad reading moves nothing");
  // The next good reading integrates from the last good one.
  ASSERT_EQ(odometry.update(10.0, 0.2), OdometryStatus::kOk);
  expect_pose_near(odometry.pose(), advance({}, arc_step(10.0 * geometry.drive_wheel_radius_m, 0.2, geometry)), 1e-12,
                   "after the bad readings");
}

TEST(WheelOdometry, ChangingSteeringConvergesAtSecondOrder) {
  // The steering angle ramps linearly with the wheel's travel; the truth comes from a very fine
  // integration. Halving the encoder period must cut the error by about four.
  const TricycleGeometry geometry;
  const double total_rad = 40.0;  // 3.2 m of wheel travel
  auto steering_at = [](double fraction) { return -1.2 + 2.4 * fraction; };
  auto run = [&](int updates) {
    WheelOdometry odometry(geometry, {}, 0.0, steering_at(0.0));
    for (int i = 1; i <= updates; ++i) {
      const double fraction = static_cast<double>(i) / updates;
      (void)odometry.update(total_rad * fraction, steering_at(fraction));
    }
    return odometry.pose();
  };
  Pose2 truth;
  constexpr int kFine = 200000;
  for (int i = 0; i < kFine; ++i) {
    const double mid = (i + 0.5) / kFine;
    truth = advance(truth, arc_step(total_rad / kFine * geometry.drive_wheel_radius_m, steering_at(mid), geometry));
  }
  auto error = [&](const Pose2& p) { return std::hypot(p.x_m - truth.x_m, p.y_m - truth.y_m) + std::abs(p.theta_rad - truth.theta_rad); };
  const double coarse = error(run(50));
  const double fine = error(run(100));
  EXPECT_GT(coarse, 0.0);
  EXPECT_LT(coarse, 1e-3) << "50 updates over 3.2 m";
  EXPECT_NEAR(coarse / fine, 4.0, 0.5) << "coarse " << coarse << ", fine " << fine;
}

/// A speed and steering angle within `limits`, centripetal limit included.
DriveCommand random_feasible_state(std::mt19937& rng, const TricycleGeometry& geometry, const TricycleLimits& limits) {
  std::uniform_real_distribution<double> speed(-limits.max_reverse_speed_m_s, limits.max_forward_speed_m_s);
  std::uniform_real_distribution<double> steering(-limits.max_steering_rad, limits.max_steering_rad);
  for (;;) {
    const DriveCommand state{.speed_m_s = speed(rng), .steering_rad = steering(rng)};
    const double centripetal = state.speed_m_s * state.speed_m_s * std::abs(std::tan(state.steering_rad)) / geometry.wheelbase_m;
    if (centripetal <= limits.max_centripetal_m_s2) return state;
  }
}

TEST(LimitCommand, StaysWithinEveryLimitFromAnyFeasibleState) {
  const TricycleGeometry geometry;
  const TricycleLimits limits;
  std::mt19937 rng(4242);
  std::uniform_real_distribution<double> wild_speed(-5.0, 5.0);
  std::uniform_real_distribution<double> wild_steering(-3.0, 3.0);
  std::uniform_real_distribution<double> period(0.005, 0.2);
  constexpr double kSlack = 1e-12;
  for (int trial = 0; trial < 20000; ++trial) {
    const DriveCommand current = random_feasible_state(rng, geometry, limits);
    const DriveCommand wanted{.speed_m_s = wild_speed(rng), .steering_rad = wild_steering(rng)};
    const double dt = period(rng);
    const DriveCommand next = limit_command(current, wanted, dt, geometry, limits);
    ASSERT_LE(std::abs(next.steering_rad), limits.max_steering_rad + kSlack);
    ASSERT_LE(std::abs(next.steering_rad - current.steering_rad), limits.max_steering_rate_rad_s * dt + kSlack);
    ASSERT_LE(next.speed_m_s, limits.max_forward_speed_m_s + kSlack);
    ASSERT_GE(next.speed_m_s, -limits.max_reverse_speed_m_s - kSlack);
    ASSERT_LE(std::abs(next.speed_m_s - current.speed_m_s), limits.max_acceleration_m_s2 * dt + kSlack);
    const double centripetal = next.speed_m_s * next.speed_m_s * std::abs(std::tan(next.steering_rad)) / geometry.wheelbase_m;
    ASSERT_LE(centripetal, limits.max_centripetal_m_s2 * (1.0 + 1e-9)) << "trial " << trial;
    const double rate_change = (next.speed_m_s * std::tan(next.steering_rad) - current.speed_m_s * std::tan(current.steering_rad)) / geometry.wheelbase_m;
    ASSERT_LE(std::abs(rate_change), max_yaw_acceleration_rad_s2(limits, geometry) * dt + 1e-9) << "trial " << trial;
  }
}

TEST(LimitCommand, AtASharpAngleSpeedsUpAndSteersNoFasterThanTheWheelsTractionAllows) {
  const TricycleGeometry geometry;
  const TricycleLimits limits;
  const double dt = 0.002;
  // Steered to 1.3 rad standing, then told to drive at 0.3 m/s: the turn rate v tan(phi) / L
  // may grow at 0.84 rad/s^2, so the speed at a_max / tan(phi) = 0.28 m/s^2, not 1.
  DriveCommand state{.speed_m_s = 0.0, .steering_rad = 1.3};
  for (int tick = 0; tick < 100; ++tick) state = limit_command(state, {.speed_m_s = 0.3, .steering_rad = 1.3}, dt, geometry, limits);
  EXPECT_NEAR(state.speed_m_s, 0.2 * limits.max_acceleration_m_s2 / std::tan(1.3), 1e-3);
  // Driving at 0.4 m/s at 1.0 rad, steering on to 1.3: the rate grows by v phi' sec^2(phi) / L,
  // so the steering turns at most at 0.84 L / (v sec^2 phi) = 0.73 rad/s, below its 1 rad/s limit.
  state = {.speed_m_s = 0.4, .steering_rad = 1.0};
  const DriveCommand next = limit_command(state, {.speed_m_s = 0.4, .steering_rad = 1.3}, dt, geometry, limits);
  const double sec2 = 1.0 + std::tan(1.0) * std::tan(1.0);
  EXPECT_NEAR((next.steering_rad - state.steering_rad) / dt, max_yaw_acceleration_rad_s2(limits, geometry) * geometry.wheelbase_m / (0.4 * sec2),
              0.02);
  EXPECT_LT((next.steering_rad - state.steering_rad) / dt, limits.max_steering_rate_rad_s);
}

TEST(LimitCommand, ReachesAFeasibleCommandAndPassesItUnchanged) {
  const TricycleGeometry geometry;
  const TricycleLimits limits;
  std::mt19937 rng(99);
  for (int trial = 0; trial < 500; ++trial) {
    DriveCommand state = random_feasible_state(rng, geometry, limits);
    const DriveCommand wanted = random_feasible_state(rng, geometry, limits);
    // Worst case: 2 x 1.45 rad at 1 rad/s and 2.1 m/s at 1 m/s^2, plus the braking the
    // centripetal limit may ask for on the way: well within 10 s at 20 ms.
    for (int tick = 0; tick < 500; ++tick) state = limit_command(state, wanted, 0.02, geometry, limits);
    EXPECT_NEAR(state.speed_m_s, wanted.speed_m_s, 1e-12) << "trial " << trial;
    EXPECT_NEAR(state.steering_rad, wanted.steering_rad, 1e-12) << "trial " << trial;
    const DriveCommand held = limit_command(wanted, wanted, 0.02, geometry, limits);
    EXPECT_EQ(held.speed_m_s, wanted.speed_m_s);
    EXPECT_EQ(held.steering_rad, wanted.steering_rad);
  }
}

TEST(LimitCommand, RejectsNonFiniteInputAndNonPositivePeriods) {
  const TricycleGeometry geometry;
  const TricycleLimits limits;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW((void)limit_command({}, {.speed_m_s = nan, .steering_rad = 0.0}, 0.02, geometry, limits), std::invalid_argument);
  EXPECT_THROW((void)limit_command({.speed_m_s = 0.0, .steering_rad = nan}, {}, 0.02, geometry, limits), std::invalid_argument);
  EXPECT_THROW((void)limit_command({}, {}, 0.0, geometry, limits), std::invalid_argument);
  EXPECT_THROW((void)limit_command({}, {}, nan, geometry, limits), std::invalid_argument);
}

}  // namespace
}  // namespace apple::nav
