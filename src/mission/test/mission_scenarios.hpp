#pragma once
// Small scenarios of the mission tests (the truck with its empty half pallet beside an EUR storage
// pallet, as in scenarios/default.yaml, with a few single bottles on the deck) and SimMission, the
// sense -> tick -> act loop of run_mission with a hook on either side of the tick.

#include <algorithm>
#include <cstdint>
#include <functional>
#include <iostream>
#include <string>
#include <vector>

#include "apple/core/config.hpp"
#include "apple/mission/sim_runner.hpp"
#include "apple/sim/scenario.hpp"

namespace apple::mission::testing {

inline const char* kRoot = APPLE_SOURCE_ROOT;

/// A scenario objects item: a bottle named `name` standing at (x, y) on the storage deck (0.144 m).
inline std::string bottle_at(const std::string& name, double x, double y) {
  return "  - {name: " + name + ", type: bottle, position: [" + std::to_string(x) + ", " + std::to_string(y) + ", 0.144]}\n";
}

/// `objects`: YAML list items "{name: a, type: bottle, position: [x, y, 0.144]}" (deck top 0.144 m).
inline sim::Scenario storage_scenario(const std::string& objects, std::uint64_t seed = 3) {
  const std::string text =
      "name: mission_test\nseed: " + std::to_string(seed) +
      "\nrobot:\n"
      "  urdf: models/apple/apple_iiwa14.urdf\n"
      "  mjcf: models/apple/apple_iiwa14_vf2.xml\n"
      "  mjcf_actuation: models/apple/apple_iiwa14_vf2_actuation.xml\n"
      "  initial_joint_positions: [-0.6, -1.2, 0.0, -0.8, 0.0, 1.9, 0.0]\n"
      "truck: {pose: [0, 0, 0], half_pallet: true}\n"
      "hall: {size: [8, 8]}\n"
      "pallets:\n  - {name: storage, type: eur, pose: [0.55, -1.25, 0.0]}\n"
      "objects:\n" + objects;
  return sim::load_scenario(ConfigNode::parse(text, "mission_test.yaml"), kRoot);
}

inline MissionConfig one_pick() {
  MissionConfig config;
  config.picks = 1;
  return config;
}

/// Called on every tick: `before_tick` may rewrite the sensed input (a faulty driver), `after_tick`
/// sees the output and may move things in the world before the physics steps.
struct TickHooks {
  std::function<void(MissionInput&)> before_tick;
  std::function<void(const MissionOutput&)> after_tick;
};

/// One simulated world and mission, ticked by `run` like run_mission, with hooks between the ticks.
struct SimMission {
  SimMission(const std::string& objects, std::uint64_t seed)
      : world(storage_scenario(objects, seed)),
        model(robot::Model::from_urdf_file(world.scenario().urdf)),
        mission(model, one_pick()),
        runner(world, mission) {
    std::cout << "scenario seed " << seed << "\n";
  }

  /// Ticks until the mission is done, the driver faults or `max_sim_s` passed; prints the phase
  /// changes and, at the end, the incidents.
  RunStatus run(double max_sim_s, const TickHooks& hooks = {}) {
    RunStatus status = RunStatus::kTimeLimit;
    while (world.time_s() < max_sim_s) {
      if (runner.sense(input) != RunStatus::kRunning) {
        status = RunStatus::kDriverFault;
        break;
      }
      if (hooks.before_tick) hooks.before_tick(input);
      const MissionOutput& output = mission.tick(input);
      if (output.detected) ++detections;
      if (output.phase_changed) {
        phases.push_back(mission.phase());
        std::cout << input.now_s << " s " << to_string(mission.phase()) << ": " << mission.event() << "\n";
      }
      if (hooks.after_tick) hooks.after_tick(output);
      if (mission.phase() == Phase::kDone) {
        status = RunStatus::kDone;
        break;
      }
      if (runner.act(output) != RunStatus::kRunning) {
        status = RunStatus::kDriverFault;
        break;
      }
    }
    for (const Incident& i : mission.incidents()) {
      std::cout << "incident at " << i.time_s << " s " << to_string(i.reason) << (i.skipped ? " (skipped)" : "") << ": " << i.text
                << " at " << i.object_in_base.transpose() << "\n";
    }
    std::cout << "run " << to_string(status) << " after " << world.time_s() << " s simulated, done "
              << to_string(mission.done_reason()) << ", " << mission.picks().size() << " picks, " << detections << " detections\n";
    if (status == RunStatus::kDriverFault) std::cout << "driver fault: " << runner.error() << "\n";
    return status;
  }

  [[nodiscard]] Eigen::Vector3d p_base_body(const std::string& name) const {
    return (world.T_world_base().inverse() * world.T_world_body(name)).translation();
  }
  [[nodiscard]] int attempts_failed() const {
    return static_cast<int>(std::count_if(mission.incidents().begin(), mission.incidents().end(),
                                          [](const Incident& i) { return !i.skipped; }));
  }

  sim::World world;
  robot::Model model;
  PickPlaceMission mission;
  SimRunner runner;
  MissionInput input;
  int detections = 0;         // ticks that ran the detector
  std::vector<Phase> phases;  // every phase entered, in order
};

}  // namespace apple::mission::testing
