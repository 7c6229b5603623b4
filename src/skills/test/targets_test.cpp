// Target choice on grids of detected bottles: which objects are pickable, from which side, and
// why the others are not (the open fingers' span, the closing sweep, the reach); and the layer
// pattern's slot order.

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "apple/catalog/catalog.hpp"
#include "apple/gripper/finger_geometry.hpp"
#include "apple/skills/targets.hpp"

namespace apple::skills {
namespace {

const catalog::Catalog kCatalog = catalog::load_catalog(std::string(APPLE_SOURCE_ROOT) + "/models/apple/catalog.yaml");
const catalog::FingerGeometry& kFingers = kCatalog.gripper.fingers;

perception::DetectedCylinder bottle(double x, double y) {
  perception::DetectedCylinder c;
  c.center = Eigen::Vector3d(x, y, 0.144 + 0.125);
  c.radius = 0.033;
  c.height = 0.25;
  return c;
}

/// A rows x columns grid with its first row nearest the truck (larger y).
std::vector<perception::DetectedCylinder> grid(int rows, int columns, double pitch_x, double pitch_y) {
  std::vector<perception::DetectedCylinder> cylinders;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < columns; ++c) cylinders.push_back(bottle(0.3 + pitch_x * c, -1.1 - pitch_y * r));
  }
  return cylinders;
}

const Eigen::Vector3d kShoulder(0.37, -0.52, 0.595);

/// The closing sweep's clearance to the nearest other cylinder for a candidate (the palm at the
/// shell's middle, as rank_targets places it).
double sweep_clearance(const std::vector<perception::DetectedCylinder>& cylinders, const Candidate& c) {
  const grasp::CylinderIntervalConfig interval;
  const catalog::FingerGeometry& finger = kFingers;
  const perception::DetectedCylinder& target = cylinders[static_cast<std::size_t>(c.index)];
  const double rho = interval.sigma_factor * std::sqrt(0.5) * target.radius + interval.clearance + 0.5 * interval.shell_width;
  const double contact = gripper::pad_contact_angle(finger, target.radius, rho);
  const Eigen::Vector2d a = c.approach.head<2>(), palm_y(a.y(), -a.x());
  const Eigen::Vector2d palm = target.center.head<2>() + rho * a;
  double clearance = INFINITY;
  for (std::size_t j = 0; j < cylinders.size(); ++j) {
    if (static_cast<int>(j) == c.index) continue;
    const Eigen::Vector2d d = cylinders[j].center.head<2>() - palm;
    clearance = std::min(clearance, gripper::closing_sweep_clearance(finger, contact, {-d.dot(a), d.dot(palm_y)}, cylinders[j].radius));
  }
  return clearance;
}

TEST(RankTargets, ADenseGridIsBlockedBecauseTheClosingFingersWouldSweepTheNeighbours) {
  // At a 0.1 m pitch the fully open fingers, closing on an edge bottle, pass through its row
  // neighbours (gripper::closing_sweep_clearance): nothing is pickable, and the edge row says why.
  const auto cylinders = grid(4, 6, 0.1, 0.1);
  const auto ranked = rank_targets(cylinders, kShoulder, {}, {}, kFingers, {});
  ASSERT_EQ(ranked.size(), cylinders.size());
  int swept = 0;
  for (const Candidate& c : ranked) {
    EXPECT_NE(c.reason, Reason::kNone);
    EXPECT_FALSE(c.text.empty());
    if (c.text.find("sweep") != std::string::npos) ++swept;
  }
  EXPECT_GE(swept, 4);
}

TEST(RankTargets, OnASpacedGridOnlyTheEdgeFacingTheArmIsPickableWithTheSweepClear) {
  const auto cylinders = grid(3, 4, 0.24, 0.15);
  const TargetConfig config;
  const auto ranked = rank_targets(cylinders, kShoulder, {}, {}, kFingers, config);
  ASSERT_EQ(ranked.size(), cylinders.size());
  int pickable = 0;
  for (const Candidate& c : ranked) {
    if (c.reason != Reason::kNone) {
      EXPECT_TRUE(c.reason == Reason::kBlocked || c.reason == Reason::kFacingAway || c.reason == Reason::kOutOfReach)
          << to_string(c.reason);
      EXPECT_FALSE(c.text.empty());
      continue;
    }
    ++pickable;
    const Eigen::Vector3d& p = cylinders[static_cast<std::size_t>(c.index)].center;
    EXPECT_NEAR(p.y(), -1.1, 1e-9) << "picked (" << p.x() << ", " << p.y() << ")";
    EXPECT_GE(sweep_clearance(cylinders, c), config.sweep_clearance_m);
    EXPECT_NEAR(c.approach.norm(), 1.0, 1e-12);
    EXPECT_NEAR(c.approach.z(), 0.0, 1e-12);
  }
  EXPECT_GE(pickable, 1);
}

TEST(RankTargets, AnIsolatedBottleIsApproachedFromTheArmWithAFullSector) {
  const std::vector<perception::DetectedCylinder> cylinders{bottle(0.75, -1.1)};
  const TargetConfig config;
  const auto ranked = rank_targets(cylinders, kShoulder, {}, {}, kFingers, config);
  ASSERT_EQ(ranked.size(), 1U);
  EXPECT_EQ(ranked[0].reason, Reason::kNone);
  const Eigen::Vector2d to_shoulder = (kShoulder - cylinders[0].center).head<2>().normalized();
  EXPECT_GT(ranked[0].approach.head<2>().dot(to_shoulder), std::cos(M_PI / 180.0));
  EXPECT_NEAR(ranked[0].sector.half_angle, config.sector_half_angle_rad, M_PI / 180.0);
}

TEST(RankTargets, AFarBottleIsOutOfReachAndExcludedOnesAreLeftOut) {
  const std::vector<perception::DetectedCylinder> cylinders{bottle(0.75, -1.1), bottle(1.6, -1.9)};
  const auto ranked = rank_targets(cylinders, kShoulder, {}, {}, kFingers, {});
  ASSERT_EQ(ranked.size(), 2U);
  EXPECT_EQ(ranked[1].index, 1);
  EXPECT_EQ(ranked[1].reason, Reason::kOutOfReach);
  EXPECT_GT(ranked[1].wrist_reach_m, TargetConfig{}.max_wrist_reach_m);

  const std::vector<Eigen::Vector3d> excluded{cylinders[0].center + Eigen::Vector3d(0.01, 0.0, 0.0)};
  const auto without = rank_targets(cylinders, kShoulder, excluded, {}, kFingers, {});
  ASSERT_EQ(without.size(), 1U);
  EXPECT_EQ(without[0].index, 1);
}

TEST(RankTargets, NearerWristsComeFirst) {
  const std::vector<perception::DetectedCylinder> cylinders{bottle(0.95, -1.35), bottle(0.7, -1.1)};
  const auto ranked = rank_targets(cylinders, kShoulder, {}, {}, kFingers, {});
  ASSERT_EQ(ranked.size(), 2U);
  ASSERT_EQ(ranked[0].reason, Reason::kNone);
  ASSERT_EQ(ranked[1].reason, Reason::kNone);
  EXPECT_LE(ranked[0].wrist_reach_m, ranked[1].wrist_reach_m);
}

TEST(LayerSlots, GridFilledFarthestFromTheArmFirst) {
  const LayerPattern pattern;
  const catalog::PalletGeometry& half = kCatalog.pallet(pattern.pallet);
  const Eigen::Vector3d deck(kCatalog.truck.load_center_x_m, 0.0, kCatalog.deck_top_on_forks(half));
  const Eigen::Vector3d arm(0.114, -0.265, 0.595);
  const auto slots = layer_slots(pattern, deck, arm);
  ASSERT_EQ(slots.size(), static_cast<std::size_t>(pattern.rows * pattern.columns));
  for (std::size_t i = 1; i < slots.size(); ++i) {
    EXPECT_GE((slots[i - 1] - arm).head<2>().norm(), (slots[i] - arm).head<2>().norm());
  }
  for (const auto& s : slots) {
    EXPECT_DOUBLE_EQ(s.z(), deck.z());
    // Inside the half pallet with a bottle radius to spare.
    EXPECT_LE(std::abs(s.x() - deck.x()), 0.5 * half.length_m - 0.033);
    EXPECT_LE(std::abs(s.y() - deck.y()), 0.5 * half.width_m - 0.033);
  }
}

}  // namespace
}  // namespace apple::skills
