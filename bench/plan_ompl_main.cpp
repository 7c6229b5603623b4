// apple_plan_ompl: the OMPL side of `apple bench plan`, in a process of its own (plan_bench_setup.hpp
// says why). Plans the bench's queries with BIT*, Informed RRT* and RRT* and prints one JSON object:
//   {"rows": [{"impl": "ompl_bitstar", "first_solution_s": [...], "length_m": [...], "solved": N}, ...]}

#include <fmt/core.h>

#include <nlohmann/json.hpp>

#include <exception>

#include "plan_bench_setup.hpp"
#include "plan_ompl_baseline.hpp"

int main() {
  using namespace apple::bench;
  try {
    const PlanBenchSetup setup = make_plan_bench_setup();
    seed_ompl(static_cast<std::uint32_t>(kPlanSeed));
    nlohmann::json rows = nlohmann::json::array();
    for (const OmplPlanner which : {OmplPlanner::kBitStar, OmplPlanner::kInformedRrtStar, OmplPlanner::kRrtStar}) {
      nlohmann::json first = nlohmann::json::array();
      nlohmann::json length = nlohmann::json::array();
      int solved = 0;
      for (const apple::eval::PlanQuery& q : setup.queries) {
        const OmplResult r = plan_with_ompl(setup.grid, setup.set->footprints[0],
                                            {.start = q.start, .goal = q.goal, .budget_s = kPlanBudget_s, .turning_radius_m = setup.turning_radius_m}, which);
        if (!r.solved) continue;
        ++solved;
        first.push_back(r.first_solution_s);
        length.push_back(r.length_m);
      }
      fmt::print(stderr, "bench plan: {} solved {} of {} (Reeds-Shepp radius {:.2f} m)\n", to_string(which), solved, setup.queries.size(),
                 setup.turning_radius_m);
      rows.push_back({{"impl", to_string(which)}, {"first_solution_s", first}, {"length_m", length}, {"solved", solved}});
    }
    fmt::print("{}\n", nlohmann::json{{"rows", rows}}.dump());
  } catch (const std::exception& e) {
    fmt::print(stderr, "apple_plan_ompl: {}\n", e.what());
    return 1;
  }
  return 0;
}
