// The grasp trial of `apple eval grasp`: without approach offsets the palm at the middle of the
// detected bottle's grasp interval grasps and lifts it, for bottles across the radius range; among
// neighbours the open hand is refused and the pre-shaped one grasps without knocking them over;
// and a trial is a pure function of its seed.

#include <gtest/gtest.h>

#include <iostream>

#include "apple/eval/grasp_trial.hpp"

namespace apple::eval {
namespace {

TEST(GraspTrial, TheIntervalsNominalPoseGraspsAndLiftsBottlesAcrossTheRadiusRange) {
  const GraspTrialConfig config{.position_spread_m = 0.02, .offset_m = 0.0, .offset_rad = 0.0};
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    const GraspTrialResult r = run_grasp_trial(APPLE_SOURCE_ROOT, seed, config);
    std::cout << "seed " << seed << ": radius " << r.radius_m << " m, " << (r.success ? "grasped" : r.failure) << ", "
              << r.time_to_stable_s << " s, belts " << r.belt_travel_mm << " mm\n";
    EXPECT_TRUE(r.success) << "seed " << seed << ": " << r.failure;
    EXPECT_GE(r.radius_m, config.radius_min_m);
    EXPECT_LE(r.radius_m, config.radius_max_m);
    EXPECT_GT(r.time_to_stable_s, 0.0);
    EXPECT_LT(r.tilt_after_grasp_rad, 0.2);  // held upright, not pushed over
  }
}

/// Two runs of one seed agree on everything a trial reports.
void expect_same_trial(const GraspTrialResult& a, const GraspTrialResult& b) {
  EXPECT_EQ(a.success, b.success);
  EXPECT_EQ(a.failure, b.failure);
  EXPECT_EQ(a.radius_m, b.radius_m);
  EXPECT_EQ(a.offset_m, b.offset_m);
  EXPECT_EQ(a.time_to_stable_s, b.time_to_stable_s);
  EXPECT_EQ(a.tilt_after_grasp_rad, b.tilt_after_grasp_rad);
  EXPECT_EQ(a.hand, b.hand);
  EXPECT_EQ(a.neighbours, b.neighbours);
  EXPECT_EQ(a.row_gap_m, b.row_gap_m);
  EXPECT_EQ(a.neighbour_shift_max_m, b.neighbour_shift_max_m);
}

TEST(GraspTrial, ATrialIsAFunctionOfItsSeed) {
  const GraspTrialConfig config;
  const GraspTrialResult a = run_grasp_trial(APPLE_SOURCE_ROOT, 17, config);
  expect_same_trial(a, run_grasp_trial(APPLE_SOURCE_ROOT, 17, config));
  // Offsets stay within their configured ranges.
  EXPECT_LE(a.offset_m.cwiseAbs().maxCoeff(), config.offset_m);
  EXPECT_LE(std::abs(a.yaw_offset_rad), config.offset_rad);
}

// A block of six bottles 7-8 cm apart, the target in the front row: the open fingers would sweep
// its row neighbours, so the target choice refuses it; pre-shaped, the fingers enter the gaps, and
// what the target choice accepts is grasped without a neighbour knocked over (some pre-grasp points
// lie outside the arm's joint limits: the skill's rehearsal refuses those).
TEST(GraspTrial, AmongNeighboursTheOpenHandIsRefusedAndThePreShapedOneKnocksNothingOver) {
  GraspTrialConfig config{.scene = GraspScene::kDense};
  config.gap_min_m = 0.07;
  config.gap_max_m = 0.08;
  config.missing_probability = 0.0;
  GraspTrialConfig open = config;
  open.pre_shape = false;
  int grasped = 0;
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    const GraspTrialResult refused = run_grasp_trial(APPLE_SOURCE_ROOT, seed, open);
    EXPECT_EQ(refused.failure, "blocked") << "seed " << seed;
    EXPECT_EQ(refused.neighbours, 5);
    const GraspTrialResult r = run_grasp_trial(APPLE_SOURCE_ROOT, seed, config);
    std::cout << "seed " << seed << ": hand " << r.hand << ", " << (r.success ? "grasped" : r.failure) << ", " << r.neighbours_knocked_over
              << " knocked over, pushed " << r.neighbour_shift_max_m << " m\n";
    EXPECT_FALSE(r.hand.empty() || r.hand == "open") << "seed " << seed << ": " << r.refusal;
    EXPECT_EQ(r.neighbours_knocked_over, 0) << "seed " << seed;
    EXPECT_LT(r.neighbour_shift_max_m, 0.02) << "seed " << seed;
    if (r.success) ++grasped;
  }
  EXPECT_GE(grasped, 3);
}

TEST(GraspTrial, ADenseTrialIsAFunctionOfItsSeed) {
  const GraspTrialConfig config{.scene = GraspScene::kDense};
  expect_same_trial(run_grasp_trial(APPLE_SOURCE_ROOT, 29, config), run_grasp_trial(APPLE_SOURCE_ROOT, 29, config));
}

}  // namespace
}  // namespace apple::eval
