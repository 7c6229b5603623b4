// The grasp trial of `apple eval grasp`: without approach offsets the palm at the middle of the
// detected bottle's grasp interval grasps and lifts it, for bottles across the radius range; and a
// trial is a pure function of its seed.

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

TEST(GraspTrial, ATrialIsAFunctionOfItsSeed) {
  const GraspTrialConfig config;
  const GraspTrialResult a = run_grasp_trial(APPLE_SOURCE_ROOT, 17, config);
  const GraspTrialResult b = run_grasp_trial(APPLE_SOURCE_ROOT, 17, config);
  EXPECT_EQ(a.success, b.success);
  EXPECT_EQ(a.failure, b.failure);
  EXPECT_EQ(a.radius_m, b.radius_m);
  EXPECT_EQ(a.offset_m, b.offset_m);
  EXPECT_EQ(a.time_to_stable_s, b.time_to_stable_s);
  EXPECT_EQ(a.tilt_after_grasp_rad, b.tilt_after_grasp_rad);
  // Offsets stay within their configured ranges.
  EXPECT_LE(a.offset_m.cwiseAbs().maxCoeff(), config.offset_m);
  EXPECT_LE(std::abs(a.yaw_offset_rad), config.offset_rad);
}

}  // namespace
}  // namespace apple::eval
