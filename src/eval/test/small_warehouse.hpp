#pragma once
// The small generated warehouse (24 x 17 m, four floor pallets, nobody walking) the drive tests of
// eval run in, from the shipped robot, seeded.

#include <fmt/core.h>

#include <cstdint>
#include <string>

#include "apple/core/config.hpp"
#include "apple/sim/scenario.hpp"

namespace apple::eval {

inline sim::Scenario small_warehouse(std::uint64_t seed) {
  const std::string text = fmt::format(
      "name: small_warehouse\nseed: {}\nrobot:\n  urdf: models/apple/apple_iiwa14.urdf\n  mjcf: models/apple/apple_iiwa14_vf2.xml\n"
      "  mjcf_actuation: models/apple/apple_iiwa14_vf2_actuation.xml\n  initial_joint_positions: [0.0, -1.2, 0.0, 1.6, 0.0, -1.0, 0.0]\n"
      "truck: {{half_pallet: true}}\nwarehouse: {{seed: {}, size: [24, 17], floor_pallets: 4, people: 0}}\n",
      seed, seed);
  return sim::load_scenario(ConfigNode::parse(text, "small_warehouse.yaml"), APPLE_SOURCE_ROOT);
}

}  // namespace apple::eval
