// Target choice on a grid of detected bottles: which objects are pickable, from which side, and
// why the others are not; and the layer pattern's slot order.

#include <gtest/gtest.h>

#include <cmath>

#include "apple/mission/target.hpp"

namespace apple::mission {
namespace {

perception::DetectedCylinder bottle(double x, double y) {
  perception::DetectedCylinder c;
  c.center = Eigen::Vector3d(x, y, 0.144 + 0.125);
  c.radius = 0.033;
  c.height = 0.25;
  return c;
}

/// A rows x columns grid at pitch 0.1 m with its first row nearest the truck (larger y).
std::vector<perception::DetectedCylinder> grid(int rows, int columns) {
  std::vector<perception::DetectedCylinder> cylinders;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < columns; ++c) cylinders.push_back(bottle(0.3 + 0.1 * c, -1.1 - 0.1 * r));
  }
  return cylinders;
}

const Eigen::Vector3d kShoulder(0.37, -0.52, 0.595);

TEST(RankTargets, OnlyTheEdgeFacingTheArmIsPickableApproachedSquareToIt) {
  const auto cylinders = grid(4, 6);
  const auto ranked = rank_targets(cylinders, kShoulder, {}, {}, {});
  ASSERT_EQ(ranked.size(), cylinders.size());
  int pickable = 0;
  for (const Candidate& c : ranked) {
    if (c.reason != Reason::kNone) continue;
    ++pickable;
    const Eigen::Vector3d& p = cylinders[static_cast<std::size_t>(c.index)].center;
    // On the row nearest the arm, approached from the free side within the sector that keeps the
    // open fingers in front of the neighbours in the row.
    const bool near_row = std::abs(p.y() + 1.1) < 1e-9;
    EXPECT_TRUE(near_row) << "picked (" << p.x() << ", " << p.y() << ")";
    const bool corner = std::abs(p.x() - 0.3) < 1e-9 || std::abs(p.x() - 0.8) < 1e-9;
    if (!corner) {
      EXPECT_GT(c.approach.y(), std::cos(M_PI / 2.0 - TargetConfig{}.finger_clearance_rad + 1e-9));
    }
    EXPECT_NEAR(c.approach.norm(), 1.0, 1e-12);
    EXPECT_NEAR(c.approach.z(), 0.0, 1e-12);
  }
  EXPECT_GE(pickable, 1);
  // Inner bottles are blocked; the far corners face away from the arm or are out of reach.
  for (const Candidate& c : ranked) {
    if (c.reason == Reason::kNone) continue;
    EXPECT_TRUE(c.reason == Reason::kBlocked || c.reason == Reason::kFacingAway || c.reason == Reason::kOutOfReach)
        << to_string(c.reason);
    EXPECT_FALSE(c.text.empty());
  }
}

TEST(RankTargets, AnIsolatedBottleIsApproachedFromTheArmWithAFullSector) {
  const std::vector<perception::DetectedCylinder> cylinders{bottle(0.75, -1.1)};
  const TargetConfig config;
  const auto ranked = rank_targets(cylinders, kShoulder, {}, {}, config);
  ASSERT_EQ(ranked.size(), 1U);
  EXPECT_EQ(ranked[0].reason, Reason::kNone);
  const Eigen::Vector2d to_shoulder = (kShoulder - cylinders[0].center).head<2>().normalized();
  EXPECT_GT(ranked[0].approach.head<2>().dot(to_shoulder), std::cos(M_PI / 180.0));
  EXPECT_NEAR(ranked[0].sector.half_angle, config.sector_half_angle_rad, M_PI / 180.0);
}

TEST(RankTargets, AFarBottleIsOutOfReachAndExcludedOnesAreLeftOut) {
  const std::vector<perception::DetectedCylinder> cylinders{bottle(0.75, -1.1), bottle(1.6, -1.9)};
  const auto ranked = rank_targets(cylinders, kShoulder, {}, {}, {});
  ASSERT_EQ(ranked.size(), 2U);
  EXPECT_EQ(ranked[1].index, 1);
  EXPECT_EQ(ranked[1].reason, Reason::kOutOfReach);
  EXPECT_GT(ranked[1].wrist_reach_m, TargetConfig{}.max_wrist_reach_m);

  const std::vector<Eigen::Vector3d> excluded{cylinders[0].center + Eigen::Vector3d(0.01, 0.0, 0.0)};
  const auto without = rank_targets(cylinders, kShoulder, excluded, {}, {});
  ASSERT_EQ(without.size(), 1U);
  EXPECT_EQ(without[0].index, 1);
}

TEST(RankTargets, NearerWristsComeFirst) {
  const std::vector<perception::DetectedCylinder> cylinders{bottle(0.8, -1.3), bottle(0.75, -1.1)};
  const auto ranked = rank_targets(cylinders, kShoulder, {}, {}, {});
  ASSERT_EQ(ranked.size(), 2U);
  ASSERT_EQ(ranked[0].reason, Reason::kNone);
  ASSERT_EQ(ranked[1].reason, Reason::kNone);
  EXPECT_LE(ranked[0].wrist_reach_m, ranked[1].wrist_reach_m);
}

TEST(LayerSlots, GridFilledFarthestFromTheArmFirst) {
  const LayerPattern pattern;
  const Eigen::Vector3d arm(0.114, -0.265, 0.595);
  const auto slots = layer_slots(pattern, arm);
  ASSERT_EQ(slots.size(), static_cast<std::size_t>(pattern.rows * pattern.columns));
  for (std::size_t i = 1; i < slots.size(); ++i) {
    EXPECT_GE((slots[i - 1] - arm).head<2>().norm(), (slots[i] - arm).head<2>().norm());
  }
  for (const auto& s : slots) {
    EXPECT_DOUBLE_EQ(s.z(), pattern.top_center_in_base.z());
    // Inside the 0.8 x 0.6 m half pallet with a bottle radius to spare.
    EXPECT_LE(std::abs(s.x() - pattern.top_center_in_base.x()), 0.4 - 0.033);
    EXPECT_LE(std::abs(s.y() - pattern.top_center_in_base.y()), 0.3 - 0.033);
  }
}

}  // namespace
}  // namespace apple::mission
