#pragma once
// One randomized grasp trial in simulation (`apple eval grasp`). Deterministic per seed.
//
// Single scene: one bottle of random radius and position on the storage pallet, detected through
// the noisy palm camera; the palm driven by the HQP controller to the nominal grasp pose (the middle
// of the grasp interval's shell, facing the object) disturbed by an approach offset; then the smart
// grasp (with or without the belt pull-in), the skill's lift and a hold. The moves are the skill's
// own recipes (pick_recipes.hpp: the pre-grasp, the lift, their safety level and completion
// tests); only the disturbed approach is the trial's.
//
// Dense scene: the target in the front row (towards the arm) of a block of bottles of its radius,
// its row neighbours and the three behind it at random gaps, each neighbour missing with some
// probability, the rows turned at random. Everything is the skill's: the target choice
// (skills::rank_targets: the open hand, else the pre-shaped one, or refused), the pre-grasp and the
// approach into the grasp interval with the fingers held at their pre-shape, the smart grasp (or
// the fingertip grasp, lifted clear before the pull-in), the lift and a hold. Success as above, and
// the trial counts the neighbours knocked over.
//
// Success: the executor holds the bottle at the end and it rose with the palm.

#include <Eigen/Core>

#include <cstdint>
#include <filesystem>
#include <string>

#include "apple/skills/pick_place_config.hpp"

namespace apple::eval {

enum class GraspScene : std::uint8_t { kSingle, kDense };

struct GraspTrialConfig {
  GraspScene scene = GraspScene::kSingle;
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
  // Dense scene.
  double gap_min_m = 0.0;                 // between neighbouring bottles, uniform per pair
  double gap_max_m = 0.03;
  double missing_probability = 0.25;      // each neighbour is left out with this probability
  double rows_yaw_spread_rad = 0.3;       // the rows turned from square to the arm, uniform ±
  bool pre_shape = true;                  // false: the fully open hand only (skills::TargetConfig::pre_shape)
};

struct GraspTrialResult {
  bool success = false;
  std::string failure;                  // empty on success: not_detected, approach_timeout,
                                        // knocked_over_in_approach, a GraspFailure, lift_not_reached,
                                        // slid_in_hand; dense scene also: the target choice's refusal
                                        // (blocked, facing_away, out_of_reach), pre_grasp_not_reached
  double radius_m = 0.0;                // the bottle's true radius
  Eigen::Vector3d offset_m = Eigen::Vector3d::Zero();  // palm position offset, base frame
  double yaw_offset_rad = 0.0;
  double time_to_stable_s = 0.0;        // grasp() to holding (valid when the grasp reached holding)
  double tilt_after_grasp_rad = 0.0;    // the bottle's axis from the vertical when the grasp ended (ground truth)
  bool enveloping = false;              // the executor reported an enveloping grasp
  double belt_travel_mm = 0.0;
  double slide_m = 0.0;                 // how far the bottle slid along the held axis over the lift and hold (ground truth)
  // Dense scene.
  int neighbours = 0;                   // how many stood round the target
  double row_gap_m = 0.0;               // the narrower gap to a neighbour in the target's row (+inf: neither is there)
  int neighbours_knocked_over = 0;      // tilted past 0.5 rad at the end
  double neighbour_shift_max_m = 0.0;   // the farthest a neighbour was pushed (horizontally)
  std::string hand;                     // open, pre_shaped, fingertip (empty: the target choice refused it)
  double pre_shape_rad = 0.0;
  std::string refusal;                  // the target choice's reason when it refused the target
};

/// Runs trial `seed`. `root` holds models/; `skill` supplies the grasp interval, aim, gripper
/// routine, gains and posture (the skill's defaults unless tuned). Throws what sim::World and the
/// scenario loader throw for a broken models/ folder.
[[nodiscard]] GraspTrialResult run_grasp_trial(const std::filesystem::path& root, std::uint64_t seed,
                                               const GraspTrialConfig& config, const skills::PickPlaceConfig& skill = {});

}  // namespace apple::eval
