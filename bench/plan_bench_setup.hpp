#pragma once
// The hall and queries of `apple bench plan`, built the same way by the bench and by its OMPL
// baseline process (apple_plan_ompl, plan_ompl_main.cpp), which runs OMPL apart: Debian's OMPL and
// orocos-kdl (the kinematics bench's baseline) both export Eigen template instances, and in one
// process OMPL's calls bind to KDL's, which crashes (docs/nav.md, "Lattice planner").

#include <memory>
#include <vector>

#include "apple/eval/plan_queries.hpp"
#include "apple/nav/collision_grid.hpp"
#include "apple/nav/free_space_costs.hpp"
#include "apple/nav/lattice.hpp"

namespace apple::bench {

inline constexpr int kPlanQueries = 10;
inline constexpr double kPlanBudget_s = 1.0;      // for every planner: OMPL's optimisers need the time
inline constexpr double kPlanCrossHall_m = 25.0;  // half the hall's length, straight start to goal
inline constexpr std::uint64_t kPlanSeed = 1;

struct PlanBenchSetup {
  // On the heap so that its address, which `costs` holds, survives the setup being moved.
  std::unique_ptr<const nav::PrimitiveSet> set;
  std::shared_ptr<const nav::FreeSpaceCosts> costs;  // of `set`, for every planner of the bench
  nav::CollisionGrid grid;
  std::vector<eval::PlanQuery> queries;
  double turning_radius_m = 0.0;  // the tightest any primitive turns, for OMPL's Reeds-Shepp space
};

/// A generated 50 x 30 m warehouse (seed kPlanSeed), its collision grid with 0.1 m clearance and
/// kPlanQueries cross-hall queries between free states. Deterministic.
[[nodiscard]] PlanBenchSetup make_plan_bench_setup();

}  // namespace apple::bench
