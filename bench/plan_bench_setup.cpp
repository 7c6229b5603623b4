#include "plan_bench_setup.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "apple/nav/lattice_planner.hpp"
#include "apple/sim/scenario.hpp"

namespace apple::bench {

PlanBenchSetup make_plan_bench_setup() {
  const std::string root = APPLE_SOURCE_ROOT;
  const sim::Scenario hall = eval::generated_hall(sim::load_scenario_file(root + "/scenarios/warehouse.yaml", root), kPlanSeed, {50.0, 30.0});
  PlanBenchSetup setup{.set = std::make_unique<const nav::PrimitiveSet>(nav::generate_primitives({}, {}, {}, {nav::unloaded_footprint()})),
                       .costs = nullptr, .grid = {}, .queries = {}};
  setup.costs = std::make_shared<const nav::FreeSpaceCosts>(*setup.set);
  setup.grid = eval::hall_collision_grid(hall, setup.set->collision_cell_m(), 0.1);
  const nav::LatticePlanner planner(*setup.set, setup.grid, {}, setup.costs);
  setup.queries = eval::random_plan_queries(planner, setup.grid, kPlanQueries, kPlanCrossHall_m, kPlanSeed);
  double kappa = 0.0;
  for (const nav::MotionPrimitive& p : setup.set->primitives) {
    for (const nav::PrimitiveSample& s : p.samples) kappa = std::max(kappa, std::abs(std::tan(s.steering_rad)) / setup.set->geometry.wheelbase_m);
  }
  setup.turning_radius_m = 1.0 / kappa;
  return setup;
}

}  // namespace apple::bench
