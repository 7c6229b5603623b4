// apple bench hqp: the hierarchical QP on the controller's stack shapes (include/apple/hqp/
// example_stacks.hpp), cold and warm-started, side by side with the plain cascade (each level a
// dense QP rebuilt from scratch, as the paper's Gurobi cascade) and the SVD oracle. The baselines
// have no warm start: their *_warm rows repeat the cold computation.

#include <benchmark/benchmark.h>

#include <functional>
#include <string>

#include "apple/hqp/example_stacks.hpp"
#include "apple/hqp/reference.hpp"
#include "apple/hqp/solver.hpp"
#include "bench_report.hpp"

namespace apple::bench {
namespace {

void add_stack_cases(const std::string& name, const hqp::Stack& stack) {
  for (const bool warm : {false, true}) {
    const std::string case_name = name + (warm ? "_warm" : "_cold");
    add_case(case_name, "apple", [stack, warm](benchmark::State& state) {
      hqp::HqpWorkspace workspace(stack.n, 32, static_cast<int>(stack.levels.size()));
      const hqp::SolveOptions options{.warm_start = warm};
      (void)hqp::solve(stack, workspace, options);  // fills the warm start
      for (auto _ : state) {
        const hqp::HqpResult& result = hqp::solve(stack, workspace, options);
        benchmark::DoNotOptimize(result.x.data());
        benchmark::ClobberMemory();
      }
    });
    add_case(case_name, "cascade", [stack](benchmark::State& state) {
      for (auto _ : state) {
        const hqp::ReferenceResult result = hqp::solve_plain_cascade(stack);
        benchmark::DoNotOptimize(result.x.data());
      }
    });
    add_case(case_name, "oracle", [stack](benchmark::State& state) {
      for (auto _ : state) {
        const hqp::ReferenceResult result = hqp::solve_reference(stack);
        benchmark::DoNotOptimize(result.x.data());
      }
    });
  }
}

}  // namespace

void add_hqp_cases() {
  add_stack_cases("stack_a", hqp::make_stack_a());
  add_stack_cases("stack_b", hqp::make_stack_b());
  add_stack_cases("grasp", hqp::make_grasp_like_stack());
}

}  // namespace apple::bench
