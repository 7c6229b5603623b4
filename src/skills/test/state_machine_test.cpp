// The pick-and-place skill without a simulator: a kinematic arm (joint velocities
// integrated exactly), a scripted hand (its fingers stop at the angle where the object's pads meet,
// or close fully on nothing) and a palm camera rendered by perception's synthetic scene. Every run
// is deterministic; the tests assert the phase sequence, the retry bound and the reasons.

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <optional>
#include <vector>

#include "apple/skills/pick_place.hpp"
#include "apple/perception/synthetic.hpp"

namespace apple::skills {

void PrintTo(PickPhase phase, std::ostream* os) { *os << to_string(phase); }  // readable failures

namespace {

constexpr double kDeckTop = 0.144;  // m, the storage pallet's deck (base frame = hall frame here)

/// A hand whose opening follows its command at 2 rad/s: in a position move it draws the cap only
/// when blocked, in current mode it closes until blocked and draws the set-point; blocked means at
/// `object_rad` (when the hand holds something) or at the 1.57 rad stop. Blocked on the object
/// above 440 mA, the distal phalanges wrap to 0.3 rad. The belts run at their commanded speed.
class ScriptedHand {
 public:
  std::optional<double> object_rad;  // opening at which the pads meet the object; none: empty

  void step(const interfaces::GripperCommand& command, double dt) {
    const double stop = object_rad ? *object_rad : kClosedRad;
    const double target = command.mode == interfaces::OpeningMode::kPosition ? std::min(command.opening_rad, stop)
                          : command.opening_current_mA > 0.0             ? stop
                                                                          : state.opening_rad;
    const double step = std::clamp(target - state.opening_rad, -kSpeedRadS * dt, kSpeedRadS * dt);
    state.opening_rad += step;
    const bool closing_blocked = target >= stop - 1e-9 && std::abs(state.opening_rad - stop) < 1e-9 &&
                                 (command.mode == interfaces::OpeningMode::kCurrent || command.opening_rad > stop);
    state.opening_current_mA = closing_blocked ? command.opening_current_mA : 0.2 * command.opening_current_mA;
    const double distal = closing_blocked && object_rad && command.opening_current_mA > 440.0 ? 0.3 : 0.0;
    state.distal_rad = {distal, distal};
    state.proximal_rad = {state.opening_rad, state.opening_rad};
    for (int b = 0; b < interfaces::kBeltCount; ++b) state.belt_position_mm[b] += command.belt_velocity_mm_s[b] * dt;
  }

  interfaces::GripperState state;

 private:
  static constexpr double kClosedRad = 1.57;
  static constexpr double kSpeedRadS = 2.0;
};

/// The skill against the kinematic arm, the scripted hand and a rendered palm camera showing
/// `bottles` on the storage pallet.
struct KinematicRun {
  explicit KinematicRun(std::vector<Cylinder> bottles_in)
      : model(robot::Model::from_urdf_file(std::string(APPLE_SOURCE_ROOT) + "/models/apple/apple_iiwa14.urdf")),
        catalog(catalog::load_catalog(std::string(APPLE_SOURCE_ROOT) + "/models/apple/catalog.yaml")),
        jobs(runtime::JobMode::kDeterministic),
        skill(model, catalog, one_pick(), jobs),
        kinematics(model),
        bottles(std::move(bottles_in)) {
    input.arm.q = skill.config().motion.q_sensing;
    input.arm.qd = JointVector::Zero(model.dof());
  }

  static PickPlaceConfig one_pick() {
    PickPlaceConfig config;
    config.picks = 1;
    return config;
  }

  /// Runs until done or `max_s`; returns the phases entered, in order.
  std::vector<PickPhase> run(double max_s) {
    std::vector<PickPhase> phases;
    const double dt = skill.config().motion.control_period_s;
    const JointVector qd_max = model.velocity_limits();
    for (double t = 0.0; t < max_s; t += dt) {
      input.now_s = t;
      input.gripper = hand.state;
      input.frame = frame_requested ? &render() : nullptr;
      const SkillOutput& out = skill.tick(input);
      jobs.run_pending();
      if (out.phase_changed) {
        phases.push_back(skill.phase());
        std::cout << t << " s " << to_string(skill.phase()) << ": " << skill.event() << "\n";
      }
      if (skill.detected()) ++detections;
      if (skill.phase() == PickPhase::kDone) break;
      // The command stays within the iiwa's velocity limits on every tick.
      EXPECT_TRUE((out.arm.qd.cwiseAbs() - qd_max).maxCoeff() <= 1e-12) << "at " << t << " s";
      input.arm.qd = out.arm.qd;
      input.arm.q += dt * out.arm.qd;
      hand.step(out.gripper, dt);
      frame_requested = out.request_frame;
    }
    return phases;
  }

  const interfaces::DepthFrame& render() {
    robot::forward_kinematics(model, input.arm.q, kinematics);
    frame.T_base_camera = kinematics.T_root_link[static_cast<std::size_t>(model.link_index("palm_camera"))];
    std::vector<perception::SceneObject> objects;
    for (const Cylinder& c : bottles) objects.push_back({.kind = perception::ObjectKind::kUprightCylinder, .cylinder = c});
    Eigen::Isometry3d T_pallet = Eigen::Isometry3d::Identity();
    T_pallet.translation() = Eigen::Vector3d(0.65, -1.25, 0.5 * kDeckTop);
    const Box pallet{.T_frame_box = T_pallet, .half_extents = Eigen::Vector3d(0.6, 0.4, 0.5 * kDeckTop)};
    frame.cloud = perception::render_scene({}, frame.T_base_camera, pallet, objects, static_cast<std::uint64_t>(++renders));
    frame.stamp_s = input.now_s;
    return frame;
  }

  robot::Model model;
  catalog::Catalog catalog;
  runtime::JobRunner jobs;
  PickPlaceSkill skill;
  robot::KinematicsData kinematics;
  std::vector<Cylinder> bottles;
  ScriptedHand hand;
  SkillInput input;
  interfaces::DepthFrame frame;
  bool frame_requested = false;
  int detections = 0;
  int renders = 0;
};

Cylinder bottle_at(double x, double y) {
  return {.base = Eigen::Vector3d(x, y, kDeckTop), .axis = Eigen::Vector3d::UnitZ(), .radius = 0.033, .height = 0.25};
}

TEST(StateMachine, OneBottleGoesThroughEveryPhaseOnce) {
  KinematicRun run({bottle_at(0.75, -1.1)});
  run.hand.object_rad = 0.9;  // the pads meet the bottle here
  const std::vector<PickPhase> phases = run.run(30.0);
  // The first tick enters sensing and, the arm being at the sensing pose already, capture.
  const std::vector<PickPhase> expected{PickPhase::kCapture, PickPhase::kPreGrasp, PickPhase::kApproach, PickPhase::kGrasp,   PickPhase::kLift,
                                    PickPhase::kTransfer, PickPhase::kPlace,   PickPhase::kRelease,  PickPhase::kRetreat, PickPhase::kDone};
  EXPECT_EQ(phases, expected);
  EXPECT_EQ(run.skill.done_reason(), DoneReason::kPicksReached);
  ASSERT_EQ(run.skill.picks().size(), 1U);
  EXPECT_TRUE(run.skill.picks()[0].enveloping);
  EXPECT_TRUE(run.skill.incidents().empty());
  EXPECT_EQ(run.detections, 1);
}

TEST(StateMachine, AnEmptyHandIsRetriedOnceFromAFreshDetectionThenTheObjectIsGivenUp) {
  // The camera shows a bottle the fingers never meet (taken away, or a wrong detection).
  KinematicRun run({bottle_at(0.75, -1.1)});
  run.hand.object_rad.reset();
  (void)run.run(60.0);
  const auto& incidents = run.skill.incidents();
  int failed = 0, given_up = 0;
  for (const Incident& i : incidents) {
    EXPECT_EQ(i.reason, Reason::kNothingInside) << i.text;
    (i.skipped ? given_up : failed) += 1;
  }
  EXPECT_EQ(failed, run.skill.config().max_attempts_per_object);
  EXPECT_EQ(given_up, 1);
  // One detection per attempt, and one more that finds the given-up object excluded.
  EXPECT_EQ(run.detections, run.skill.config().max_attempts_per_object + 1);
  EXPECT_EQ(run.skill.done_reason(), DoneReason::kNothingPickable);
  EXPECT_TRUE(run.skill.picks().empty());
}

TEST(StateMachine, AnEmptyDeckEndsAtTheFirstDetection) {
  KinematicRun run({});
  const std::vector<PickPhase> phases = run.run(10.0);
  EXPECT_EQ(phases, (std::vector<PickPhase>{PickPhase::kCapture, PickPhase::kDone}));
  EXPECT_EQ(run.skill.done_reason(), DoneReason::kNothingPickable);
  EXPECT_EQ(run.detections, 1);
}

}  // namespace
}  // namespace apple::skills
