// Target choice on grids of detected bottles: which objects are pickable, from which side, with
// which hand, and why the others are not (the open fingers' span, the closing sweep, the gaps for a
// pre-shape, the reach); and the layer pattern's slot order.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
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

TEST(RankTargets, ADenseGridIsBlockedForTheOpenHandBecauseTheClosingFingersWouldSweepTheNeighbours) {
  // At a 0.1 m pitch the fully open fingers, closing on an edge bottle, pass through its row
  // neighbours (gripper::closing_sweep_clearance): nothing is pickable, and the edge row says why.
  const auto cylinders = grid(4, 6, 0.1, 0.1);
  const auto ranked = rank_targets(cylinders, kShoulder, {}, {}, kFingers, {.pre_shape = false});
  ASSERT_EQ(ranked.size(), cylinders.size());
  int swept = 0;
  for (const Candidate& c : ranked) {
    EXPECT_NE(c.reason, Reason::kNone);
    EXPECT_FALSE(c.text.empty());
    if (c.text.find("would push the neighbour") != std::string::npos) ++swept;
  }
  EXPECT_GE(swept, 4);
}

TEST(RankTargets, OnASpacedGridOnlyTheEdgeFacingTheArmIsPickableByTheOpenHandWithTheSweepClear) {
  const auto cylinders = grid(3, 4, 0.24, 0.15);
  const TargetConfig config{.pre_shape = false};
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

/// The reference for a pre-shaped candidate: the finger bodies' pad and back surfaces sampled every
/// 0.5 mm along both fingers, at the pre-shape while the palm comes in from the pre-grasp point
/// (every mm) and closes to the contact at both ends of the band, and opening as the pull-in draws
/// the target in (every mm of its travel): the smallest distance to any other cylinder's disc. (The
/// wrapped fingers are gripper::wrap_clearance's own test.)
double pre_shaped_reference_clearance(const std::vector<perception::DetectedCylinder>& cylinders, const Candidate& c) {
  const HandShape& hand = c.hand;
  const perception::DetectedCylinder& target = cylinders[static_cast<std::size_t>(c.index)];
  const Eigen::Vector2d a = c.approach.head<2>(), palm_y(a.y(), -a.x());
  const auto standing = [&](double theta, double palm_distance) {
    double clearance = INFINITY;
    for (std::size_t j = 0; j < cylinders.size(); ++j) {
      if (static_cast<int>(j) == c.index) continue;
      const Eigen::Vector2d d = cylinders[j].center.head<2>() - target.center.head<2>();
      const Eigen::Vector2d p(palm_distance - d.dot(a), d.dot(palm_y));
      for (const double side : {1.0, -1.0}) {
        const Eigen::Vector2d pivot(kFingers.pivot_x_m, side * kFingers.pivot_y_m);
        const Eigen::Vector2d u(std::sin(theta), side * std::cos(theta)), n(std::cos(theta), -side * std::sin(theta));
        for (double along = 0.0; along <= kFingers.finger_length_m; along += 0.0005) {
          for (const Eigen::Vector2d& q : {Eigen::Vector2d(pivot + along * u + kFingers.pad_offset_m * n),
                                          Eigen::Vector2d(pivot + along * u - kFingers.back_offset_m * n)}) {
            clearance = std::min(clearance, (q - p).norm() - cylinders[j].radius);
          }
        }
      }
    }
    return clearance;
  };
  double clearance = INFINITY;
  for (double palm = hand.pre_grasp_palm_m; palm >= hand.palm_inner_m; palm -= 0.001) clearance = std::min(clearance, standing(hand.pre_shape_rad, palm));
  const double contact = gripper::pad_contact_angle(kFingers, target.radius, hand.palm_outer_m);
  for (const double palm : {hand.palm_inner_m, hand.palm_outer_m}) {
    for (double theta = hand.pre_shape_rad; theta <= contact; theta += 0.002) clearance = std::min(clearance, standing(theta, palm));
    for (double x = palm; x > kFingers.palm_front_m + target.radius; x -= 0.001) {
      const double theta = gripper::pad_contact_angle(kFingers, target.radius, x);
      if (std::isnan(theta) || gripper::contact_along_finger(kFingers, x, theta) < kFingers.phalanx_length_m) break;
      // The fingers opening at `theta` with the target drawn to x and the palm still at `palm`.
      clearance = std::min(clearance, standing(theta, palm));
    }
  }
  return clearance;
}

TEST(RankTargets, WhereTheOpenHandIsBlockedAPreShapedOnePicksTheEdgeRowClearOfItsNeighbours) {
  // 0.125 m between bottles in a row, 0.15 m between rows: the open fingers would sweep the row
  // neighbours, the pre-shaped ones enter the 59 mm gaps.
  const auto cylinders = grid(2, 5, 0.125, 0.15);
  const TargetConfig open{.pre_shape = false};
  for (const Candidate& c : rank_targets(cylinders, kShoulder, {}, {}, kFingers, open)) EXPECT_NE(c.reason, Reason::kNone);
  const TargetConfig config;
  int pickable = 0;
  for (const Candidate& c : rank_targets(cylinders, kShoulder, {}, {}, kFingers, config)) {
    if (c.reason != Reason::kNone) continue;
    ++pickable;
    EXPECT_NEAR(cylinders[static_cast<std::size_t>(c.index)].center.y(), -1.1, 1e-9) << "only the edge row faces the arm";
    ASSERT_TRUE(c.hand.pre_shaped());
    EXPECT_LT(c.hand.pre_shape_rad, 0.5 * M_PI);
    EXPECT_LT(c.hand.palm_inner_m, c.hand.palm_outer_m);
    EXPECT_GT(c.hand.pre_grasp_palm_m, c.hand.palm_outer_m);
    // The pads clear the target at the pre-shape, by the margin, at the band's inner radius.
    const double r = cylinders[static_cast<std::size_t>(c.index)].radius;
    EXPECT_NEAR(c.hand.pre_shape_rad, gripper::pad_contact_angle(kFingers, r + config.pre_shape_margin_m, c.hand.palm_inner_m), 1e-12);
    EXPECT_GE(pre_shaped_reference_clearance(cylinders, c), config.pre_shaped_clearance_m - 1.6e-3);
  }
  EXPECT_GE(pickable, 3);
}

TEST(RankTargets, TouchingRowsLeaveNoGapForAnyPreShape) {
  // Touching bottles (pitch = their diameter) all round: no finger fits between them; each is
  // refused with the reason.
  const auto cylinders = grid(3, 4, 0.066, 0.066);
  for (const Candidate& c : rank_targets(cylinders, kShoulder, {}, {}, kFingers, {})) {
    if (c.reason == Reason::kOutOfReach) continue;
    EXPECT_EQ(c.reason, Reason::kBlocked);
    EXPECT_NE(c.text.find("no pre-shape"), std::string::npos) << c.text;
  }
}

// A seeded family of targets among random neighbours (gaps of 0-8 cm, some missing, random radii):
// every pre-shaped candidate passes the dense reference, and is offered only where the open hand is
// refused.
TEST(RankTargets, PreShapedCandidatesPassTheDenseReferenceOnRandomNeighbourhoods) {
  std::mt19937_64 rng(14);
  std::uniform_real_distribution<double> gap(0.0, 0.08), radius(0.026, 0.04), turn(-0.4, 0.4), coin(0.0, 1.0);
  const TargetConfig config;
  int pre_shaped = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const double r = radius(rng), yaw = std::atan2(kShoulder.y() + 1.1, kShoulder.x() - 0.75) + turn(rng);
    const Eigen::Vector2d front(std::cos(yaw), std::sin(yaw)), along(-front.y(), front.x());
    std::vector<perception::DetectedCylinder> cylinders{bottle(0.75, -1.1)};
    cylinders[0].radius = r;
    const Eigen::Vector2d t(0.75, -1.1);
    for (const Eigen::Vector2d& offset : {Eigen::Vector2d(0.0, 1.0), Eigen::Vector2d(0.0, -1.0), Eigen::Vector2d(-1.0, 0.0),
                                          Eigen::Vector2d(-1.0, 1.0), Eigen::Vector2d(-1.0, -1.0)}) {
      const Eigen::Vector2d step(2.0 * r + gap(rng), 2.0 * r + gap(rng));
      if (coin(rng) < 0.25) continue;
      const Eigen::Vector2d p = t + offset.x() * step.x() * front + offset.y() * step.y() * along;
      cylinders.push_back(bottle(p.x(), p.y()));
      cylinders.back().radius = r;
    }
    const auto ranked = rank_targets(cylinders, kShoulder, {}, {}, kFingers, config);
    const auto target = std::find_if(ranked.begin(), ranked.end(), [](const Candidate& c) { return c.index == 0; });
    ASSERT_NE(target, ranked.end());
    if (target->reason != Reason::kNone) continue;
    if (!target->hand.pre_shaped()) continue;
    ++pre_shaped;
    EXPECT_GE(pre_shaped_reference_clearance(cylinders, *target), config.pre_shaped_clearance_m - 1.6e-3) << "trial " << trial;
    // The open hand was blocked: rerun without the pre-shape and it is refused.
    const auto without = rank_targets(cylinders, kShoulder, {}, {}, kFingers, {.pre_shape = false});
    const auto open_target = std::find_if(without.begin(), without.end(), [](const Candidate& c) { return c.index == 0; });
    EXPECT_NE(open_target->reason, Reason::kNone) << "trial " << trial;
  }
  EXPECT_GE(pre_shaped, 8);
}

TEST(RankTargets, OpenHandTargetsComeBeforePreShapedOnes) {
  // An edge row at 0.125 m (pre-shaped) and a bottle standing alone nearer the arm (open hand): the
  // open hand's target goes first though the row's wrists are nearer.
  auto cylinders = grid(1, 5, 0.125, 0.1);
  cylinders.push_back(bottle(0.95, -0.8));
  int pre_shaped = 0, open = 0;
  bool pre_shaped_seen = false;
  for (const Candidate& c : rank_targets(cylinders, kShoulder, {}, {}, kFingers, {})) {
    if (c.reason != Reason::kNone) break;
    if (c.hand.pre_shaped()) {
      pre_shaped_seen = true;
      ++pre_shaped;
    } else {
      ++open;
      EXPECT_FALSE(pre_shaped_seen) << "an open-hand target after a pre-shaped one";
    }
  }
  EXPECT_GE(pre_shaped, 1);
  EXPECT_GE(open, 1);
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
