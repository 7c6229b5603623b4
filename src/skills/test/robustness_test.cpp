// Robustness of the pick-and-place mission in simulation: the world or a driver misbehaves between
// ticks and the mission must report it as an Incident, give the object up or retry, and end. Each
// test runs its own sense -> tick -> act loop (as run_mission does) with a hook on either side of
// the tick: one takes the bottle away after detection, one knocks a bottle over, one injects an
// over-current at the gripper's read boundary, one places a bottle out of the arm's reach.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "sim_skill.hpp"

namespace apple::skills {
namespace {

constexpr double kDeckTop = 0.144;        // m, storage pallet deck (world z)
constexpr double kBottleRadius = 0.033;   // m
constexpr double kBottleHalfHeight = 0.125;  // m: a bottle's body origin is its centre
constexpr double kMaxSimS = 20.0;         // s of simulated time per test

/// The phases entered after the first one equal to `from`, in order.
std::vector<PickPhase> phases_after(const std::vector<PickPhase>& phases, PickPhase from) {
  const auto it = std::find(phases.begin(), phases.end(), from);
  return it == phases.end() ? std::vector<PickPhase>{} : std::vector<PickPhase>(it + 1, phases.end());
}

TEST(MissionRobustness, BottleTakenAwayAfterDetectionFailsAsNothingInsideAndEndsOnAFreshDetection) {
  testing::SimSkill sim(testing::bottle_at("bottle", 0.75, -1.1), 3);
  // The base frame is the hall frame here (truck at the origin, yaw 0): incidents compare with it.
  ASSERT_TRUE(sim.world.T_world_base().isApprox(Eigen::Isometry3d::Identity(), 1e-9));
  bool taken = false;
  testing::TickHooks hooks;
  hooks.after_tick = [&](const SkillOutput& output) {
    if (taken || !output.phase_changed || sim.skill.phase() != PickPhase::kApproach) return;
    // Someone takes the bottle while the hand approaches it: onto the hall floor, far away.
    sim.world.set_free_body_pose("bottle", Eigen::Isometry3d(Eigen::Translation3d(3.0, 3.0, kBottleHalfHeight + 1e-4)));
    taken = true;
  };
  const executive::LoopStatus status = sim.run(kMaxSimS, hooks);
  ASSERT_TRUE(taken) << "the mission never approached the bottle";
  ASSERT_EQ(status, executive::LoopStatus::kSkillEnded);

  // The fingers closed on nothing: one failed attempt, nothing_inside, not given up (one attempt).
  ASSERT_EQ(sim.attempts_failed(), 1);
  const Incident& failure = sim.skill.incidents().front();
  EXPECT_EQ(failure.reason, Reason::kNothingInside) << failure.text;
  EXPECT_FALSE(failure.skipped);
  EXPECT_LT((failure.object_in_base - Eigen::Vector3d(0.75, -1.1, kDeckTop + kBottleHalfHeight)).head<2>().norm(), 0.03);
  // Then it retreats and looks again rather than grasping from the old detection.
  const std::vector<PickPhase> after_grasp = phases_after(sim.phases, PickPhase::kGrasp);
  EXPECT_EQ(after_grasp, (std::vector<PickPhase>{PickPhase::kRetreat, PickPhase::kSensing, PickPhase::kCapture, PickPhase::kDone}));
  EXPECT_GE(sim.detections, 2);
  EXPECT_EQ(sim.skill.done_reason(), DoneReason::kNothingPickable);
  EXPECT_TRUE(sim.skill.picks().empty());
}

TEST(MissionRobustness, LyingBottleIsSkippedAndKeptClearOfWhileTheUprightOneIsPlaced) {
  testing::SimSkill sim(testing::bottle_at("bottle", 0.75, -1.1) + testing::bottle_at("knocked", 0.45, -1.1), 3);
  ASSERT_TRUE(sim.world.T_world_base().isApprox(Eigen::Isometry3d::Identity(), 1e-9));
  // Knocked over before the first tick: axis along y, resting on its side on the deck.
  Eigen::Isometry3d T_world_knocked = Eigen::Isometry3d::Identity();
  T_world_knocked.translate(Eigen::Vector3d(0.45, -1.1, kDeckTop + kBottleRadius));
  T_world_knocked.rotate(Eigen::AngleAxisd(0.5 * M_PI, Eigen::Vector3d::UnitX()));
  sim.world.set_free_body_pose("knocked", T_world_knocked);
  const executive::LoopStatus status = sim.run(kMaxSimS);
  ASSERT_EQ(status, executive::LoopStatus::kSkillEnded);

  const Eigen::Vector3d p_knocked = sim.p_base_body("knocked");
  std::cout << "knocked-over bottle at " << p_knocked.transpose() << "\n";
  const auto& incidents = sim.skill.incidents();
  const auto lying = std::find_if(incidents.begin(), incidents.end(), [](const Incident& i) { return i.reason == Reason::kLying; });
  ASSERT_NE(lying, incidents.end()) << "the knocked-over bottle was not reported";
  EXPECT_TRUE(lying->skipped);
  EXPECT_LT((lying->object_in_base - p_knocked).head<2>().norm(), 0.15);
  // Reported once, though every detection sees it again.
  EXPECT_EQ(std::count_if(incidents.begin(), incidents.end(), [](const Incident& i) { return i.reason == Reason::kLying; }), 1);
  // The arm kept off it (a level-0 obstacle): it lies where it was put.
  EXPECT_LT((p_knocked - T_world_knocked.translation()).head<2>().norm(), 0.02);

  // The upright bottle is still picked and stands on the half pallet in its slot's cell.
  EXPECT_EQ(sim.attempts_failed(), 0);
  EXPECT_EQ(sim.skill.done_reason(), DoneReason::kPicksReached);
  ASSERT_EQ(sim.skill.picks().size(), 1U);
  const PickRecord& pick = sim.skill.picks()[0];
  EXPECT_LT((pick.object_in_base - Eigen::Vector3d(0.75, -1.1, 0.0)).head<2>().norm(), 0.03);
  const Eigen::Isometry3d T_base_bottle = sim.world.T_world_base().inverse() * sim.world.T_world_body("bottle");
  EXPECT_NEAR(T_base_bottle.translation().z(), pick.slot_in_base.z() + kBottleHalfHeight, 0.01);
  EXPECT_GT(T_base_bottle.linear()(2, 2), std::cos(0.1));
  EXPECT_LT(std::abs(T_base_bottle.translation().x() - pick.slot_in_base.x()), 0.5 * sim.skill.config().pattern.pitch_x_m);
  EXPECT_LT(std::abs(T_base_bottle.translation().y() - pick.slot_in_base.y()), 0.5 * sim.skill.config().pattern.pitch_y_m);
}

TEST(MissionRobustness, OverCurrentDuringTheGraspProtectsTheMotorRetreatsAndRetries) {
  testing::SimSkill sim(testing::bottle_at("bottle", 0.75, -1.1), 3);
  const double injected_mA = sim.skill.config().gripper.protect_threshold_mA + 100.0;
  const auto over_current = [&] {
    return std::any_of(sim.skill.incidents().begin(), sim.skill.incidents().end(),
                       [](const Incident& i) { return i.reason == Reason::kOverCurrent; });
  };
  int injections = 0;
  std::vector<interfaces::GripperCommand> after_fault;  // gripper commands from the over-current tick on
  std::optional<Eigen::Isometry3d> T_world_bottle_recapture;  // ground truth when the retry looks again
  testing::TickHooks hooks;
  hooks.before_tick = [&](SkillInput& input) {
    // A faulty opening motor at the read boundary: UT exceeded while the fingers pull in or hold.
    const gripper::GraspPhase grasp = sim.skill.grasp_tick().phase;
    if (over_current() || sim.skill.phase() != PickPhase::kGrasp ||
        (grasp != gripper::GraspPhase::kPullIn && grasp != gripper::GraspPhase::kHolding)) {
      return;
    }
    input.gripper.opening_current_mA = injected_mA;
    ++injections;
  };
  hooks.after_tick = [&](const SkillOutput& output) {
    if (!over_current()) return;
    if (after_fault.size() < 2) after_fault.push_back(output.gripper);
    if (output.phase_changed && sim.skill.phase() == PickPhase::kCapture && !T_world_bottle_recapture) {
      T_world_bottle_recapture = sim.world.T_world_body("bottle");
    }
  };
  const executive::LoopStatus status = sim.run(kMaxSimS, hooks);
  ASSERT_GE(injections, 1) << "the grasp never reached pull-in";

  const auto& incidents = sim.skill.incidents();
  ASSERT_FALSE(incidents.empty());
  const Incident& fault = incidents.front();
  EXPECT_EQ(fault.reason, Reason::kOverCurrent) << fault.text;
  EXPECT_FALSE(fault.skipped);
  EXPECT_FALSE(fault.text.empty());
  EXPECT_EQ(injections, 1) << "the executor should fail on the first reading above UT";
  // The device is protected at once: no closing torque, belts stopped; then the fingers open.
  ASSERT_EQ(after_fault.size(), 2U);
  EXPECT_EQ(after_fault[0].mode, interfaces::OpeningMode::kCurrent);
  EXPECT_EQ(after_fault[0].opening_current_mA, 0.0);
  for (double v : after_fault[0].belt_velocity_mm_s) EXPECT_EQ(v, 0.0);
  EXPECT_EQ(after_fault[1].mode, interfaces::OpeningMode::kPosition);
  EXPECT_EQ(after_fault[1].opening_rad, 0.0);
  EXPECT_LE(after_fault[1].opening_current_mA, sim.skill.config().gripper.opening_current_mA);
  // The faulted attempt retreats and is not counted as a pick.
  const std::vector<PickPhase> after_grasp = phases_after(sim.phases, PickPhase::kGrasp);
  ASSERT_FALSE(after_grasp.empty());
  EXPECT_EQ(after_grasp.front(), PickPhase::kRetreat);
  for (const PickRecord& pick : sim.skill.picks()) {
    EXPECT_GT(pick.holding_s, fault.time_s);
    EXPECT_GE(pick.attempts, 2);
  }
  // Released and opened, the hand leaves the bottle standing for the retry (a failed attempt must
  // not knock its object over), and the mission tries again from the fresh detection.
  ASSERT_TRUE(T_world_bottle_recapture.has_value()) << "no capture after the fault";
  std::cout << "bottle at the recapture " << T_world_bottle_recapture->translation().transpose() << ", axis z "
            << T_world_bottle_recapture->linear()(2, 2) << "\n";
  EXPECT_GT(T_world_bottle_recapture->linear()(2, 2), std::cos(0.1)) << "the bottle is no longer upright when the retry looks";
  EXPECT_TRUE(std::find(after_grasp.begin(), after_grasp.end(), PickPhase::kPreGrasp) != after_grasp.end()) << "no retry";
  // Whatever the retry does, the mission ends within the time limit.
  EXPECT_EQ(status, executive::LoopStatus::kSkillEnded);
  EXPECT_NE(sim.skill.done_reason(), DoneReason::kNone);
}

TEST(MissionRobustness, BottleBeyondTheArmsReachIsSkippedWithoutAnAttempt) {
  // Shoulder at (0.37, -0.52, 0.595): the wrist point of a bottle here is 0.83 m from it, beyond
  // max_wrist_reach_m (0.78 m), and the palm camera at the sensing pose still sees it.
  testing::SimSkill sim(testing::bottle_at("bottle", 0.1, -1.6), 3);
  ASSERT_TRUE(sim.world.T_world_base().isApprox(Eigen::Isometry3d::Identity(), 1e-9));
  const executive::LoopStatus status = sim.run(kMaxSimS);
  ASSERT_EQ(status, executive::LoopStatus::kSkillEnded);

  ASSERT_FALSE(sim.skill.last_detection().cylinders.empty()) << "the camera at the sensing pose does not see the bottle";
  const auto& incidents = sim.skill.incidents();
  ASSERT_EQ(incidents.size(), 1U);
  EXPECT_EQ(incidents[0].reason, Reason::kOutOfReach);
  EXPECT_TRUE(incidents[0].skipped);
  EXPECT_FALSE(incidents[0].text.empty());
  EXPECT_LT((incidents[0].object_in_base - sim.p_base_body("bottle")).head<2>().norm(), 0.03);
  EXPECT_EQ(sim.attempts_failed(), 0);
  EXPECT_TRUE(std::find(sim.phases.begin(), sim.phases.end(), PickPhase::kPreGrasp) == sim.phases.end()) << "the arm went for it";
  EXPECT_EQ(sim.detections, 1);
  EXPECT_EQ(sim.skill.done_reason(), DoneReason::kNothingPickable);
  EXPECT_TRUE(sim.skill.picks().empty());
}

}  // namespace
}  // namespace apple::skills
