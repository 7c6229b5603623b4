#include "apple/core/point_cloud.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace apple::perception {
namespace {

TEST(PointCloud, OrganizedStartsMissingEverywhere) {
  const auto cloud = PointCloud::make_organized(4, 3);
  EXPECT_TRUE(cloud.organized);
  EXPECT_EQ(cloud.size(), 12u);
  EXPECT_EQ(count_finite(cloud), 0u);
  EXPECT_NO_THROW(cloud.validate());
}

TEST(PointCloud, ValidateNamesTheBadField) {
  auto cloud = PointCloud::make_unorganized(5);
  cloud.intensity.resize(3);
  try {
    cloud.validate();
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("intensity"), std::string::npos);
  }
  cloud.intensity.clear();
  cloud.normal_y.resize(5);
  EXPECT_THROW(cloud.validate(), std::invalid_argument);
}

TEST(PointCloud, TransformedMovesPointsAndRotatesNormals) {
  auto cloud = PointCloud::make_unorganized(2);
  cloud.set_point(0, {1, 0, 0});
  cloud.x[1] = std::nanf("");
  cloud.normal_x = {1, 0};
  cloud.normal_y = {0, 0};
  cloud.normal_z = {0, 1};
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(std::numbers::pi / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(0, 0, 1);
  const auto out = transformed(cloud, T);
  EXPECT_NEAR(out.x[0], 0.0f, 1e-6f);
  EXPECT_NEAR(out.y[0], 1.0f, 1e-6f);
  EXPECT_NEAR(out.z[0], 1.0f, 1e-6f);
  EXPECT_NEAR(out.normal_y[0], 1.0f, 1e-6f);
  EXPECT_TRUE(std::isnan(out.x[1]));
  EXPECT_EQ(count_finite(out), 1u);
}

}  // namespace
}  // namespace apple::perception
