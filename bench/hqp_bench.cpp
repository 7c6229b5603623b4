// apple bench hqp: the hierarchical QP, cold and warm-started, side by side with the plain cascade
// (each level a dense QP rebuilt from scratch, as the paper's Gurobi cascade) and the SVD oracle.
// The baselines have no warm start: their *_warm rows repeat the cold computation.
//
// Cases: stack_a and stack_b, the synthetic controller shapes of include/apple/hqp/
// example_stacks.hpp; grasp, 50 stacks recorded from the closed-loop grasp of
// src/control/test/grasp_closed_loop_test.cpp (joint limits and 12 capsule distances on level 0,
// the grasp interval on level 1, posture on level 2) at 10 ticks along the convergence from each
// of 5 seeded starts. A grasp call solves the next recorded stack; warm solves them in tick order
// with one workspace, as the controller does. grasp_sequence is a real tick sequence: the first 500
// consecutive ticks (1 s at 500 Hz) of one start, solved in order, so a warm solve starts from the
// previous tick's active set exactly as in the controller (issue 11's figure). grasp_synthetic is
// apple::testing::make_grasp_like_stack(): a cold start with many distance rows violated at once
// (about 20 active-set steps), the worst case.

#include <benchmark/benchmark.h>
#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "apple/testing/grasp_scene.hpp"
#include "apple/control/task_library.hpp"
#include "apple/testing/example_stacks.hpp"
#include "apple/hqp/reference.hpp"
#include "apple/hqp/solver.hpp"
#include "bench_report.hpp"

namespace apple::bench {
namespace {

using Stacks = std::vector<hqp::Stack>;

// The scene of the controller's closed-loop test (control/grasp_scene.hpp).
const std::string kUrdfPath = std::string(APPLE_SOURCE_ROOT) + "/models/apple/apple_iiwa14.urdf";
constexpr double kDt = 0.002;  // s
// Recorded ticks of each start: runs of consecutive ticks (the warm case then starts mostly from
// the previous tick, as in the controller) at the start of the motion, half-way and converged.
constexpr int kRecordedTicks[] = {0, 1, 2, 3, 100, 101, 102, 1000, 1001, 1002};
constexpr int kStarts = 5;

/// The closed-loop grasp of each seeded start, kDt per tick; `keep(start, tick)` says which ticks'
/// stacks to record, up to `last_tick`.
template <typename Keep>
Stacks record_grasp(int starts, int last_tick, Keep keep) {
  const robot::Model model = robot::Model::from_urdf_file(kUrdfPath);
  const apple::testing::GraspScene scene =
      apple::testing::grasp_scene(model, catalog::load_catalog(std::string(APPLE_SOURCE_ROOT) + "/models/apple/catalog.yaml"));
  control::ArmController controller(model, {.period = kDt});
  apple::testing::add_scene_safety(controller, scene, 0);
  apple::testing::add_scene_interval(controller, scene, model.link_index("palm"), 1);
  controller.add(std::make_unique<control::Posture>(scene.q_nominal), 2, {.gain = 0.5});

  std::mt19937 rng(777);
  Stacks stacks;
  for (int start = 0; start < starts; ++start) {
    JointVector q = apple::testing::random_start(model, scene, rng);
    for (int tick = 0; tick <= last_tick; ++tick) {
      const control::ArmTickResult& result = controller.tick(q);
      if (keep(start, tick)) stacks.push_back(controller.stack());
      q += result.qdot * kDt;
    }
  }
  return stacks;
}

Stacks record_grasp_stacks() {
  return record_grasp(kStarts, kRecordedTicks[std::size(kRecordedTicks) - 1], [](int, int tick) {
    return std::find(std::begin(kRecordedTicks), std::end(kRecordedTicks), tick) != std::end(kRecordedTicks);
  });
}

Stacks record_grasp_sequence() {
  constexpr int kTicks = 500;
  return record_grasp(1, kTicks - 1, [](int, int) { return true; });
}

/// Registers `name`_cold and `name`_warm for every impl; each call solves the next stack of the
/// sequence.
void add_stack_cases(const std::string& name, const std::shared_ptr<const Stacks>& stacks) {
  int max_rows = 1;
  int max_levels = 1;
  for (const hqp::Stack& stack : *stacks) {
    for (const hqp::Level& level : stack.levels) max_rows = std::max(max_rows, level.rows());
    max_levels = std::max(max_levels, static_cast<int>(stack.levels.size()));
  }
  const int n = stacks->front().n;
  for (const bool warm : {false, true}) {
    const std::string case_name = name + (warm ? "_warm" : "_cold");
    add_case(case_name, "apple", [stacks, n, max_rows, max_levels, warm](benchmark::State& state) {
      hqp::HqpWorkspace workspace(n, max_rows, max_levels);
      const hqp::SolveOptions options{.warm_start = warm};
      // Fills the warm start. A stack the solver does not solve would time a different path.
      if (const hqp::HqpStatus status = hqp::solve(stacks->back(), workspace, options).status;
          status != hqp::HqpStatus::kSolved) {
        state.SkipWithError(fmt::format("warm-up solve: {}", hqp::to_string(status)).c_str());
        return;
      }
      std::size_t i = 0;
      for (auto _ : state) {
        const hqp::HqpResult& result = hqp::solve((*stacks)[i], workspace, options);
        if (result.status != hqp::HqpStatus::kSolved) {
          state.SkipWithError(fmt::format("solve of stack {}: {}", i, hqp::to_string(result.status)).c_str());
          break;
        }
        benchmark::DoNotOptimize(result.x.data());
        benchmark::ClobberMemory();
        i = (i + 1) % stacks->size();
      }
    });
    add_case(case_name, "cascade", [stacks](benchmark::State& state) {
      std::size_t i = 0;
      for (auto _ : state) {
        const hqp::ReferenceResult result = hqp::solve_plain_cascade((*stacks)[i]);
        benchmark::DoNotOptimize(result.x.data());
        i = (i + 1) % stacks->size();
      }
    });
    add_case(case_name, "oracle", [stacks](benchmark::State& state) {
      std::size_t i = 0;
      for (auto _ : state) {
        const hqp::ReferenceResult result = hqp::solve_reference((*stacks)[i]);
        benchmark::DoNotOptimize(result.x.data());
        i = (i + 1) % stacks->size();
      }
    });
  }
}

}  // namespace

void add_hqp_cases() {
  add_stack_cases("stack_a", std::make_shared<const Stacks>(Stacks{apple::testing::make_stack_a()}));
  add_stack_cases("stack_b", std::make_shared<const Stacks>(Stacks{apple::testing::make_stack_b()}));
  add_stack_cases("grasp", std::make_shared<const Stacks>(record_grasp_stacks()));
  add_stack_cases("grasp_sequence", std::make_shared<const Stacks>(record_grasp_sequence()));
  add_stack_cases("grasp_synthetic", std::make_shared<const Stacks>(Stacks{apple::testing::make_grasp_like_stack()}));
}

}  // namespace apple::bench
