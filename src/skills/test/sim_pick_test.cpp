// One pick-and-place of a single bottle in simulation: detected on the storage pallet, grasped with
// the smart grasp, placed upright on the truck's half pallet (ground truth from World::T_world_body).

#include <gtest/gtest.h>

#include <iostream>

#include "sim_skill.hpp"

namespace apple::skills {
namespace {

TEST(SimPick, OneBottleLandsUprightOnTheHalfPalletNearItsSlot) {
  testing::SimSkill sim(testing::bottle_at("bottle", 0.75, -1.1), 3);
  const sim::World& world = sim.world;
  const PickPlaceSkill& mission = sim.skill;
  Eigen::Vector3d estimate_error = Eigen::Vector3d::Constant(INFINITY);
  testing::TickHooks hooks;
  hooks.after_tick = [&](const SkillOutput& output) {
    if (!output.phase_changed || mission.phase() != PickPhase::kLift) return;
    // The held-object estimate against the truth: the bottle's base (its body origin is its centre).
    const Eigen::Isometry3d T_palm_bottle = world.T_world_body("palm").inverse() * world.T_world_body("bottle");
    const Eigen::Vector3d base_true = T_palm_bottle * Eigen::Vector3d(0.0, 0.0, -0.125);
    estimate_error = mission.held()->base_in_palm - base_true;
    std::cout << "held base in palm: estimate " << mission.held()->base_in_palm.transpose() << ", truth " << base_true.transpose() << "\n";
  };
  ASSERT_EQ(sim.run(20.0, hooks), executive::LoopStatus::kSkillEnded);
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
}  // namespace apple::skills
