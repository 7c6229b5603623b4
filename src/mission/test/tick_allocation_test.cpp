// The mission's steady ticks allocate nothing: apart from phase changes and detections (where the
// stack is rebuilt, the detector runs and the cycle is rehearsed) and the tick after a rebuild
// (ArmController lays the new stack out on its first tick), a tick of one bottle's whole
// pick-and-place in simulation calls operator new zero times.

#include <gtest/gtest.h>

#include <iostream>

#include "allocation_counter.hpp"
#include "apple/mission/sim_runner.hpp"
#include "mission_scenarios.hpp"

namespace apple::mission {
namespace {

TEST(MissionTick, SteadyTicksAllocateNothing) {
  constexpr std::uint64_t kSeed = 3;
  std::cout << "scenario seed " << kSeed << "\n";
  sim::World world(testing::storage_scenario("  - {name: bottle, type: bottle, position: [0.75, -1.1, 0.144]}\n", kSeed));
  const robot::Model model = robot::Model::from_urdf_file(world.scenario().urdf);
  MissionConfig config;
  config.picks = 1;
  PickPlaceMission mission(model, config);
  SimRunner runner(world, mission);
  MissionInput input;
  long steady_ticks = 0, allocating_ticks = 0;
  Phase first_allocating = Phase::kDone;
  bool rebuilt = true;  // the last tick changed the phase (and so the stack)
  while (world.time_s() < 20.0 && mission.phase() != Phase::kDone) {
    ASSERT_EQ(runner.sense(input), RunStatus::kRunning) << runner.error();
    const std::int64_t before = apple::testing::allocation_count();
    const MissionOutput& output = mission.tick(input);
    const bool allocated = apple::testing::allocation_count() != before;
    if (!output.phase_changed && !rebuilt && !output.detected && input.frame == nullptr) {
      ++steady_ticks;
      if (allocated && allocating_ticks++ == 0) first_allocating = mission.phase();
    }
    rebuilt = output.phase_changed;
    ASSERT_EQ(runner.act(output), RunStatus::kRunning) << runner.error();
  }
  ASSERT_EQ(mission.done_reason(), DoneReason::kPicksReached);
  std::cout << steady_ticks << " steady ticks\n";
  EXPECT_GT(steady_ticks, 1000);
  EXPECT_EQ(allocating_ticks, 0) << "first in phase " << to_string(first_allocating);
}

}  // namespace
}  // namespace apple::mission
