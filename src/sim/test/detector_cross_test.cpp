// Cross-library check: the palm cloud of the dense storage scenario, through perception::detect_objects,
// finds the bottles the scenario placed within the detector's accuracy goals (docs/perception.md:
// centre error median <= 5 mm, radius error median <= 3 mm).

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "../render_internal.hpp"
#include "apple/perception/detector.hpp"
#include "apple/sim/world.hpp"
#include "test_scenarios.hpp"

namespace apple::sim {
namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? std::numeric_limits<double>::quiet_NaN() : v[v.size() / 2];
}

// Bottles whose top-centre the camera sees: inside the image (30 px from the border) and the first
// visible geom along the ray from the camera is the bottle's own.
std::vector<int> visible_goods(const World& world, const interfaces::DepthCameraInfo& info,
                               const Eigen::Isometry3d& T_world_camera) {
  const mjModel* m = world.model();
  const mjData* d = world.data();
  const int camera = mj_name2id(m, mjOBJ_CAMERA, "palm_camera");
  std::vector<int> visible;
  const auto& goods = world.scenario().goods;
  for (std::size_t i = 0; i < goods.size(); ++i) {
    const catalog::GoodsGeometry& shape = goods[i].shape;
    const Eigen::Vector3d top = world.T_world_body(goods[i].name) * Eigen::Vector3d(0, 0, 0.5 * shape.height_m - 0.002);
    const Eigen::Vector3d p_camera = T_world_camera.inverse() * top;
    if (p_camera.z() < info.min_range_m || p_camera.z() > info.max_range_m) continue;
    const double u = info.fx * p_camera.x() / p_camera.z() + info.cx, v = info.fy * p_camera.y() / p_camera.z() + info.cy;
    if (u < 30 || v < 30 || u > info.width - 30 || v > info.height - 30) continue;
    const Eigen::Vector3d origin = T_world_camera.translation(), direction = top - origin;
    int geom = -1;  // the camera sits inside the palm's collision cylinder: its body is excluded
    (void)mj_ray(m, d, origin.data(), direction.data(), kVisibleGroups, 1, m->cam_bodyid[camera], &geom);
    if (geom >= 0 && m->geom_bodyid[geom] == world.body_id(goods[i].name)) visible.push_back(static_cast<int>(i));
  }
  return visible;
}

TEST(SimDetector, PalmCloudOfTheDefaultScenarioFindsTheVisibleBottles) {
  World world(testing::dense_storage_scenario());
  world.step_for(0.5);  // goods settled (and asleep)
  interfaces::DepthFrame frame;
  ASSERT_EQ(world.palm_camera().capture(frame), interfaces::DepthCameraStatus::kOk);
  const Eigen::Isometry3d T_world_camera = world.T_world_base() * frame.T_base_camera;
  const PalletSpec& pallet = world.scenario().pallets.at(0);
  const perception::DetectorConfig config{.h_pallet = pallet.geometry.height_m};
  const perception::DetectionResult result = perception::detect_objects(frame.cloud, T_world_camera, config);
  ASSERT_EQ(result.status, perception::DetectionStatus::kFound) << perception::to_string(result.status);

  const std::vector<int> visible = visible_goods(world, world.palm_camera().info(), T_world_camera);
  std::cout << visible.size() << " of " << world.scenario().goods.size() << " bottles visible, "
            << result.cylinders.size() << " cylinders detected\n";
  ASSERT_GE(visible.size(), 6U) << "the initial pose should show a good part of the pallet";

  // Each detection matches the nearest ground-truth bottle (no false positives).
  std::vector<double> centre_error, radius_error;
  std::vector<int> matched;
  for (const perception::DetectedCylinder& c : result.cylinders) {
    double best = std::numeric_limits<double>::infinity();
    int best_i = -1;
    for (std::size_t i = 0; i < world.scenario().goods.size(); ++i) {
      const double e = (world.T_world_body(world.scenario().goods[i].name).translation() - c.center).norm();
      if (e < best) {
        best = e;
        best_i = static_cast<int>(i);
      }
    }
    ASSERT_LT(best, 0.02) << "a cylinder at (" << c.center.transpose() << ") is no bottle";
    centre_error.push_back(best);
    radius_error.push_back(std::abs(c.radius - world.scenario().goods[static_cast<std::size_t>(best_i)].shape.radius_m));
    matched.push_back(best_i);
  }
  // Every visible bottle is found (a bottle cut by the image border may be found too).
  for (int i : visible) {
    EXPECT_NE(std::find(matched.begin(), matched.end(), i), matched.end())
        << world.scenario().goods[static_cast<std::size_t>(i)].name << " is visible but not found";
  }
  std::cout << "centre error median " << 1e3 * median(centre_error) << " mm, radius error median "
            << 1e3 * median(radius_error) << " mm\n";
  EXPECT_LE(median(centre_error), 0.005);
  EXPECT_LE(median(radius_error), 0.003);
}

}  // namespace
}  // namespace apple::sim
