// apple bench smooth: the path smoother with apple's interior-point solver against the same
// smoother with Ipopt 3.11 (MUMPS; adaptive mu, exact Hessian, as docs/nav.md sets it up), on the
// same lattice paths of cross-hall queries (>= 25 m apart) in the generated 50 x 30 m warehouse of
// `apple bench plan`, start and goal moved off the lattice as a localization estimate would be.
// Same SmoothingProblem, same tolerances, same budget (SmootherConfig's). Steady state: one
// smoother per solver, reused across paths (Ipopt's application and apple's workspace kept); each
// path is smoothed kRepeats times and its median time is the path's. Rows: the time per path, with
// the share smoothed, iterations, end error and length as metrics.

#include <fmt/core.h>

#include <algorithm>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "apple/core/statistics.hpp"
#include "apple/interfaces/truck_driver.hpp"
#include "apple/nav/lattice_planner.hpp"
#include "apple/nav/path_smoother.hpp"
#include "bench_report.hpp"
#include "plan_bench_setup.hpp"

namespace apple::bench {
namespace {

constexpr int kSmoothQueries = 30;
constexpr int kRepeats = 3;
constexpr std::uint64_t kSmoothSeed = 2;  // the queries' and the offsets' (the plan bench's hall)

struct Query {
  Pose2 start;
  Pose2 goal;
  std::vector<nav::PathPoint> lattice;
  double lattice_length_m = 0.0;  // the planner's, as apple eval plan divides by
};

}  // namespace

Report measure_smooth(const RunOptions& /*options: kRepeats per path*/) {
  const PlanBenchSetup setup = make_plan_bench_setup();
  nav::LatticePlanner planner(*setup.set, setup.grid, {.time_budget_s = kPlanBudget_s}, setup.costs);
  std::mt19937_64 rng(kSmoothSeed);
  std::uniform_real_distribution<double> offset(-1.0, 1.0);
  std::vector<Query> queries;
  for (const eval::PlanQuery& q : eval::random_plan_queries(planner, setup.grid, kSmoothQueries, kPlanCrossHall_m, kSmoothSeed)) {
    // A few centimetres and a degree or two off the lattice state, like a localized pose.
    auto moved = [&](const Pose2& p) { return Pose2{p.x_m + 0.05 * offset(rng), p.y_m + 0.05 * offset(rng), p.theta_rad + 0.03 * offset(rng)}; };
    Query query{.start = moved(q.start), .goal = moved(q.goal), .lattice = {}};
    const nav::PlannedPath plan = planner.plan(query.start, query.goal);
    if (plan.status != nav::PlanStatus::kFound) continue;
    query.lattice = nav::path_points(plan, *setup.set, setup.grid);
    query.lattice_length_m = plan.length_m;
    queries.push_back(std::move(query));
  }
  fmt::print(stderr, "bench smooth: {} of {} cross-hall queries planned\n", queries.size(), kSmoothQueries);

  Report report{.bench = "smooth", .machine = machine_description(), .cases = {}};
  const interfaces::TricycleGeometry geometry;
  const interfaces::TricycleLimits limits;
  for (const auto& [impl, solver] : {std::pair{"apple_interior_point", nav::SmootherSolver::kInteriorPoint},
                                     std::pair{"ipopt_mumps", nav::SmootherSolver::kIpopt}}) {
    nav::PathSmoother smoother(setup.grid, setup.set->footprints.front(), geometry, limits, {.solver = solver});
    std::vector<double> ns, iterations, length_ratio, path_m;
    double worst_end_m = 0.0;
    double worst_end_deg = 0.0;
    int smoothed = 0;
    int failed = 0;
    int budget_spent = 0;
    int collides = 0;
    for (const Query& q : queries) {
      std::vector<double> repeat_ns;
      nav::SmoothedPath path;
      for (int k = 0; k < kRepeats; ++k) {
        path = smoother.smooth(q.lattice, q.start, q.goal);
        repeat_ns.push_back(1e9 * path.seconds);
      }
      ns.push_back(percentile(repeat_ns, 0.5));
      failed += path.status == nav::SmoothStatus::kSolverFailed ? 1 : 0;
      budget_spent += path.status == nav::SmoothStatus::kBudgetSpent ? 1 : 0;
      collides += path.status == nav::SmoothStatus::kCollides ? 1 : 0;
      if (path.status != nav::SmoothStatus::kSmoothed) continue;
      ++smoothed;
      iterations.push_back(path.iterations);
      path_m.push_back(path.length_m);
      length_ratio.push_back(path.length_m / q.lattice_length_m);
      worst_end_m = std::max(worst_end_m, path.end_position_error_m);
      worst_end_deg = std::max(worst_end_deg, path.end_heading_error_rad * 180.0 / std::numbers::pi);
    }
    fmt::print(stderr, "bench smooth: {} smoothed {} of {} (fell back: {} solver failed, {} budget spent, {} collide between discs)\n", impl,
               smoothed, queries.size(), failed, budget_spent, collides);
    report.cases.push_back(row_from_times("smooth_cross_hall_50x30", impl, ns,
                                          {{"smoothed_fraction", queries.empty() ? 0.0 : static_cast<double>(smoothed) / static_cast<double>(queries.size())},
                                           {"path_length_median_m", path_m.empty() ? 0.0 : percentile(path_m, 0.5)},
                                           {"iterations_median", iterations.empty() ? 0.0 : percentile(iterations, 0.5)},
                                           {"length_over_lattice_median", length_ratio.empty() ? 0.0 : percentile(length_ratio, 0.5)},
                                           {"end_error_max_m", worst_end_m},
                                           {"end_error_max_deg", worst_end_deg}}));
  }
  return report;
}

}  // namespace apple::bench
