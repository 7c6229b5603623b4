// Cross-library check: the fork camera sees a half pallet standing behind the truck; with the
// truck's own forks masked (perception::mask_forks), perception::detect_pallet finds its short
// side where the scenario put it.

#include <fmt/core.h>
#include <gtest/gtest.h>

#include <cmath>

#include "apple/perception/fork_mask.hpp"
#include "apple/perception/pallet_detector.hpp"
#include "apple/sim/world.hpp"
#include "test_scenarios.hpp"

namespace apple::sim {
namespace {

TEST(ForkCamera, SeesTheHalfPalletBehindTheTruck) {
  for (const double gap : {0.5, 0.7, 1.2}) {  // fork tips to the pallet's face
    for (const double yaw : {-0.15, 0.0, 0.1}) {
      const double x = -0.2 - gap - 0.4, y = 0.1;
      const Scenario scenario = testing::small_scenario(fmt::format("half_pallet: {{pose: [{}, {}, {}]}}\n", x, y, yaw));
      World world(scenario);
      world.step_for(0.2);
      interfaces::DepthFrame frame;
      ASSERT_EQ(world.fork_camera().capture(frame), interfaces::DepthCameraStatus::kOk);
      EXPECT_TRUE(frame.T_base_camera.isApprox(world.T_world_base().inverse() * world.T_world_site("fork_camera"), 1e-9));
      interfaces::TruckState truck;
      ASSERT_EQ(world.truck().read(truck), interfaces::TruckStatus::kOk);
      // Near the camera the forks hold tens of thousands of points.
      EXPECT_GT(perception::mask_forks(frame.cloud, frame.T_base_camera, scenario.catalog.truck, truck.fork_height_m), 10000U);
      const perception::PalletDetection d =
          perception::detect_pallet(frame.cloud, world.T_world_base() * frame.T_base_camera, scenario.catalog.pallets);
      const std::string where = fmt::format("gap {} m, yaw {} rad", gap, yaw);
      ASSERT_EQ(d.status, perception::PalletStatus::kFound) << perception::to_string(d.status) << ", " << where;
      EXPECT_EQ(d.model.pallet, "eur_half") << where;
      EXPECT_FALSE(d.model.long_side) << where;  // the side the forks enter
      EXPECT_LT(std::hypot(d.center_xy.x() - x, d.center_xy.y() - y), 0.01) << where;
      // The face's normal into the pallet points towards -x of the pallet (the truck is on its +x side).
      EXPECT_LT(std::abs(wrap_angle(d.pose.yaw - (yaw + std::numbers::pi))), 0.01) << where;
    }
  }
}

}  // namespace
}  // namespace apple::sim
