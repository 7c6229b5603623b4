// The pick-and-place skill on scenarios/default.yaml (what `apple run` runs): six bottles end upright on
// the half pallet, each within 2 cm of its slot's centre, and the bottles left on the storage
// pallet still stand where they stood.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>

#include "apple/executive/skill_loop.hpp"
#include "apple/runtime/jobs.hpp"
#include "apple/sim/scenario.hpp"
#include "apple/sim/world.hpp"
#include "apple/skills/pick_place.hpp"

namespace apple::skills {
namespace {

TEST(DefaultScenario, SixBottlesStandInTheirSlotsAndNothingIsKnockedOver) {
  const std::string root = APPLE_SOURCE_ROOT;
  sim::World world(sim::load_scenario_file(root + "/scenarios/default.yaml", root));
  std::cout << "scenario seed " << world.scenario().seed << "\n";
  const robot::Model model = robot::Model::from_urdf_file(world.scenario().urdf);
  const PickPlaceConfig config;
  runtime::JobRunner jobs(runtime::JobMode::kDeterministic);
  PickPlaceSkill skill(model, world.scenario().catalog, config, jobs);
  executive::SkillLoop loop({.arm = world.arm(), .gripper = world.gripper(), .palm_camera = &world.palm_camera()}, jobs,
                            [&] { world.step_for(config.motion.control_period_s); });
  executive::LoopStatus status = executive::LoopStatus::kRunning;
  while (status == executive::LoopStatus::kRunning && world.time_s() < 150.0) status = loop.step(skill);
  for (const Incident& i : skill.incidents()) std::cout << "incident " << to_string(i.reason) << ": " << i.text << "\n";
  ASSERT_EQ(status, executive::LoopStatus::kSkillEnded);
  EXPECT_EQ(skill.done_reason(), DoneReason::kPicksReached);
  ASSERT_EQ(skill.picks().size(), static_cast<std::size_t>(config.picks));

  const Eigen::Isometry3d T_base_world = world.T_world_base().inverse();
  int placed = 0;
  for (const sim::GoodsSpec& g : world.scenario().goods) {
    const Eigen::Isometry3d T = T_base_world * world.T_world_body(g.name);
    const double tilt = std::acos(std::clamp(T.linear()(2, 2), -1.0, 1.0));
    const auto pick = std::find_if(skill.picks().begin(), skill.picks().end(), [&](const PickRecord& p) {
      return (p.object_in_base - (T_base_world * g.p_world_bottom)).head<2>().norm() < 0.03;
    });
    if (pick == skill.picks().end()) {
      // Left on the storage pallet: upright where it stood.
      EXPECT_LT(tilt, 0.05) << g.name;
      EXPECT_LT((T.translation() - T_base_world * g.p_world_bottom).head<2>().norm(), 0.01) << g.name;
      continue;
    }
    ++placed;
    std::cout << g.name << " on slot (" << pick->slot_in_base.x() << ", " << pick->slot_in_base.y() << "): at (" << T.translation().x()
              << ", " << T.translation().y() << "), tilt " << tilt << " rad\n";
    EXPECT_LT(tilt, 0.1) << g.name;
    EXPECT_NEAR(T.translation().z(), pick->slot_in_base.z() + 0.5 * g.shape.height_m, 0.01) << g.name;
    EXPECT_LT((T.translation() - pick->slot_in_base).head<2>().norm(), 0.02) << g.name;  // the placement goal
  }
  EXPECT_EQ(placed, config.picks);
}

}  // namespace
}  // namespace apple::skills
