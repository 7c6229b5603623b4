// Finger geometry against brute force: the contact angle is where the densely sampled pad first
// touches the cylinder, the swept clearance is the minimum over densely sampled finger points, and
// held_axis_x inverts pad_contact_angle.
#include "apple/gripper/finger_geometry.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>

namespace apple::gripper {
namespace {

const catalog::FingerGeometry kFinger =
    catalog::load_catalog(std::string(APPLE_SOURCE_ROOT) + "/models/apple/catalog.yaml").gripper.fingers;

/// Distance from the axis (x, 0) to the pad surface of the +y finger at θ, by sampling 1,000 points.
double pad_distance_sampled(double theta, double axis_x) {
  const Eigen::Vector2d pivot(kFinger.pivot_x_m, kFinger.pivot_y_m);
  const Eigen::Vector2d u(std::sin(theta), std::cos(theta));
  const Eigen::Vector2d inward(std::cos(theta), -std::sin(theta));  // the pad's normal, towards the other finger
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i <= 1000; ++i) {
    const Eigen::Vector2d pad = pivot + (kFinger.finger_length_m * i / 1000.0) * u + kFinger.pad_offset_m * inward;
    best = std::min(best, (pad - Eigen::Vector2d(axis_x, 0.0)).norm());
  }
  return best;
}

TEST(FingerGeometry, ContactAngleIsWhereTheSampledPadFirstTouches) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> radius(0.02, 0.045), axis(0.16, 0.25);
  int checked = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const double r = radius(rng), x = axis(rng);
    const double theta = pad_contact_angle(kFinger, r, x);
    if (std::isnan(theta)) continue;
    ++checked;
    // Touching at θ (within the sampling), clear of the object a little earlier.
    EXPECT_NEAR(pad_distance_sampled(theta, x), r, 2e-4) << "r " << r << " x " << x;
    EXPECT_GT(pad_distance_sampled(theta - 0.02, x), r) << "r " << r << " x " << x;
  }
  EXPECT_GT(checked, 150);
}

TEST(FingerGeometry, NoContactForAnAxisBetweenThePivotsOrBeyondTheTips) {
  EXPECT_TRUE(std::isnan(pad_contact_angle(kFinger, 0.033, kFinger.pivot_x_m)));
  EXPECT_TRUE(std::isnan(pad_contact_angle(kFinger, 0.033, kFinger.pivot_x_m + 0.3)));
}

TEST(FingerGeometry, HeldAxisInvertsTheContactAngle) {
  for (double r = 0.025; r <= 0.045; r += 0.005) {
    for (double x = 0.17; x <= 0.22; x += 0.01) {
      const double theta = pad_contact_angle(kFinger, r, x);
      if (std::isnan(theta)) continue;
      EXPECT_NEAR(held_axis_x(kFinger, r, theta), x, 1e-12) << "r " << r << " x " << x;
      // A compressed pad holds the object deeper by compression / cos θ.
      EXPECT_NEAR(held_axis_x(kFinger, r, theta, 0.005), x - 0.005 / std::cos(theta), 1e-12);
    }
  }
  EXPECT_DOUBLE_EQ(held_axis_x(kFinger, 0.033, 0.5 * M_PI), kFinger.palm_front_m + 0.033);
}

TEST(FingerGeometry, SweepClearanceMatchesDenseSampling) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> px(0.0, 0.35), py(-0.3, 0.3), radius(0.02, 0.05), closed(0.0, 1.5);
  for (int trial = 0; trial < 300; ++trial) {
    const Eigen::Vector2d p(px(rng), py(rng));
    const double r = radius(rng), theta_end = closed(rng);
    double sampled = std::numeric_limits<double>::infinity();
    for (int k = 0; k <= 300; ++k) {
      const double theta = theta_end * k / 300.0;
      for (const double side : {1.0, -1.0}) {
        for (int i = 0; i <= 300; ++i) {
          const double along = kFinger.finger_length_m * i / 300.0;
          const Eigen::Vector2d q(kFinger.pivot_x_m + along * std::sin(theta), side * (kFinger.pivot_y_m + along * std::cos(theta)));
          // The pad side faces the other finger (towards the palm's x axis at θ = π/2, forward at 0).
          const Eigen::Vector2d pad_normal(std::cos(theta), -side * std::sin(theta));
          const double thickness = (p - Eigen::Vector2d(kFinger.pivot_x_m, side * kFinger.pivot_y_m)).dot(pad_normal) >= 0.0
                                       ? kFinger.pad_offset_m
                                       : kFinger.back_offset_m;
          sampled = std::min(sampled, (q - p).norm() - thickness - r);
        }
      }
    }
    // The function samples θ every 0.01 rad (1.5 mm at the tip); the reference every ≤ 0.005 rad.
    EXPECT_NEAR(closing_sweep_clearance(kFinger, theta_end, p, r), sampled, 1.6e-3) << "p " << p.transpose() << " θ " << theta_end;
  }
}

// A pre-shaped hand sweeps only the openings between its pre-shape and the contact: the minimum
// over those of the standing fingers' clearance (sampled at 1,000 openings), in either order,
// and never less clear than the sweep from fully open.
TEST(FingerGeometry, SweepFromAPreShapeIsTheMinimumOverItsOpenings) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> angle(0.0, 1.4), px(-0.05, 0.3), py(-0.25, 0.25), radius(0.02, 0.045);
  for (int trial = 0; trial < 100; ++trial) {
    const double a = angle(rng), b = angle(rng), r = radius(rng);
    const Eigen::Vector2d p(px(rng), py(rng));
    double sampled = std::numeric_limits<double>::infinity();
    const double low = std::min(a, b), high = std::max(a, b);
    for (int i = 0; i <= 1000; ++i) {
      const double theta = low + (high - low) * i / 1000.0;
      sampled = std::min(sampled, sweep_clearance(kFinger, theta, theta, p, r));
    }
    EXPECT_NEAR(sweep_clearance(kFinger, a, b, p, r), sampled, 1.6e-3) << "p " << p.transpose() << " θ " << a << ".." << b;
    EXPECT_DOUBLE_EQ(sweep_clearance(kFinger, a, b, p, r), sweep_clearance(kFinger, b, a, p, r));
    // Up to the sampling (the two sweeps sample different openings, 0.01 rad apart).
    EXPECT_GE(sweep_clearance(kFinger, low, high, p, r) + 1.6e-3, closing_sweep_clearance(kFinger, high, p, r));
  }
}

TEST(FingerGeometry, SweepReachesTheTargetAtContact) {
  // At the contact angle the pad touches the target: the swept clearance to the target disc is zero
  // (the pad side faces it).
  const double r = 0.033, x = 0.185;
  const double theta = pad_contact_angle(kFinger, r, x);
  ASSERT_FALSE(std::isnan(theta));
  EXPECT_NEAR(closing_sweep_clearance(kFinger, theta, Eigen::Vector2d(x, 0.0), r), 0.0, 1e-3);
  // A neighbour 0.1 m beside the target in its row is swept through; one 0.22 m beside it is clear.
  EXPECT_LT(closing_sweep_clearance(kFinger, theta, Eigen::Vector2d(x, 0.1), r), 0.0);
  EXPECT_GT(closing_sweep_clearance(kFinger, theta, Eigen::Vector2d(x, 0.22), r), 0.0);
}

// The pre-shaped approach: the standing fingers' clearance over palm positions every 0.1 mm of
// the travel (the reference) against the function's 5 mm steps.
TEST(FingerGeometry, ApproachClearanceIsTheMinimumOverTheWayIn) {
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> angle(0.6, 1.45), px(0.1, 0.35), py(-0.15, 0.15), radius(0.02, 0.045), travel(0.0, 0.15);
  for (int trial = 0; trial < 300; ++trial) {
    const double theta = angle(rng), r = radius(rng), t = travel(rng);
    const Eigen::Vector2d p(px(rng), py(rng));
    double sampled = std::numeric_limits<double>::infinity();
    for (int i = 0; i <= 1500; ++i) {
      sampled = std::min(sampled, sweep_clearance(kFinger, theta, theta, p + Eigen::Vector2d(t * i / 1500.0, 0.0), r));
    }
    // Between the 5 mm steps the clearance can dip by at most what the fingers' sides approach in
    // 2.5 mm of travel. Deep inside a finger the distance jumps where the pad side turns into the
    // back: only clearances a check could pass count.
    if (sampled < -0.005) continue;
    const double fast = approach_clearance(kFinger, theta, p, r, t);
    EXPECT_GE(fast, sampled - 1e-12) << "p " << p.transpose() << " θ " << theta << " travel " << t;
    EXPECT_LE(fast, sampled + 2.6e-3) << "p " << p.transpose() << " θ " << theta << " travel " << t;
  }
  // No travel: the fingers standing where they are.
  EXPECT_DOUBLE_EQ(approach_clearance(kFinger, 1.2, {0.25, 0.08}, 0.03, 0.0), sweep_clearance(kFinger, 1.2, 1.2, {0.25, 0.08}, 0.03));
}

TEST(FingerGeometry, ContactAlongTheFingerIsWhereThePadTouches) {
  // The pad line at the contact angle touches the cylinder at the foot of its axis: that point on
  // the finger line lies radius + pad offset from the axis, `along` from the pivot.
  for (const double x : {0.19, 0.22, 0.25}) {
    const double r = 0.033;
    const double theta = pad_contact_angle(kFinger, r, x);
    ASSERT_FALSE(std::isnan(theta)) << x;
    const double along = contact_along_finger(kFinger, x, theta);
    const Eigen::Vector2d foot(kFinger.pivot_x_m + along * std::sin(theta), kFinger.pivot_y_m + along * std::cos(theta));
    EXPECT_NEAR((foot - Eigen::Vector2d(x, 0.0)).norm(), r + kFinger.pad_offset_m, 1e-12) << x;
    EXPECT_GT(along, 0.0);
    EXPECT_LE(along, kFinger.finger_length_m);
  }
}

// The pull-in with the palm still: the fingers at the contact angle of every place the object passes
// (the reference: every 0.1 mm of its travel), until the contact reaches the proximal phalanx.
TEST(FingerGeometry, PullInClearanceFollowsTheOpeningFingers) {
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> start(0.2, 0.27), px(0.1, 0.35), py(-0.15, 0.15), radius(0.025, 0.04);
  for (int trial = 0; trial < 60; ++trial) {
    const double r = radius(rng), x0 = start(rng);
    const Eigen::Vector2d p(px(rng), py(rng));
    double sampled = std::numeric_limits<double>::infinity();
    for (double x = x0; x > kFinger.palm_front_m + r; x -= 1e-4) {
      const double theta = pad_contact_angle(kFinger, r, x);
      if (std::isnan(theta) || contact_along_finger(kFinger, x, theta) < kFinger.phalanx_length_m) break;
      sampled = std::min(sampled, sweep_clearance(kFinger, theta, theta, p, 0.03));
    }
    const double fast = pull_in_clearance(kFinger, r, x0, p, 0.03);
    if (std::isinf(sampled)) {
      EXPECT_TRUE(std::isinf(fast)) << "x0 " << x0;
      continue;
    }
    EXPECT_GE(fast, sampled - 1e-12) << "p " << p.transpose() << " x0 " << x0;
    EXPECT_LE(fast, sampled + 2.5e-3) << "p " << p.transpose() << " x0 " << x0;  // 2 mm steps of the object
  }
  // A neighbour right beside a target held at the fingertips is met as the fingers open; one far
  // off to the side is not.
  const double r = 0.033, x0 = 0.265;
  EXPECT_LT(pull_in_clearance(kFinger, r, x0, {x0, 0.1}, r), 0.0);
  EXPECT_GT(pull_in_clearance(kFinger, r, x0, {x0, 0.3}, r), 0.05);
}

TEST(FingerGeometry, WrapClearanceIsTheBandRoundTheFarSide) {
  const double r = 0.033;
  const double band = std::hypot(r + kFinger.pad_offset_m, kFinger.finger_length_m - kFinger.phalanx_length_m) + kFinger.back_offset_m;
  // Behind the held object (away from the palm) and beside it: the band's thickness counts.
  EXPECT_NEAR(wrap_clearance(kFinger, r, {0.1, 0.0}, 0.03), 0.1 - 0.03 - band, 1e-12);
  EXPECT_NEAR(wrap_clearance(kFinger, r, {0.0, -0.09}, 0.03), 0.09 - 0.03 - band, 1e-12);
  // On the palm's side the straight fingers' checks decide.
  EXPECT_TRUE(std::isinf(wrap_clearance(kFinger, r, {-0.08, 0.05}, 0.03)));
}

}  // namespace
}  // namespace apple::gripper
