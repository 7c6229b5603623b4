// One pick-and-place of a single bottle in simulation: detected on the storage pallet, grasped with
// the smart grasp, placed upright on the truck's half pallet (ground truth from World::T_world_body).

#include <gtest/gtest.h>

#include <iostream>

#include "apple/mission/sim_runner.hpp"
#include "mission_scenarios.hpp"

namespace apple::mission {
namespace {

TEST(SimPick, OneBottleLandsUprightOnTheHalfPalletNearItsSlot) {
  constexpr std::uint64_t kSeed = 3;
  std::cout << "scenario seed " << kSeed << "\n";
  sim::World world(testing::storage_scenario("  - {name: bottle, type: bottle, position: [0.75, -1.1, 0.144]}\n", kSeed));
  const robot::Model model = robot::Model::from_urdf_file(world.scenario().urdf);
  MissionConfig config;
  config.picks = 1;
  PickPlaceMission mission(model, config);
  SimRunner runner(world, mission);
  MissionInput input;
  Eigen::Vector3d estimate_error = Eigen::Vector3d::Constant(INFINITY);
  RunStatus status = RunStatus::kTimeLimit;
  while (world.time_s() < 20.0) {
    ASSERT_EQ(runner.sense(input), RunStatus::kRunning) << runner.error();
    const MissionOutput& output = mission.tick(input);
    if (output.phase_changed) std::cout << input.now_s << " s " << to_string(mission.phase()) << ": " << mission.event() << "\n";
    if (output.phase_changed && mission.phase() == Phase::kLift) {
      // The held-object estimate against the truth: the bottle's base (its body origin is its centre).
      const Eigen::Isometry3d T_palm_bottle = world.T_world_body("palm").inverse() * world.T_world_body("bottle");
      const Eigen::Vector3d base_true = T_palm_bottle * Eigen::Vector3d(0.0, 0.0, -0.125);
      estimate_error = mission.object_base_in_palm() - base_true;
      std::cout << "held base in palm: estimate " << mission.object_base_in_palm().transpose() << ", truth " << base_true.transpose()
                << "\n";
    }
    if (mission.phase() == Phase::kDone) {
      status = RunStatus::kDone;
      break;
    }
    ASSERT_EQ(runner.act(output), RunStatus::kRunning) << runner.error();
  }
  ASSERT_EQ(status, RunStatus::kDone);
  for (const auto& i : mission.incidents()) std::cout << "incident " << to_string(i.reason) << ": " << i.text << "\n";
  EXPECT_EQ(mission.done_reason(), DoneReason::kPicksReached);
  ASSERT_EQ(mission.picks().size(), 1U);
  const PickRecord& pick = mission.picks()[0];
  std::cout << "cycle " << pick.end_s - pick.start_s << " s, grasp " << pick.grasp_duration_s << " s\n";
  EXPECT_LT(estimate_error.norm(), 0.02) << "held-object estimate error " << estimate_error.transpose();

  const Eigen::Isometry3d T_base_bottle = world.T_world_base().inverse() * world.T_world_body("bottle");
  const Eigen::Vector3d p = T_base_bottle.translation();
  std::cout << "bottle at " << p.transpose() << ", slot " << pick.slot_in_base.transpose() << "\n";
  // Upright on the deck: its centre half a bottle above the slot surface, its axis vertical.
  EXPECT_NEAR(p.z(), pick.slot_in_base.z() + 0.125, 0.01);
  EXPECT_GT(T_base_bottle.linear()(2, 2), std::cos(0.1));
  // Within the 2 cm of the slot centre.
  const double placement_error = (p - pick.slot_in_base).head<2>().norm();
  std::cout << "placement error " << placement_error << " m (goal 0.02 m)\n";
  EXPECT_LT(placement_error, 0.02);
}

}  // namespace
}  // namespace apple::mission
