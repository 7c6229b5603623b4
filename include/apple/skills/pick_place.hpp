#pragma once
// PickPlaceSkill: the commissioning cycle of the paper (sections III-C to III-E) as a skill. Time, the
// arm and gripper states and, when it asked for one, a palm depth frame go in; joint velocities, a
// gripper command and frame requests come out.
//
//   sensing ─► capture ─► (plan: a job) ─► pre_grasp ─► approach ─► grasp ─► lift ─► transfer ─► place
//      ▲                     │ nothing pickable: done           │ fail           │ fail    │
//      │                     ▼                                  ▼                ▼         ▼
//      └──────────── retreat ◄──────────────────── (open, retry from a fresh detection) ◄ release
//
// Each phase runs the HQP ArmController on its recipe (pick_recipes.hpp). Detection, target choice
// and the kinematic rehearsal of the cycle take tens to hundreds of milliseconds: they run as a
// CyclePlanner job on the runtime::JobRunner while the arm holds still in capture, and the tick only
// polls it. Frames: everything in the truck base frame (z up), the robot::Model's root.

#include <Eigen/Core>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "apple/catalog/catalog.hpp"
#include "apple/control/arm_controller.hpp"
#include "apple/gripper/grasp_executor.hpp"
#include "apple/runtime/jobs.hpp"
#include "apple/skills/cycle_planner.hpp"
#include "apple/skills/pick_place_config.hpp"
#include "apple/skills/pick_recipes.hpp"
#include "apple/skills/skill.hpp"

namespace apple::skills {

enum class DoneReason : std::uint8_t {
  kNone,
  kPicksReached,      ///< config.picks objects placed
  kNothingPickable,   ///< the last detection had no pickable object
  kTooManyFailures,   ///< max_consecutive_failures attempts in a row failed
  kPatternFull,       ///< every slot of the layer is used
};
[[nodiscard]] const char* to_string(DoneReason reason);

struct PickRecord {
  double start_s = 0.0;           // sensing of the successful attempt's cycle began
  double holding_s = 0.0;         // the grasp reached holding
  double end_s = 0.0;             // retreat done
  double grasp_duration_s = 0.0;  // grasp() to holding
  int attempts = 1;
  Eigen::Vector3d object_in_base = Eigen::Vector3d::Zero();
  Eigen::Vector3d slot_in_base = Eigen::Vector3d::Zero();
  bool enveloping = false;
  bool upside_down = false;       // grasped with the palm's vertical axis against the object's
};

class PickPlaceSkill final : public Skill {
 public:
  /// `model` and `jobs` must outlive the skill. Throws std::invalid_argument naming the value for a
  /// configuration that cannot work (q_sensing or q_work of the wrong size, q_sensing outside the
  /// limits), robot::ModelError for a model without the catalogue's links, and std::invalid_argument
  /// for a pallet name the catalogue does not have.
  PickPlaceSkill(const robot::Model& model, const catalog::Catalog& catalog, const PickPlaceConfig& config, runtime::JobRunner& jobs);
  ~PickPlaceSkill() override;
  PickPlaceSkill(const PickPlaceSkill&) = delete;
  PickPlaceSkill& operator=(const PickPlaceSkill&) = delete;

  [[nodiscard]] const char* name() const override { return "pick_place"; }
  /// One tick; call every config.motion.control_period_s (the output's joint velocities hold until
  /// the next tick).
  [[nodiscard]] const SkillOutput& tick(const SkillInput& input) override;
  [[nodiscard]] const char* phase_name() const override { return to_string(phase_); }
  [[nodiscard]] const std::string& event() const override { return event_; }

  [[nodiscard]] PickPhase phase() const { return phase_; }
  [[nodiscard]] DoneReason done_reason() const { return progress_.done_reason; }
  [[nodiscard]] const std::vector<PickRecord>& picks() const { return progress_.picks; }
  [[nodiscard]] const std::vector<Incident>& incidents() const { return progress_.incidents; }
  /// The controller's stack at the last tick of the last failed attempt, rows named by task, for
  /// `apple hqp solve` (empty before any failure).
  [[nodiscard]] const hqp::StackFile& failed_attempt_stack() const { return progress_.failed_attempt_stack; }
  /// The last plan's detection (valid once detected() was true).
  [[nodiscard]] const perception::DetectionResult& last_detection() const { return plan_.detection; }
  /// The last tick took a finished plan: a detection and target choice completed.
  [[nodiscard]] bool detected() const { return detected_; }
  /// The last tick ran the HQP controller.
  [[nodiscard]] bool controller_ticked() const { return controller_ticked_; }
  /// Per-level violations of the last controller tick (empty before the first).
  [[nodiscard]] const std::vector<double>& level_violation() const { return controller_result_.level_violation; }
  [[nodiscard]] const gripper::GraspTick& grasp_tick() const { return grasp_tick_; }
  [[nodiscard]] const PickPlaceConfig& config() const { return config_; }
  [[nodiscard]] const PickGeometry& geometry() const { return geometry_; }
  /// The current attempt's target (valid from pre-grasp to release).
  [[nodiscard]] const PickTarget& target() const { return attempt_.target; }
  [[nodiscard]] const std::vector<Eigen::Vector3d>& slots() const { return slots_; }
  /// The held object in the palm frame, estimated when the grasp reached holding (lift to release).
  [[nodiscard]] const std::optional<HeldObject>& held() const { return attempt_.held; }

 private:
  /// What the skill has done over the whole task.
  struct Progress {
    std::vector<PickRecord> picks;
    std::vector<Incident> incidents;
    std::vector<bool> slot_filled;             // per slot of slots_
    std::vector<Eigen::Vector3d> skipped_objects;
    int consecutive_failures = 0;
    DoneReason done_reason = DoneReason::kNone;
    hqp::StackFile failed_attempt_stack;
  };
  /// The attempt in progress, from the plan to the retreat.
  struct Attempt {
    PickTarget target;
    std::size_t slot = 0;                      // the first free slot its rehearsal reached
    std::optional<HeldObject> held;
    int attempts = 0;                          // failed attempts on this object so far
    std::optional<Eigen::Vector3d> failed_object;  // the object of the last failed attempt
    bool failed = false;                       // this attempt failed (retreating with an open hand)
    double cycle_start_s = 0.0;
    double grasp_start_s = 0.0;
    double holding_s = 0.0;
  };

  void enter(PickPhase phase, const SkillInput& input, std::string event);
  void fail_attempt(Reason reason, std::string text, const SkillInput& input);
  void start_planning(const SkillInput& input);
  void take_plan(const SkillInput& input);
  void run_controller(const JointVector& q);
  [[nodiscard]] const Eigen::Isometry3d& T_base_palm(const JointVector& q);
  [[nodiscard]] double move_error_at(const JointVector& q);
  [[nodiscard]] double idle_opening_rad() const;
  [[nodiscard]] bool pre_shaping(const SkillInput& input) const;  // the fingers still closing to the target's pre-shape
  void finish_retreat(const SkillInput& input);

  // Set-up: immutable after construction. The planner keeps references to config_ and geometry_.
  const robot::Model& model_;
  PickPlaceConfig config_;
  PickGeometry geometry_;
  std::vector<Eigen::Vector3d> slots_;
  JointVector qd_max_;

  // Per-tick machinery, touched only by tick().
  control::ArmController controller_;
  control::ArmTickResult controller_result_;
  robot::KinematicsData kinematics_;
  gripper::GraspExecutor executor_;
  gripper::GraspTick grasp_tick_;

  // Deliberation: the planner and its request and plan belong to the job while it runs.
  runtime::JobRunner& jobs_;
  CyclePlanner planner_;
  PlanRequest request_;
  CyclePlan plan_;
  std::optional<runtime::JobId> planning_;

  Progress progress_;
  Attempt attempt_;
  PickScene scene_;  // what the arm keeps clear of: the plan's goods round the target, the placed goods

  // The phase machine.
  PickPhase phase_ = PickPhase::kSensing;
  bool first_tick_ = true;
  bool controller_fault_ = false;
  bool detected_ = false;
  bool controller_ticked_ = false;
  double phase_start_s_ = 0.0;
  double inside_since_s_ = -1.0;
  std::optional<MoveGoal> move_;  // the move phases' level-1 point
  std::string event_;
  SkillOutput out_;
};

}  // namespace apple::skills
