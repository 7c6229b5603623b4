#include "apple/perception/synthetic.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <cmath>

namespace apple::perception {
namespace {

TEST(Synthetic, DeterministicPerSeed) {
  const Scene a = generate_scene({}, 5), b = generate_scene({}, 5), c = generate_scene({}, 6);
  ASSERT_EQ(a.cloud.size(), b.cloud.size());
  for (std::size_t i = 0; i < a.cloud.size(); i += 101) {
    EXPECT_TRUE(a.cloud.z[i] == b.cloud.z[i] || (std::isnan(a.cloud.z[i]) && std::isnan(b.cloud.z[i])));
  }
  EXPECT_NE(a.pallet_top, c.pallet_top);
}

TEST(Synthetic, ScenesFollowTheirConfiguration) {
  const SceneConfig config;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    SCOPED_TRACE(::testing::Message() << "seed " << seed);
    const Scene s = generate_scene(config, seed);
    EXPECT_EQ(s.cloud.width, 640u);
    EXPECT_EQ(s.cloud.height, 480u);
    EXPECT_TRUE(s.cloud.organized);
    EXPECT_GE(s.pallet_top, config.min_pallet_top);
    EXPECT_LE(s.pallet_top, config.max_pallet_top);
    const double above = s.T_world_camera.translation().z() - s.pallet_top;
    EXPECT_GE(above, config.min_camera_above - 1e-9);
    EXPECT_LE(above, config.max_camera_above + 1e-9);
    int upright = 0;
    for (const auto& o : s.objects) {
      if (o.kind != ObjectKind::kUprightCylinder) continue;
      ++upright;
      EXPECT_GE(o.cylinder.radius, config.min_radius);
      EXPECT_LE(o.cylinder.radius, config.max_radius);
      EXPECT_NEAR(o.cylinder.base.z(), s.pallet_top, 1e-9);
      EXPECT_LE(o.visible_pixels, o.silhouette_pixels);
    }
    EXPECT_LE(upright, config.max_cylinders);
    // Footprints keep their gap.
    for (std::size_t i = 0; i < s.objects.size(); ++i) {
      for (std::size_t j = i + 1; j < s.objects.size(); ++j) {
        const auto& a = s.objects[i];
        const auto& b = s.objects[j];
        if (a.kind != ObjectKind::kUprightCylinder || b.kind != ObjectKind::kUprightCylinder) continue;
        EXPECT_GE((a.cylinder.base - b.cylinder.base).head<2>().norm(),
                  a.cylinder.radius + b.cylinder.radius + config.min_gap - 1e-9);
      }
    }
  }
}

TEST(Synthetic, NoiseGrowsWithDistanceSquared) {
  // A bare pallet seen straight down from two heights: the RMS of the top face about its plane
  // follows sigma = k z^2 (within the quantization's contribution).
  std::vector<double> rms;
  for (const double above : {0.6, 1.2}) {
    SceneConfig config;
    config.noise.disparity_step = 0.0;
    config.noise.correlated = 0.0;
    const double top = 0.5;
    Box pallet{.T_frame_box = Eigen::Isometry3d::Identity(), .half_extents = Eigen::Vector3d(2, 2, 0.5 * top)};
    pallet.T_frame_box.translation() = Eigen::Vector3d(0, 0, 0.5 * top);
    std::vector<SceneObject> none;
    const auto T = look_at(Eigen::Vector3d(0, 0, top + above), Eigen::Vector3d(0, 0, top), 0.0);
    const PointCloud cloud = render_scene(config, T, pallet, none, 1);
    double sum = 0.0;
    std::size_t n = 0;
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      if (!cloud.is_finite(i)) continue;
      const Eigen::Vector3d p = T * cloud.point(i).cast<double>();
      sum += (p.z() - top) * (p.z() - top);
      ++n;
    }
    ASSERT_GT(n, 250000u);
    rms.push_back(std::sqrt(sum / static_cast<double>(n)));
    EXPECT_NEAR(rms.back(), config.noise.depth_noise * above * above, 0.15 * config.noise.depth_noise * above * above);
  }
  EXPECT_NEAR(rms[1] / rms[0], 4.0, 0.5);
}

TEST(Synthetic, EdgesLosePixels) {
  // With edge dropout on, pixels next to a cylinder's silhouette go missing.
  SceneConfig config;
  const double top = 0.5;
  Box pallet{.T_frame_box = Eigen::Isometry3d::Identity(), .half_extents = Eigen::Vector3d(1, 1, 0.5 * top)};
  pallet.T_frame_box.translation() = Eigen::Vector3d(0, 0, 0.5 * top);
  std::vector<SceneObject> objects(1);
  objects[0].cylinder = {.base = Eigen::Vector3d(0, 0, top), .axis = Eigen::Vector3d::UnitZ(), .radius = 0.04, .height = 0.2};
  const auto T = look_at(Eigen::Vector3d(0, 0, top + 1.0), Eigen::Vector3d(0, 0, top), 0.0);
  const PointCloud with = render_scene(config, T, pallet, objects, 1);
  config.noise.edge_dropout = 0.0;
  config.noise.random_dropout = 0.0;
  const PointCloud without = render_scene(config, T, pallet, objects, 1);
  EXPECT_EQ(count_finite(without), without.size());
  EXPECT_LT(count_finite(with) + 200, count_finite(without));
}

}  // namespace
}  // namespace apple::perception
