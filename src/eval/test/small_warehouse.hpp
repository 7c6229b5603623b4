#pragma once
// The small generated warehouse (24 x 17 m, four floor pallets, nobody walking) the drive tests of
// eval run in, from the shipped robot, seeded; and mapped by its mapping drive.

#include <fmt/core.h>

#include <cstdint>
#include <memory>
#include <string>

#include "apple/core/config.hpp"
#include "apple/eval/mapping_drive.hpp"
#include "apple/nav/ndt_mapper.hpp"
#include "apple/sim/scenario.hpp"
#include "apple/sim/warehouse.hpp"
#include "apple/sim/world.hpp"

namespace apple::eval {

inline sim::Scenario small_warehouse(std::uint64_t seed) {
  const std::string text = fmt::format(
      "name: small_warehouse\nseed: {}\nrobot:\n  urdf: models/apple/apple_iiwa14.urdf\n  mjcf: models/apple/apple_iiwa14_vf2.xml\n"
      "  mjcf_actuation: models/apple/apple_iiwa14_vf2_actuation.xml\n  initial_joint_positions: [0.0, -1.2, 0.0, 1.6, 0.0, -1.0, 0.0]\n"
      "truck: {{half_pallet: true}}\nwarehouse: {{seed: {}, size: [24, 17], floor_pallets: 4, people: 0}}\n",
      seed, seed);
  return sim::load_scenario(ConfigNode::parse(text, "small_warehouse.yaml"), APPLE_SOURCE_ROOT);
}

/// The small warehouse and the map its mapping drive made of it.
struct MappedSmallWarehouse {
  sim::Scenario hall;
  std::unique_ptr<nav::NdtMapper> mapper;
  explicit MappedSmallWarehouse(std::uint64_t seed) : hall(small_warehouse(seed)) {
    sim::World world(hall);
    MappingDriveConfig mapping;
    mapping.mapper = mapper_config_for(hall);
    mapper = std::make_unique<nav::NdtMapper>(mapping.mapper, hall.truck);
    (void)run_mapping_drive(world, sim::survey_route(hall), *mapper, mapping);
  }
  [[nodiscard]] const nav::NdtMap& map() const { return mapper->map(); }
};

}  // namespace apple::eval
