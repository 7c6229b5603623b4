#pragma once
// CyclePlanner: the deliberation of a pick cycle, run as a job off the control tick (it takes tens
// to hundreds of milliseconds). From one palm depth frame it detects the objects (Algorithm 1),
// ranks the targets (targets.hpp) and rehearses each candidate's whole cycle, pre-grasp to place,
// on the kinematics alone with the skill's own phase stacks and completion tests (pick_recipes.hpp):
// palm upright, then upside down (the hand is symmetric under a half turn about its approach axis),
// each free slot in the pattern's order. The first candidate whose rehearsal completes is the plan
// (docs/pick_place.md, "Rehearsal").
//
// The planner owns its controller, kinematics and detector workspace, so it shares nothing mutable
// with the tick: the skill copies what the plan needs into a PlanRequest before it starts the job and
// reads the CyclePlan only once the job is done.

#include <Eigen/Core>

#include <optional>
#include <string>
#include <vector>

#include "apple/control/arm_controller.hpp"
#include "apple/interfaces/depth_camera.hpp"
#include "apple/perception/detector.hpp"
#include "apple/runtime/jobs.hpp"
#include "apple/skills/pick_recipes.hpp"
#include "apple/skills/targets.hpp"

namespace apple::skills {

/// A failed attempt or a skipped object, with when and where.
struct Incident {
  Reason reason = Reason::kNone;
  std::string text;
  double time_s = 0.0;
  Eigen::Vector3d object_in_base = Eigen::Vector3d::Zero();  // object centre, base frame
  bool skipped = false;  // true: the object is given up (not retried); false: an attempt failed
};

/// What the plan starts from: copied by the skill when it starts the job.
struct PlanRequest {
  const interfaces::DepthFrame* frame = nullptr;  // valid until the job ends (SkillInput::frame)
  double now_s = 0.0;                              // stamps the incidents
  JointVector q;                                   // the arm, still, at capture
  std::vector<Eigen::Vector3d> skipped_objects;    // not to pick again (base frame centres)
  std::vector<Eigen::Vector3d> slots;              // the layer's slots
  std::vector<bool> slot_filled;                   // per slot
  std::vector<Capsule> placed;                     // the placed goods, obstacles of the rehearsal
};

enum class PlanOutcome : std::uint8_t {
  kTarget,          ///< `target`, `scene` and `slot` are set
  kNothingPickable, ///< no upright object, or none whose rehearsal completed; `event` says which
  kCancelled,       ///< the job was cancelled before it finished
};

struct CyclePlan {
  PlanOutcome outcome = PlanOutcome::kNothingPickable;
  perception::DetectionResult detection;
  std::vector<Incident> incidents;                 // new skipped objects (lying, out of reach, no approach, ...)
  std::vector<Eigen::Vector3d> new_skipped;        // their centres
  PickTarget target;
  PickScene scene;                                 // storage and lying goods round the target (placed: empty)
  std::size_t slot = 0;                            // the first free slot the rehearsal reached
  std::string event;                               // one line for the progress log
};

class CyclePlanner {
 public:
  /// `model` must outlive the planner.
  CyclePlanner(const robot::Model& model, const PickGeometry& geometry, const PickPlaceConfig& config);

  /// Fills `plan` (reusing its storage). Checks `cancel` between candidates.
  void plan(const PlanRequest& request, const runtime::CancelToken& cancel, CyclePlan& plan);

 private:
  /// Runs pre-grasp, approach, lift, then transfer and place for each free slot, on the kinematics
  /// from `q`: kDone with `slot` set, or the first phase that did not complete (for the first free slot).
  [[nodiscard]] PickPhase rehearse(const PlanRequest& request, const PickTarget& target, const PickScene& scene, std::size_t& slot);
  /// Runs `phase`'s stack from `q` until `done(q)` or `timeout_s`; false on a timeout or a bad task.
  template <typename Done>
  bool run(PickPhase phase, const PhaseContext& context, double timeout_s, JointVector& q, std::optional<MoveGoal>& move, Done done);

  const robot::Model& model_;
  const PickGeometry& geometry_;
  const PickPlaceConfig& config_;
  control::ArmController controller_;
  robot::KinematicsData kinematics_;
  perception::DetectorWorkspace detector_workspace_;
  JointVector qd_max_;
};

}  // namespace apple::skills
