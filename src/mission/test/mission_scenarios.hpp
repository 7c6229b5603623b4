#pragma once
// Small scenarios of the mission tests: the truck with its empty half pallet beside an EUR storage
// pallet (as in scenarios/default.yaml) with a few single bottles on the deck.

#include <string>

#include "apple/core/config.hpp"
#include "apple/sim/scenario.hpp"

namespace apple::mission::testing {

inline const char* kRoot = APPLE_SOURCE_ROOT;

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

}  // namespace apple::mission::testing
