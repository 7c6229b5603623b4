#pragma once
// One randomized grasp trial in simulation (`apple eval grasp`): a single bottle of random radius
// and position on the storage pallet, detected through the noisy palm camera; the palm driven by
// the HQP controller to the nominal grasp pose (the middle of the grasp interval's shell, facing
// the object) disturbed by an approach offset; then the smart grasp (with or without the belt
// pull-in), the skill's lift and a hold. Success: the executor holds the bottle at the end and it
// rose with the palm. The moves the skill makes are the skill's own recipes (pick_recipes.hpp: the
// pre-grasp, the lift, their safety level and completion tests); only the disturbed approach is the
// trial's. Deterministic per seed.

#include <Eigen/Core>

#include <cstdint>
#include <filesystem>
#include <string>

#include "apple/skills/pick_place_config.hpp"

namespace apple::eval {

struct GraspTrialConfig {
  double radius_min_m = 0.025;            // bottle radii, uniform: the Velvet fingers' range for
  double radius_max_m = 0.040;            // an enveloping grasp (the bottle between the pads)
  Eigen::Vector2d nominal_xy{0.75, -1.1}; // m, base frame: the bottle's nominal place on the deck
  double position_spread_m = 0.05;        // uniform ± around it, per axis
  double offset_m = 0.02;                 // palm position offset from the nominal pose, uniform ± per axis
  double offset_rad = 10.0 * M_PI / 180;  // palm yaw offset about the vertical, uniform ±
  bool pull_in = true;                    // false: the belts stay still (GraspExecutorConfig::belt_speed_mm_s = 0)
  double pre_grasp_back_m = 0.06;         // the palm comes in along its approach axis from this far back
  double approach_timeout_s = 6.0;
  double lift_m = 0.10;                   // the skill's lift, this high: the grasp is judged, not the transfer
  double hold_s = 1.0;                    // after the lift
  double min_lift_m = 0.05;               // the palm rose at least this much (else the arm could not lift)
  double max_slide_m = 0.01;              // and the bottle slid at most this far in the hand, along the held axis
};

struct GraspTrialResult {
  bool success = false;
  std::string failure;                  // empty on success: not_detected, approach_timeout,
                                        // knocked_over_in_approach, a GraspFailure, lift_not_reached,
                                        // slid_in_hand
  double radius_m = 0.0;                // the bottle's true radius
  Eigen::Vector3d offset_m = Eigen::Vector3d::Zero();  // palm position offset, base frame
  double yaw_offset_rad = 0.0;
  double time_to_stable_s = 0.0;        // grasp() to holding (valid when the grasp reached holding)
  double tilt_after_grasp_rad = 0.0;    // the bottle's axis from the vertical when the grasp ended (ground truth)
  bool enveloping = false;              // the executor reported an enveloping grasp
  double belt_travel_mm = 0.0;
  double slide_m = 0.0;                 // how far the bottle slid along the held axis over the lift and hold (ground truth)
};

/// Runs trial `seed`. `root` holds models/; `skill` supplies the grasp interval, aim, gripper
/// routine, gains and posture (the skill's defaults unless tuned). Throws what sim::World and the
/// scenario loader throw for a broken models/ folder.
[[nodiscard]] GraspTrialResult run_grasp_trial(const std::filesystem::path& root, std::uint64_t seed,
                                               const GraspTrialConfig& config, const skills::PickPlaceConfig& skill = {});

}  // namespace apple::eval
