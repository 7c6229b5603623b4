#pragma once
// Small scenarios of the skill tests (the truck with its empty half pallet beside an EUR storage
// pallet, as in scenarios/default.yaml, with a few single bottles on the deck) and SimSkill: the
// pick-and-place skill on sim::World through executive::SkillLoop, deterministic planning jobs, with
// a hook on either side of the tick.

#include <algorithm>
#include <cstdint>
#include <functional>
#include <iostream>
#include <string>
#include <vector>

#include "apple/core/config.hpp"
#include "apple/executive/skill_loop.hpp"
#include "apple/runtime/jobs.hpp"
#include "apple/sim/scenario.hpp"
#include "apple/sim/world.hpp"
#include "apple/skills/pick_place.hpp"

namespace apple::skills::testing {

inline const char* kRoot = APPLE_SOURCE_ROOT;

/// A scenario objects item: a bottle named `name` standing at (x, y) on the storage deck (0.144 m).
inline std::string bottle_at(const std::string& name, double x, double y) {
  return "  - {name: " + name + ", type: bottle, position: [" + std::to_string(x) + ", " + std::to_string(y) + ", 0.144]}\n";
}

/// `objects`: YAML list items "{name: a, type: bottle, position: [x, y, 0.144]}" (deck top 0.144 m).
inline sim::Scenario storage_scenario(const std::string& objects, std::uint64_t seed = 3) {
  const std::string text =
      "name: skill_test\nseed: " + std::to_string(seed) +
      "\nrobot:\n"
      "  urdf: models/apple/apple_iiwa14.urdf\n"
      "  mjcf: models/apple/apple_iiwa14_vf2.xml\n"
      "  mjcf_actuation: models/apple/apple_iiwa14_vf2_actuation.xml\n"
      "  initial_joint_positions: [-0.6, -1.2, 0.0, -0.8, 0.0, 1.9, 0.0]\n"
      "truck: {pose: [0, 0, 0], half_pallet: true}\n"
      "hall: {size: [8, 8]}\n"
      "pallets:\n  - {name: storage, type: eur, pose: [0.55, -1.25, 0.0]}\n"
      "objects:\n" + objects;
  return sim::load_scenario(ConfigNode::parse(text, "skill_test.yaml"), kRoot);
}

inline PickPlaceConfig one_pick() {
  PickPlaceConfig config;
  config.picks = 1;
  return config;
}

/// Called on every tick: `before_tick` may rewrite the sensed input (a faulty driver), `after_tick`
/// sees the output and may move things in the world before the physics steps.
struct TickHooks {
  std::function<void(SkillInput&)> before_tick;
  std::function<void(const SkillOutput&)> after_tick;
};

/// One simulated world and pick-and-place skill, ticked like SkillLoop::step with hooks between.
struct SimSkill {
  SimSkill(const std::string& objects, std::uint64_t seed)
      : world(storage_scenario(objects, seed)),
        model(robot::Model::from_urdf_file(world.scenario().urdf)),
        jobs(runtime::JobMode::kDeterministic),
        skill(model, world.scenario().catalog, one_pick(), jobs),
        loop({.arm = world.arm(), .gripper = world.gripper(), .palm_camera = &world.palm_camera()}, jobs,
             [this] { world.step_for(skill.config().motion.control_period_s); }) {
    std::cout << "scenario seed " << seed << "\n";
  }

  /// Ticks until the skill ends, a driver faults or `max_sim_s` passed; prints the phase changes
  /// and, at the end, the incidents. kRunning means the time ran out.
  executive::LoopStatus run(double max_sim_s, const TickHooks& hooks = {}) {
    executive::LoopStatus status = executive::LoopStatus::kRunning;
    while (status == executive::LoopStatus::kRunning && world.time_s() < max_sim_s) {
      if (loop.sense(input) != executive::LoopStatus::kRunning) {
        status = executive::LoopStatus::kDriverFault;
        break;
      }
      if (hooks.before_tick) hooks.before_tick(input);
      const SkillOutput& output = skill.tick(input);
      loop.run_jobs();
      if (skill.detected()) ++detections;
      if (output.phase_changed) {
        phases.push_back(skill.phase());
        std::cout << input.now_s << " s " << to_string(skill.phase()) << ": " << skill.event() << "\n";
      }
      if (hooks.after_tick) hooks.after_tick(output);
      status = output.status != SkillStatus::kRunning ? executive::LoopStatus::kSkillEnded : loop.act(output);
    }
    for (const Incident& i : skill.incidents()) {
      std::cout << "incident at " << i.time_s << " s " << to_string(i.reason) << (i.skipped ? " (skipped)" : "") << ": " << i.text
                << " at " << i.object_in_base.transpose() << "\n";
    }
    std::cout << "run " << executive::to_string(status) << " after " << world.time_s() << " s simulated, done "
              << to_string(skill.done_reason()) << ", " << skill.picks().size() << " picks, " << detections << " detections\n";
    if (status == executive::LoopStatus::kDriverFault) std::cout << "driver fault: " << loop.error() << "\n";
    return status;
  }

  [[nodiscard]] Eigen::Vector3d p_base_body(const std::string& name) const {
    return (world.T_world_base().inverse() * world.T_world_body(name)).translation();
  }
  [[nodiscard]] int attempts_failed() const {
    return static_cast<int>(std::count_if(skill.incidents().begin(), skill.incidents().end(), [](const Incident& i) { return !i.skipped; }));
  }

  sim::World world;
  robot::Model model;
  runtime::JobRunner jobs;
  PickPlaceSkill skill;
  executive::SkillLoop loop;
  SkillInput input;
  int detections = 0;             // ticks that took a finished plan
  std::vector<PickPhase> phases;  // every phase entered, in order
};

}  // namespace apple::skills::testing
