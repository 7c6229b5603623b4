// apple bench plan: the lattice planner against OMPL 1.5 (when built with -DAPPLE_WITH_OMPL=ON) on
// the same cross-hall queries of a generated 50 x 30 m warehouse, the same collision grid and
// footprint (docs/nav.md, "Lattice planner"). Each query is planned once per planner with the
// same budget; rows give the time to the first path, their metrics the share solved and the
// median path length at the budget. OMPL plans in a Reeds-Shepp space whose turning radius is the
// tightest the lattice's primitives turn, with the footprint checked every 5 cm along motions, in
// its own process (apple_plan_ompl; plan_bench_setup.hpp says why), started from here.

#include <fmt/core.h>

#include <nlohmann/json.hpp>

#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "apple/core/statistics.hpp"
#include "apple/nav/lattice_planner.hpp"
#include "bench_report.hpp"
#include "plan_bench_setup.hpp"

namespace apple::bench {
namespace {

CaseResult first_path_row(const std::string& impl, const std::vector<double>& first_s, const std::vector<double>& length_m, int solved) {
  std::vector<double> ns;
  for (const double s : first_s) ns.push_back(1e9 * s);
  return row_from_times("first_path_cross_hall_50x30", impl, ns,
                        {{"solved_fraction", static_cast<double>(solved) / kPlanQueries}, {"length_median_m", percentile(length_m, 0.5)}});
}

#ifdef APPLE_PLAN_OMPL_EXE
/// The OMPL rows, from the baseline's process.
std::vector<CaseResult> ompl_rows() {
  const std::unique_ptr<FILE, int (*)(FILE*)> child(popen(APPLE_PLAN_OMPL_EXE, "r"), pclose);
  if (!child) throw std::runtime_error(fmt::format("bench plan: cannot start {}", APPLE_PLAN_OMPL_EXE));
  std::string out;
  char buffer[4096];
  while (const std::size_t n = std::fread(buffer, 1, sizeof buffer, child.get())) out.append(buffer, n);
  std::vector<CaseResult> rows;
  const nlohmann::json j = nlohmann::json::parse(out, nullptr, false);
  if (j.is_discarded() || !j.contains("rows")) throw std::runtime_error(fmt::format("bench plan: {} printed no result", APPLE_PLAN_OMPL_EXE));
  for (const nlohmann::json& r : j["rows"]) {
    rows.push_back(first_path_row(r["impl"].get<std::string>(), r["first_solution_s"].get<std::vector<double>>(),
                                  r["length_m"].get<std::vector<double>>(), r["solved"].get<int>()));
  }
  return rows;
}
#endif

}  // namespace

Report measure_plan(const RunOptions& /*options: one plan per query and planner*/) {
  const PlanBenchSetup setup = make_plan_bench_setup();
  nav::LatticePlanner planner(*setup.set, setup.grid, {.time_budget_s = kPlanBudget_s}, setup.costs);
  Report report{.bench = "plan", .machine = machine_description(), .cases = {}};
  std::vector<double> first_s;
  std::vector<double> length_m;
  std::vector<double> to_end_ns;
  for (const eval::PlanQuery& q : setup.queries) {
    const nav::PlannedPath path = planner.plan(q.start, q.goal);
    if (path.status != nav::PlanStatus::kFound) continue;
    first_s.push_back(path.first_path_seconds);
    length_m.push_back(path.length_m);
    to_end_ns.push_back(1e9 * path.seconds);
  }
  fmt::print(stderr, "bench plan: apple_ara solved {} of {}\n", first_s.size(), setup.queries.size());
  report.cases.push_back(first_path_row("apple_ara", first_s, length_m, static_cast<int>(first_s.size())));
#ifdef APPLE_PLAN_OMPL_EXE
  for (CaseResult& row : ompl_rows()) report.cases.push_back(std::move(row));
#endif
  report.cases.push_back(row_from_times("ara_to_epsilon_one_or_budget", "apple_ara", to_end_ns));
  return report;
}

}  // namespace apple::bench
