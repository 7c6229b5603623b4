#pragma once
// PickPlaceMission: the commissioning cycle of the paper (sections III-C to III-E) as one tick
// function. Time, the arm and gripper states and, when it asked for one, a depth frame go in; joint
// velocities, a gripper command and requests come out. No clock, thread, driver or log inside, so
// scripted inputs test every transition and the same object runs the real truck.
//
//   sensing ─► capture ─► (detect, choose) ─► pre_grasp ─► approach ─► grasp ─► lift ─► transfer ─► place
//      ▲                      │ nothing pickable: done        │ fail           │ fail    │
//      │                      ▼                               ▼                ▼         ▼
//      └──────────── retreat ◄─────────────────── (open, retry from a fresh detection) ◄ release
//
// Every phase runs the HQP ArmController with the same level 0 (joint position and velocity
// limits, the deck plane, the truck's mast plane, known goods as capsules against the arm's link
// capsules and gripper body, and, while the hand is open near goods, spheres along the open
// fingers against them; while holding, the held object as a capsule on the palm against the arm's
// links, the placed goods and the mast), the phase's goal on level 1 (grasp interval, lift point,
// placement interval, ...) and a posture below. "Choose" rehearses each candidate's whole cycle on
// the kinematics (palm upright, then upside down; each free slot) before the arm moves
// (docs/mission.md, "Rehearsal"). Frames: everything in the truck base frame (z up), the
// robot::Model's root.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "apple/control/arm_controller.hpp"
#include "apple/control/task_library.hpp"
#include "apple/grasp/interval.hpp"
#include "apple/gripper/grasp_executor.hpp"
#include "apple/mission/config.hpp"
#include "apple/mission/target.hpp"
#include "apple/perception/depth_camera.hpp"
#include "apple/perception/detector.hpp"
#include "apple/robot/arm_driver.hpp"
#include "apple/robot/kinematics.hpp"

namespace apple::mission {

enum class Phase : std::uint8_t {
  kSensing,   ///< joint-space move to the sensing pose, gripper opening
  kCapture,   ///< arm still: waiting for the requested depth frame, then detect and choose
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
[[nodiscard]] const char* to_string(Phase phase);

enum class DoneReason : std::uint8_t {
  kNone,
  kPicksReached,      ///< config.picks objects placed
  kNothingPickable,   ///< the last detection had no pickable object
  kTooManyFailures,   ///< max_consecutive_failures attempts in a row failed
  kPatternFull,       ///< every slot of the layer is used
};
[[nodiscard]] const char* to_string(DoneReason reason);

struct MissionInput {
  double now_s = 0.0;                           // s, non-decreasing
  robot::ArmState arm;
  gripper::GripperState gripper;
  const perception::DepthFrame* frame = nullptr;  // the frame asked for by request_frame, once
};

struct MissionOutput {
  robot::ArmCommand arm{.mode = robot::ArmCommandMode::kVelocity, .q = {}, .qd = {}};  // within the limits
  gripper::GripperCommand gripper;
  bool request_frame = false;     // capture a depth frame and pass it in the next input
  bool phase_changed = false;     // the phase differs from the last tick's
  bool detected = false;          // this tick ran the detector on input.frame
  bool controller_ticked = false; // this tick ran the HQP controller
};

/// A failed attempt or a skipped object, with when and where.
struct Incident {
  Reason reason = Reason::kNone;
  std::string text;
  double time_s = 0.0;
  Eigen::Vector3d object_in_base = Eigen::Vector3d::Zero();  // object centre, base frame
  bool skipped = false;  // true: the object is given up (not retried); false: an attempt failed
};

struct PickRecord {
  double start_s = 0.0;       // sensing of the successful attempt's cycle began
  double holding_s = 0.0;     // the grasp reached holding
  double end_s = 0.0;         // retreat done
  double grasp_duration_s = 0.0;  // grasp() to holding
  int attempts = 1;
  Eigen::Vector3d object_in_base = Eigen::Vector3d::Zero();
  Eigen::Vector3d slot_in_base = Eigen::Vector3d::Zero();
  bool enveloping = false;
  bool upside_down = false;   // grasped with the palm's vertical axis against the object's
};

class PickPlaceMission {
 public:
  /// `model` must outlive the mission. Throws std::invalid_argument naming the value for a
  /// configuration that cannot work (q_sensing of the wrong size or outside the limits, a
  /// non-positive control period, an empty layer pattern) and for a model without the frames
  /// palm, iiwa_link_2 and iiwa_link_6 (robot::ModelError).
  PickPlaceMission(const robot::Model& model, const MissionConfig& config);

  /// One tick. Call every config.motion.control_period_s (the output's joint velocities hold until
  /// the next tick).
  [[nodiscard]] const MissionOutput& tick(const MissionInput& input);

  [[nodiscard]] Phase phase() const { return phase_; }
  [[nodiscard]] DoneReason done_reason() const { return done_reason_; }
  [[nodiscard]] const std::string& event() const { return event_; }  // what the last phase change did
  [[nodiscard]] const std::vector<PickRecord>& picks() const { return picks_; }
  [[nodiscard]] const std::vector<Incident>& incidents() const { return incidents_; }
  /// The controller's stack at the last tick of the last failed attempt, rows named by task, for
  /// `apple hqp solve` (empty before any failure).
  [[nodiscard]] const hqp::StackFile& failed_attempt_stack() const { return failed_attempt_stack_; }
  [[nodiscard]] const perception::DetectionResult& last_detection() const { return detection_; }
  /// Per-level violations of the last controller tick (empty before the first).
  [[nodiscard]] const std::vector<double>& level_violation() const { return controller_result_.level_violation; }
  [[nodiscard]] const gripper::GraspTick& grasp_tick() const { return grasp_tick_; }
  [[nodiscard]] const MissionConfig& config() const { return config_; }
  /// The current target's interval (valid from approach to grasp).
  [[nodiscard]] const grasp::CylinderInterval& target_interval() const { return interval_; }
  [[nodiscard]] const std::vector<Eigen::Vector3d>& slots() const { return slots_; }
  /// The held object's base point and axis in the palm frame, estimated when the grasp reached
  /// holding (held_object_in_palm); valid from lift to release.
  [[nodiscard]] const Eigen::Vector3d& object_base_in_palm() const { return object_base_in_palm_; }
  [[nodiscard]] const Eigen::Vector3d& object_axis_in_palm() const { return object_axis_in_palm_; }

 private:
  void enter(Phase phase, const MissionInput& input, std::string event);
  void fail_attempt(Reason reason, std::string text, const MissionInput& input);
  void detect_and_choose(const MissionInput& input);
  /// Sets the target (interval, obstacles, pre-grasp point) for `candidate`; `upside_down` grasps
  /// with the palm's vertical axis against the object's.
  void prepare_target(const Candidate& candidate, bool upside_down);
  /// Runs pre-grasp, approach, lift, transfer and place on the kinematics alone from `input.arm.q`
  /// (no physics; the same stacks, completion tests and timeouts as tick; the object held where
  /// the palm met it), transfer and place for each free slot in the pattern's order: the first
  /// phase that did not complete (for the first free slot), or kDone with slot_ set to the slot.
  [[nodiscard]] Phase rehearse_cycle(const MissionInput& input);
  void add_safety(bool with_storage_goods, bool with_open_fingers);
  void add_held_object();
  void add_open_fingers_near_placed(const Eigen::Vector3d& p_palm);
  void add_posture();
  void build_stack(Phase phase, const MissionInput& input);
  void run_controller(const robot::JointVector& q);
  [[nodiscard]] Eigen::Isometry3d T_base_palm(const robot::JointVector& q);
  [[nodiscard]] double move_error(const robot::JointVector& q);

  const robot::Model& model_;
  MissionConfig config_;
  int palm_link_ = -1;
  int shoulder_link_ = -1;
  grasp::Palm palm_;
  control::ArmController controller_;
  control::ArmTickResult controller_result_;
  robot::KinematicsData kinematics_;
  gripper::GraspExecutor executor_;
  gripper::GraspTick grasp_tick_;
  perception::DetectorWorkspace detector_workspace_;
  perception::DetectionResult detection_;
  robot::JointVector qd_max_;

  Phase phase_ = Phase::kSensing;
  bool first_tick_ = true;
  bool phase_changed_ = false;
  bool controller_fault_ = false;
  double phase_start_s_ = 0.0;
  double inside_since_s_ = -1.0;
  DoneReason done_reason_ = DoneReason::kNone;
  std::string event_;
  MissionOutput out_;

  // The current attempt.
  double cycle_start_s_ = 0.0;
  double grasp_start_s_ = 0.0;
  double holding_s_ = 0.0;
  int attempts_ = 0;                 // on the current object
  int consecutive_failures_ = 0;
  std::size_t placed_before_attempt_ = 0;  // picks_.size() when the attempt began
  Eigen::Vector3d target_center_ = Eigen::Vector3d::Zero();
  std::vector<Capsule> storage_goods_;   // detected neighbours of the target, base frame
  std::vector<Sphere> lying_goods_;      // rejected (not upright) clusters
  std::vector<Capsule> neighbour_capsules_;  // the neighbours within reach of the open fingers
  Cylinder target_object_;              // the target as detected (base at the bottom, axis up)
  bool upside_down_ = false;            // the current attempt grasps with the palm upside down
  grasp::CylinderInterval interval_;     // round target_object_, described from its top when upside down
  Eigen::Vector3d approach_ = Eigen::Vector3d::UnitX();   // horizontal, axis towards the palm
  Eigen::Vector3d object_base_in_palm_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d object_axis_in_palm_ = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d retreat_target_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d pre_grasp_ = Eigen::Vector3d::Zero();
  // The level-1 point of the move phases (pre-grasp, lift, transfer, retreat): a point on the palm
  // and where it should go, base frame.
  control::LinkPoint move_point_;
  Eigen::Vector3d move_target_ = Eigen::Vector3d::Zero();
  bool holding_object_ = false;
  std::optional<Eigen::Vector3d> failed_object_;  // the object of the last failed attempt

  std::vector<Eigen::Vector3d> slots_;
  std::vector<bool> slot_filled_;  // per slot of slots_
  std::size_t slot_ = 0;           // the current attempt's slot: the first free one its rehearsal reaches
  std::vector<Eigen::Vector3d> skipped_objects_;
  std::vector<PickRecord> picks_;
  std::vector<Incident> incidents_;
  hqp::StackFile failed_attempt_stack_;
};

}  // namespace apple::mission
