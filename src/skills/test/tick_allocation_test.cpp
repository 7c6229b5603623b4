// The mission's steady ticks allocate nothing: apart from phase changes and detections (where the
// stack is rebuilt, the detector runs and the cycle is rehearsed) and the tick after a rebuild
// (ArmController lays the new stack out on its first tick), a tick of one bottle's whole
// pick-and-place in simulation calls operator new zero times.

#include <gtest/gtest.h>

#include <iostream>

#include "apple/testing/allocation_counter.hpp"
#include "sim_skill.hpp"

namespace apple::skills {
namespace {

TEST(MissionTick, SteadyTicksAllocateNothing) {
  testing::SimSkill sim(testing::bottle_at("bottle", 0.75, -1.1), 3);
  long steady_ticks = 0, allocating_ticks = 0;
  PickPhase first_allocating = PickPhase::kDone;
  bool rebuilt = true;  // the last tick changed the phase (and so the stack)
  bool frame_in = false;
  std::int64_t before = 0;
  testing::TickHooks hooks;
  hooks.before_tick = [&](SkillInput& input) {
    frame_in = input.frame != nullptr;
    before = apple::testing::allocation_count();
  };
  hooks.after_tick = [&](const SkillOutput& output) {
    const bool allocated = apple::testing::allocation_count() != before;
    if (!output.phase_changed && !rebuilt && !sim.skill.detected() && !frame_in) {
      ++steady_ticks;
      if (allocated && allocating_ticks++ == 0) first_allocating = sim.skill.phase();
    }
    rebuilt = output.phase_changed;
  };
  ASSERT_EQ(sim.run(20.0, hooks), executive::LoopStatus::kSkillEnded);
  const PickPlaceSkill& mission = sim.skill;
  ASSERT_EQ(mission.done_reason(), DoneReason::kPicksReached);
  std::cout << steady_ticks << " steady ticks\n";
  EXPECT_GT(steady_ticks, 1000);
  EXPECT_EQ(allocating_ticks, 0) << "first in phase " << to_string(first_allocating);
}

}  // namespace
}  // namespace apple::skills
