#pragma once
// The lattice planner's evaluation in generated halls (`apple eval plan`, docs/nav.md, "Lattice
// planner"): the hall's obstacles as a collision grid, and seeded random queries between free
// states.

#include <cstdint>
#include <vector>

#include "apple/core/pose2.hpp"
#include "apple/nav/footprint.hpp"
#include "apple/nav/lattice_planner.hpp"
#include "apple/sim/scenario.hpp"
#include "apple/skills/drive_planner.hpp"

namespace apple::eval {

/// `base` with its hall replaced by a generated warehouse of `size_m` (sim::generate_warehouse with
/// `seed` and the spec's defaults, nobody walking): its columns, racks, pallets, zones, goods and
/// people are dropped first. The robot, the truck and the catalogue stay.
[[nodiscard]] sim::Scenario generated_hall(const sim::Scenario& base, std::uint64_t seed, const Eigen::Vector2d& size_m);

/// The obstacles the truck meets in `scenario`'s hall as built: the walls (everything outside the
/// hall), columns, racks (their footprints) and the pallets on the floor, each grown by
/// `margin_m`. A cell is blocked when any part of it is covered. The grid covers the hall, its
/// origin at the hall's south-west corner (hall frame, origin at the centre). People are not in
/// it: they move, and the safety supervisor keeps the truck away from them.
/// Throws std::invalid_argument for a cell not > 0 or a margin < 0.
[[nodiscard]] nav::CollisionGrid hall_collision_grid(const sim::Scenario& scenario, double cell_m, double margin_m = 0.0);

/// The outline the simulated robot of `scenario` occupies on the floor while it drives: the
/// CitiTruck's (nav::unloaded_footprint, FACTS.md) and the arm standing out to its right side in the
/// scenario's initial posture (the bounding box of the arm's link capsules seen from above, which
/// also covers its mount). The arm's base sits 0.265 m to the right with its first axis
/// horizontal, so in any posture it reaches to about 0.6 m, beyond the truck's 0.3 m. Throws as
/// robot::Model does for a bad URDF.
[[nodiscard]] nav::Footprint robot_footprint(const sim::Scenario& scenario);

/// The drive skills' planner for `scenario`'s hall as built: the default primitive set for the
/// catalogue's truck and robot_footprint, on hall_collision_grid grown by the config's clearance.
[[nodiscard]] skills::DrivePlanner hall_drive_planner(const sim::Scenario& scenario, const skills::DrivePlannerConfig& config = {});

struct PlanQuery {
  Pose2 start;
  Pose2 goal;
};

/// `count` queries between lattice states of `planner` where its footprint is free, drawn with a
/// std::mt19937_64 seeded by `seed`; start and goal at least `min_distance_m` apart (straight).
/// Throws std::invalid_argument if 100,000 draws find no free pair that far apart.
[[nodiscard]] std::vector<PlanQuery> random_plan_queries(const nav::LatticePlanner& planner, const nav::CollisionGrid& grid, int count,
                                                         double min_distance_m, std::uint64_t seed);

}  // namespace apple::eval
