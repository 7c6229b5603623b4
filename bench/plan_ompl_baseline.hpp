#pragma once
// OMPL's baseline for `apple bench plan` (docs/nav.md, "Lattice planner"): the truck's query
// planned in OMPL 1.5's Reeds-Shepp state space by one of its asymptotically optimal planners, the
// footprint checked on the same collision grid with nav::footprint_blocked. No OMPL type here;
// built only with -DAPPLE_WITH_OMPL=ON.

#include <cstdint>
#include <limits>

#include "apple/core/pose2.hpp"
#include "apple/nav/collision_grid.hpp"

namespace apple::bench {

enum class OmplPlanner : std::uint8_t { kBitStar, kRrtStar, kInformedRrtStar };

[[nodiscard]] const char* to_string(OmplPlanner planner);

struct OmplQuery {
  Pose2 start;
  Pose2 goal;
  double budget_s = 1.0;           // the planner runs this long (it improves its path until then)
  double turning_radius_m = 1.0;   // of the Reeds-Shepp curves
  double check_spacing_m = 0.05;   // footprint checks along each motion
};

struct OmplResult {
  bool solved = false;             // an exact solution (within 1 cm and 0.01 rad of the goal) by the budget
  double first_solution_s = std::numeric_limits<double>::infinity();
  double length_m = std::numeric_limits<double>::infinity();  // of the best path at the budget
};

/// Plans `query` on `grid` for `footprint` with `planner`. OMPL's random generator must have been
/// seeded (seed_ompl) before the first call, for repeatable runs.
[[nodiscard]] OmplResult plan_with_ompl(const nav::CollisionGrid& grid, const nav::Footprint& footprint, const OmplQuery& query,
                                        OmplPlanner planner);

/// Seeds OMPL's global random generator (only effective before OMPL first draws) and silences its log.
void seed_ompl(std::uint32_t seed);

}  // namespace apple::bench
