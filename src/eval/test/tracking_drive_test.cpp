// The driving chain in a small generated warehouse: mapped, then two seeded routes planned from
// the localization, smoothed and tracked by the MPC on the simulated truck, the first blocked on
// the way by a pallet put down on its path; the truck stops short of it, replans and drives on,
// each route arrives, and the truth stays within the 3 cm and 1 deg of the path at
// normal speed.

#include "apple/eval/tracking_drive.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "small_warehouse.hpp"

namespace apple::eval {
namespace {

TEST(TrackingDrive, RoutesArriveRoundABlockedPathAndTheTruthStaysOnThePath) {
  const MappedSmallWarehouse mapped(4);
  const sim::Scenario& hall = mapped.hall;

  TrackingDriveConfig config;
  config.routes = 2;
  config.min_route_m = 8.0;
  config.time_cold_solves = false;
  // The first route is blocked on the way: a pallet put down 5 m ahead of the truck.
  config.obstacle_route = 0;
  config.obstacle_after_m = 1.5;
  const TrackingDriveResult result = run_tracking_drive(hall, mapped.map(), config, 4);
  ASSERT_EQ(result.routes.size(), 2U);
  EXPECT_TRUE(result.routes[0].obstacle_placed);
  EXPECT_GE(result.routes[0].replans, 1) << "stopped for the pallet and planned round it";
  EXPECT_FALSE(result.routes[0].obstacle_touched);
  EXPECT_EQ(result.routes[1].replans, 0);
  for (const TrackingRoute& route : result.routes) {
    EXPECT_EQ(route.plan, nav::PlanStatus::kFound);
    EXPECT_EQ(route.end, nav::TrackStatus::kArrived) << nav::to_string(route.end);
    EXPECT_LE(route.end_position_error_m, 0.05);
    EXPECT_LE(route.end_heading_error_rad, std::numbers::pi / 180.0);
  }
  int normal_speed = 0;
  for (const TrackingSample& s : result.samples) {
    if (std::abs(s.reference_speed_m_s) < 0.5) continue;
    ++normal_speed;
    EXPECT_LE(std::abs(s.lateral_m), 0.03) << "t = " << s.t_s << " s";
    EXPECT_LE(std::abs(s.heading_rad), std::numbers::pi / 180.0) << "t = " << s.t_s << " s";
  }
  EXPECT_GT(normal_speed, 200);
  EXPECT_LT(result.localization_rmse_m, 0.03);
}

}  // namespace
}  // namespace apple::eval
