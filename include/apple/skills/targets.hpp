#pragma once
// Target choice and placement slots of the pick-and-place mission, in the truck base frame (z up).
//
// An object is pickable when (1) the open Velvet fingers, which stand out sideways from the palm,
// find an approach direction θ (horizontal, from the object axis towards the palm) at least
// `finger_clearance_rad` from the direction of every neighbour within `neighbour_radius_m`, (2) θ is
// within `max_facing_angle_rad` of the direction to the arm's shoulder, and (3) the wrist point of
// the grasp, `wrist_behind_palm_m` behind the palm at the interval's centre, is within the arm's
// reach of the shoulder, and (4) the fingers, closing from fully open to the pad contact with the
// palm at the shell's middle, pass every neighbour by `sweep_clearance_m`
// (gripper::closing_sweep_clearance): a neighbour in that fan would be pushed over.
//
// Where the open hand finds no such direction and `pre_shape` is on, the pre-shaped hand is tried
// (hand_shape.hpp): per direction within `pre_shaped_max_facing_angle_rad` of the shoulder's, the
// palm distance from the axis is scanned outwards from where a pre-shape exists (5 mm steps) to
// where the pads' contact leaves the fingertips; the pre-shape is the most closed opening whose pads
// clear the target by `pre_shape_margin_m` at the shell's inner radius; the fingers must pass every
// neighbour by `pre_shaped_clearance_m` closing to the pre-shape at the pre-grasp point, while the
// palm comes in from there (gripper::approach_clearance), while they close to the contact at the
// shell's outer radius, while they open again as the belts draw the target in
// (gripper::pull_in_clearance, the palm still), and while the distal phalanges wrap round it
// (gripper::wrap_clearance) from where that starts to the end of the pull-in; both the grasp's and
// the pre-grasp point's wrist must be within reach. The nearest such distance is taken, in the
// direction nearest the shoulder's. The open hand's choice checks the wrap too. (Lifting the target
// on its fingertips before the pull-in was tried in simulation: the two-point pinch let the bottle
// turn over; advancing the palm onto it during the pull-in ended the pull-in early, the distal
// phalanges reading as wrapped while the bottle was still at the fingertips.)
//
// Directions are sampled at 1 degree (360 samples, obviously correct); the
// chosen θ is the sample nearest the shoulder direction whose free arc holds a sector of
// `sector_half_angle_rad` each side (or the widest free arc if none does). Pickable objects are
// ranked open-hand targets first, then by the wrist's distance from the shoulder, nearest first.

#include <Eigen/Core>

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "apple/grasp/interval.hpp"
#include "apple/gripper/finger_geometry.hpp"
#include "apple/skills/hand_shape.hpp"
#include "apple/skills/pick_place_config.hpp"
#include "apple/perception/detector.hpp"

namespace apple::skills {

/// Why an object is not picked, or why an attempt failed.
enum class Reason : std::uint8_t {
  kNone,
  kNothingDetected,   ///< the detector found no upright cylinder (or no pallet plane)
  kOutOfReach,        ///< the wrist point of every free approach is outside the arm's reach
  kBlocked,           ///< neighbours leave no approach direction for the open or the pre-shaped fingers
  kFacingAway,        ///< the only free approaches point away from the arm
  kNoApproach,        ///< the kinematic rehearsal of the cycle (pre-grasp to place) did not complete
  kLying,             ///< a cluster that is not upright (a knocked-over bottle)
  kApproachTimeout,   ///< the palm did not enter the grasp interval in time
  kNothingInside,     ///< the fingers closed on nothing: the object is gone
  kSlipped,           ///< the object left the hand after the grasp
  kOverCurrent,       ///< the opening motor reached UT: released, the device protected
  kGripperTimeout,    ///< a grasp or release phase timed out
  kMotionTimeout,     ///< lift, transfer, place or retreat did not converge in time
  kControllerFault,   ///< a task produced NaN or an invalid set
  kDriverFault,       ///< a driver rejected a command
};
[[nodiscard]] const char* to_string(Reason reason);

struct Candidate {
  int index = -1;                         // into the detected cylinders
  Reason reason = Reason::kNone;          // kNone when pickable
  Eigen::Vector3d approach = Eigen::Vector3d::UnitX();  // horizontal unit, from the axis to the palm
  grasp::Sector sector;                   // the truncated interval around `approach`
  HandShape hand;                         // fully open, or pre-shaped for the gaps round the target
  double wrist_reach_m = 0.0;             // shoulder to wrist point
  std::string text;                       // human-readable detail of `reason`
};

/// Every cylinder, pickable ones first (nearest wrist first), then the others with their reason.
/// `p_shoulder` in the base frame; `cylinders` in the base frame; `excluded` are object positions
/// (base frame) not to pick (skipped before), matched within `same_object_m` horizontally.
[[nodiscard]] std::vector<Candidate> rank_targets(std::span<const perception::DetectedCylinder> cylinders,
                                                  const Eigen::Vector3d& p_shoulder,
                                                  std::span<const Eigen::Vector3d> excluded,
                                                  const grasp::CylinderIntervalConfig& interval,
                                                  const catalog::FingerGeometry& finger,
                                                  const TargetConfig& config);

/// The slot positions (base frame, on the deck top) of one layer round the pallet deck's centre
/// `p_deck_center` (base frame), farthest from `p_arm_base` first.
[[nodiscard]] std::vector<Eigen::Vector3d> layer_slots(const LayerPattern& pattern, const Eigen::Vector3d& p_deck_center,
                                                       const Eigen::Vector3d& p_arm_base);

}  // namespace apple::skills
