#include "apple/core/se3.hpp"

#include <gtest/gtest.h>

#include <numbers>
#include <random>

namespace apple {
namespace {

TEST(Se3, RpyFollowsTheUrdfConvention) {
  // Pitch of +90 deg turns x onto -z; yaw of +90 deg turns x onto y.
  EXPECT_TRUE((rotation_from_rpy(0, std::numbers::pi / 2, 0) * Eigen::Vector3d::UnitX())
                  .isApprox(-Eigen::Vector3d::UnitZ(), 1e-12));
  EXPECT_TRUE((rotation_from_rpy(0, 0, std::numbers::pi / 2) * Eigen::Vector3d::UnitX())
                  .isApprox(Eigen::Vector3d::UnitY(), 1e-12));
  // Fixed axes x, then y, then z.
  const double r = 0.3, p = -0.7, y = 1.1;
  const Eigen::Matrix3d expected = Eigen::AngleAxisd(y, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
                                   Eigen::AngleAxisd(p, Eigen::Vector3d::UnitY()).toRotationMatrix() *
                                   Eigen::AngleAxisd(r, Eigen::Vector3d::UnitX()).toRotationMatrix();
  EXPECT_TRUE(rotation_from_rpy(r, p, y).isApprox(expected, 1e-12));
}

TEST(Se3, LogInvertsTheExponential) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (int i = 0; i < 200; ++i) {
    Eigen::Vector3d w(unit(rng), unit(rng), unit(rng));
    w *= 3.0 / std::max(1.0, w.norm());  // angles up to 3 rad, below pi
    const Eigen::Matrix3d R = Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix();
    EXPECT_TRUE(rotation_log(R).isApprox(w, 1e-9)) << "trial " << i;
  }
  EXPECT_TRUE(rotation_log(Eigen::Matrix3d::Identity()).isZero(1e-15));
}

TEST(Se3, SkewIsTheCrossProduct) {
  const Eigen::Vector3d a(1, -2, 3), b(0.5, 4, -1);
  EXPECT_TRUE((skew(a) * b).isApprox(a.cross(b)));
}

TEST(Se3, IsRotationRejectsReflectionsAndNan) {
  EXPECT_TRUE(is_rotation(rotation_from_rpy(0.1, 0.2, 0.3)));
  EXPECT_FALSE(is_rotation(-Eigen::Matrix3d::Identity()));
  EXPECT_FALSE(is_rotation(2.0 * Eigen::Matrix3d::Identity()));
  Eigen::Matrix3d nan = Eigen::Matrix3d::Identity();
  nan(1, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(is_rotation(nan));
}

TEST(Se3, ParsesPosesAndNamesBadOnes) {
  const auto T = parse_pose_xyz_quat("1 2 3 0 0 0.7071067811865476 0.7071067811865476");
  EXPECT_TRUE(T.translation().isApprox(Eigen::Vector3d(1, 2, 3)));
  EXPECT_TRUE((T.linear() * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitY(), 1e-9));
  EXPECT_THROW((void)parse_pose_xyz_quat("1 2 3 0 0 0"), std::invalid_argument);
  EXPECT_THROW((void)parse_pose_xyz_quat("1 2 3 0 0 0 2"), std::invalid_argument);
  EXPECT_THROW((void)parse_pose_xyz_quat("1 2 nan 0 0 0 1"), std::invalid_argument);
  EXPECT_THROW((void)parse_pose_xyz_quat("1 2 3 0 0 0 1 9"), std::invalid_argument);
}

}  // namespace
}  // namespace apple
