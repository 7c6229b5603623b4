#pragma once
// The controller stack of each pick-and-place phase as a value (docs/pick_place.md, "State machine"),
// and the test that says when the phase is done. The skill, its kinematic rehearsal and
// `apple eval grasp` all build their stacks here, so what is rehearsed and evaluated is what runs.
//
// Every phase stacks: level 0 safety (joint position and velocity limits, the deck plane and the
// mast's load backrest face against the guarded link capsules, the known goods as capsules, the open
// fingers' spheres while the open hand is near goods, the held object as a capsule on the palm
// while holding); level 1 the phase's goal (a grasp interval, a point to move to, a placement
// interval); level 2 the pre-grasp waypoint; level 3 the working posture. Frames: the truck base
// (z up), the robot::Model's root.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "apple/catalog/catalog.hpp"
#include "apple/control/task_library.hpp"
#include "apple/control/task_stack.hpp"
#include "apple/core/geometry.hpp"
#include "apple/grasp/interval.hpp"
#include "apple/perception/detector.hpp"
#include "apple/robot/kinematics.hpp"
#include "apple/skills/hand_shape.hpp"
#include "apple/skills/pick_place_config.hpp"

namespace apple::skills {

enum class PickPhase : std::uint8_t {
  kSensing,   ///< joint-space move to the sensing pose, gripper opening
  kCapture,   ///< arm still: the depth frame is captured, then detection and the rehearsal run as a job
  kPreGrasp,  ///< palm to a point outside the interval on the sector's side, oriented
  kApproach,  ///< grasp interval on level 1 until the palm is inside
  kGrasp,     ///< GraspExecutor smart grasp (closing, pull-in, holding), arm holding the interval
  kLift,      ///< palm straight up, object axis vertical
  kTransfer,  ///< held object's base over the slot, above the placed goods
  kPlace,     ///< placement interval (descend into the slot)
  kRelease,   ///< GraspExecutor release (opens)
  kRetreat,   ///< palm back and up, away from the goods
  kDone,
};
[[nodiscard]] const char* to_string(PickPhase phase);

/// What the arm and gripper are, resolved once on the robot::Model from the catalogue's names:
/// which link capsules guard against what, where the open fingers are.
struct PickGeometry {
  int shoulder_link = -1;                  // the arm's reach is measured from here
  int arm_base_link = -1;                  // the layer pattern is laid out from here
  std::vector<int> guarded_capsules;       // link capsules that can reach goods and the truck
  std::vector<int> near_held_object;       // link capsules a held object can meet
  int gripper_capsule = -1;                // the gripper body
  std::vector<control::LinkSphere> open_fingers;  // spheres along the fully open fingers, on the palm link
  catalog::OpenFingerSpheres finger_spheres;      // how they are laid out (finger_spheres() for any opening)
  double finger_reach_m = 0.3;             // goods farther than this from the target stay clear of the open fingers
  grasp::Palm palm;                        // the palm's link and axes
  Plane deck;                              // the arm's capsules stay above this plane
  Plane mast;                              // and on this side of the mast's load backrest
  catalog::FingerGeometry fingers;
};

/// Resolves the catalogue's link and capsule group names on `model`. Throws robot::ModelError
/// naming a link or group the model does not have.
[[nodiscard]] PickGeometry resolve_pick_geometry(const robot::Model& model, const catalog::Catalog& catalog,
                                                 const PickPlaceConfig& config);

/// Spheres along both fingers standing straight at `opening_rad`, on the palm link: at 0 the
/// catalogue's open-finger spheres (`open_fingers`); pre-shaped, as thick as the finger body, with
/// no allowance beyond it (the pre-shaped fingers pass the neighbours by millimetres, which the
/// target choice has already checked with the exact finger outline).
[[nodiscard]] std::vector<control::LinkSphere> finger_spheres(const PickGeometry& geometry, double opening_rad);

/// The capsule round an upright good standing on `base` (truck base frame, z up).
[[nodiscard]] Capsule upright_capsule(const Eigen::Vector3d& base, double height, double radius);

/// What the arm must keep clear of, truck base frame.
struct PickScene {
  std::vector<Capsule> storage_goods;  // the target's detected neighbours (and failed targets), inflated
  std::vector<Sphere> lying_goods;     // knocked-over goods, as spheres round their points' mean
  std::vector<Capsule> neighbours;     // the neighbours within the open fingers' reach
  std::vector<Capsule> placed;         // goods placed on the layer
};

/// The detected neighbours of target `index` (within 2 × neighbour_radius_m) guard the arm as
/// storage goods, the nearer ones (within `finger_reach_m`) its open or pre-shaped fingers; `lying`
/// are the knocked-over goods.
[[nodiscard]] PickScene scene_around(std::span<const perception::DetectedCylinder> cylinders, int index, std::span<const Sphere> lying,
                                     const PickPlaceConfig& config, double finger_reach_m);

/// The object an attempt is after and how the palm comes to it.
struct PickTarget {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();    // as detected
  Cylinder object;                                     // upright, base at the bottom, axis up
  Eigen::Vector3d approach = Eigen::Vector3d::UnitX(); // horizontal unit, from the axis towards the palm
  bool upside_down = false;                            // palm's vertical axis against the object's
  HandShape hand;                                      // fully open or pre-shaped (targets.hpp chose it)
  grasp::CylinderInterval interval;                    // round `object`, described from its top when upside down
  Eigen::Vector3d pre_grasp = Eigen::Vector3d::Zero(); // palm origin waypoint outside the interval
};

/// The target for `object` approached along `approach` within `sector` with `hand`: its grasp
/// interval and its pre-grasp point, low on the object. The open hand's shell is the interval
/// configuration's (λ₂ of the whole bottle surface, r²/2, from the fitted radius: a one-sided view's
/// spread would shrink the shell until the open fingers cannot reach it); a pre-shaped hand's is
/// its own band and approach cone.
[[nodiscard]] PickTarget make_pick_target(const Cylinder& object, const Eigen::Vector3d& center, const Eigen::Vector3d& approach,
                                          const grasp::Sector& sector, const HandShape& hand, bool upside_down,
                                          const PickPlaceConfig& config);

/// The object in the hand, fixed on the palm: estimated when the grasp reached holding.
struct HeldObject {
  Eigen::Vector3d base_in_palm = Eigen::Vector3d::Zero();
  Eigen::Vector3d axis_in_palm = Eigen::Vector3d::UnitZ();
  double radius_m = 0.0;
  double height_m = 0.0;
};

/// A point on the robot and where a move phase takes it; the phase is done within a tolerance.
struct MoveGoal {
  control::LinkPoint point;
  Eigen::Vector3d target = Eigen::Vector3d::Zero();
};

/// Everything a phase's stack is made of.
struct PhaseContext {
  const PickGeometry& geometry;
  const PickPlaceConfig& config;
  const PickScene& scene;
  const PickTarget* target = nullptr;     // from pre-grasp to release
  const HeldObject* held = nullptr;       // from lift to release
  std::optional<Eigen::Vector3d> slot;    // transfer and place: the slot's surface point
  Eigen::Isometry3d T_base_palm = Eigen::Isometry3d::Identity();  // at the phase's entry
  bool after_failure = false;             // the attempt failed: the open hand may still be round the object
};

struct PhaseStack {
  control::TaskStack tasks;
  std::optional<MoveGoal> move;           // the move phases' level-1 point
};

/// Level 0 of every phase. `near_storage`: the storage goods and lying goods guard the arm;
/// `open_fingers`: the fingers' spheres keep off the target's neighbours, fully open ones, or, with
/// `pre_shaped` and a pre-shaped target, the fingers at its pre-shape.
[[nodiscard]] control::TaskStack safety_tasks(const PhaseContext& context, bool near_storage, bool open_fingers, bool pre_shaped = false);
/// The held object as a capsule on the palm, kept off the arm's own links, the mast and the placed goods.
[[nodiscard]] control::TaskStack held_object_tasks(const PhaseContext& context);

[[nodiscard]] PhaseStack sensing_stack(const PhaseContext& context);
[[nodiscard]] PhaseStack pre_grasp_stack(const PhaseContext& context);
[[nodiscard]] PhaseStack approach_stack(const PhaseContext& context);
[[nodiscard]] PhaseStack grasp_stack(const PhaseContext& context);     // the approach's interval, the fingers closing
[[nodiscard]] PhaseStack lift_stack(const PhaseContext& context);
[[nodiscard]] PhaseStack transfer_stack(const PhaseContext& context);
[[nodiscard]] PhaseStack place_stack(const PhaseContext& context);     // also the release's
[[nodiscard]] PhaseStack retreat_stack(const PhaseContext& context);
/// The stack of `phase`; capture and done hold the safety level only.
[[nodiscard]] PhaseStack phase_stack(PickPhase phase, const PhaseContext& context);

/// Where a placement interval puts the held object's base: over `slot`.
[[nodiscard]] grasp::PlacementInterval placement_interval(const Eigen::Vector3d& slot, const HeldObject& held);
/// The held object where it stands now relative to the palm (the rehearsal's estimate: the
/// pull-in draws it in by a centimetre or two).
[[nodiscard]] HeldObject held_where_it_stands(const Cylinder& object, const Eigen::Isometry3d& T_base_palm);
/// The object the fingers hold at `opening_rad`: where it stood, drawn in along the palm's x axis to
/// where the pads hold a cylinder of its radius (gripper::held_axis_x).
[[nodiscard]] HeldObject held_in_hand(const Cylinder& object, const Eigen::Isometry3d& T_base_palm, const catalog::FingerGeometry& fingers,
                                      double opening_rad);

// Completion tests, shared by the skill and its rehearsal.

/// Distance (m) of the goal's point from its target at the kinematics in `data`.
[[nodiscard]] double move_error(const robot::KinematicsData& data, const MoveGoal& goal);
/// The pre-grasp waypoint is reached: oriented (level 1 met) and near the point (level 2): within
/// `waypoint_tolerance_m`, for a pre-shaped `target` within `pre_shaped_waypoint_tolerance_m` (its
/// fingers come in straight from there, millimetres beside the neighbours).
[[nodiscard]] bool pre_grasp_reached(const robot::KinematicsData& data, const MoveGoal& goal, const std::vector<double>& level_violation,
                                     const PickTarget& target, const TargetConfig& config);

}  // namespace apple::skills
