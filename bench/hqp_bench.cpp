// apple bench hqp: the hierarchical QP, cold and warm-started, side by side with two peers built
// from their public sources when the build is given them (-DAPPLE_HQP_PEERS_DIR, docs/hqp.md): a
// careful qpmad cascade and LexLS's LexLSI (hqp_peers.hpp). The peers solve cold; apple's *_warm
// rows are to be read against their *_cold rows.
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
// (about 20 active-set steps), the worst case. <family>_n<N>: 16 generated stacks of each family of
// apple/testing/random_stacks.hpp with N = 8, 14, 20 and 30 variables. mpc: 8 condensed MPC stacks
// of the truck's path tracking (60 variables, 120 bounds, 100 inequalities; make_mpc_stack). With
// the peers, each family and mpc also has <name>_worst: the one stack of it on which apple does
// worst against the faster peer (chosen by a pre-pass timing each stack alone; stderr gives the
// count of stacks on which a peer was faster).

#include <benchmark/benchmark.h>
#include <fmt/core.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "apple/control/task_library.hpp"
#include "apple/hqp/solver.hpp"
#include "apple/testing/example_stacks.hpp"
#include "apple/testing/grasp_scene.hpp"
#include "apple/testing/random_stacks.hpp"
#include "bench_report.hpp"
#include "hqp_peers.hpp"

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

/// Workspace sizes for every stack of `stacks`.
apple::testing::StackShape largest_shape(const Stacks& stacks) {
  apple::testing::StackShape largest{.n = 1, .levels = 1, .rows_per_level = 1};
  for (const hqp::Stack& stack : stacks) {
    const apple::testing::StackShape shape = apple::testing::shape_of(stack);
    largest = {.n = std::max(largest.n, shape.n), .levels = std::max(largest.levels, shape.levels),
               .rows_per_level = std::max(largest.rows_per_level, shape.rows_per_level)};
  }
  return largest;
}

/// `case_name` for apple: each call solves the next stack of the sequence with one workspace,
/// warm-started from the previous call's solve or cold.
void add_apple_case(const std::string& case_name, const std::shared_ptr<const Stacks>& stacks, bool warm) {
  add_case(case_name, "apple", [stacks, warm](benchmark::State& state) {
    const apple::testing::StackShape shape = largest_shape(*stacks);
    hqp::HqpWorkspace workspace(shape.n, shape.rows_per_level, shape.levels);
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
}

#if APPLE_WITH_HQP_PEERS
/// `case_name` for a peer solver (QpmadCascade or LexlsSolver), sized once, cold on every call.
template <typename Peer>
void add_peer_case(const std::string& case_name, const std::string& impl, const std::shared_ptr<const Stacks>& stacks) {
  add_case(case_name, impl, [stacks](benchmark::State& state) {
    const apple::testing::StackShape shape = largest_shape(*stacks);
    Peer peer(shape.n, shape.rows_per_level, shape.levels);
    Eigen::VectorXd x;
    std::size_t i = 0;
    for (auto _ : state) {
      if (!peer.solve((*stacks)[i], x)) {
        state.SkipWithError(fmt::format("solve of stack {} failed", i).c_str());
        break;
      }
      benchmark::DoNotOptimize(x.data());
      benchmark::ClobberMemory();
      i = (i + 1) % stacks->size();
    }
  });
}

/// The best of `repetitions` wall-clock times of `solve()`, in s.
template <typename Solve>
double best_time_s(int repetitions, Solve solve) {
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i < repetitions; ++i) {
    const auto start = std::chrono::steady_clock::now();
    solve();
    best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  return best;
}

struct PeerComparison {
  std::shared_ptr<const Stacks> kept;   // the stacks both peers solve to apple's x
  std::shared_ptr<const Stacks> worst;  // the one of them apple does worst on; empty if not timed
};

/// One pass over `stacks` with apple and both peers. The stacks both peers solve to apple's x
/// (within 1e-6 relative) are kept; the others are left out of the case for every impl, so that all
/// time the same problems, and said so on stderr. (qpmad needs a regularised Hessian, which biases
/// or breaks some ill-conditioned levels; LexLSI can reach its factorization limit.) Of more than
/// one stack, every kept one is also timed alone (best of a few cold solves) to find the one on
/// which apple does worst against the faster peer, and stderr says on how many a peer was faster:
/// the goal is per stack ("never slower on any"), which a case's mean over its stacks hides.
PeerComparison compare_with_peers(const std::string& name, const Stacks& stacks) {
  constexpr int kRepetitions = 5;
  const bool find_worst = stacks.size() > 1;
  const apple::testing::StackShape shape = largest_shape(stacks);
  hqp::HqpWorkspace workspace(shape.n, shape.rows_per_level, shape.levels);
  QpmadCascade qpmad(shape.n, shape.rows_per_level, shape.levels);
  LexlsSolver lexls(shape.n, shape.rows_per_level, shape.levels);
  Eigen::VectorXd x;
  auto agrees = [&](auto& peer, const hqp::Stack& stack, const Eigen::VectorXd& expected) {
    return peer.solve(stack, x) && (x - expected).lpNorm<Eigen::Infinity>() <= 1e-6 * (1.0 + expected.norm());
  };
  auto kept = std::make_shared<Stacks>();
  std::size_t worst = 0;
  double worst_ratio = std::numeric_limits<double>::infinity();
  int peer_faster = 0;
  for (const hqp::Stack& stack : stacks) {
    const hqp::HqpResult& result = hqp::solve(stack, workspace, {.warm_start = false});
    const Eigen::VectorXd expected = result.x_vector();
    if (result.status != hqp::HqpStatus::kSolved || !agrees(qpmad, stack, expected) || !agrees(lexls, stack, expected)) {
      continue;
    }
    kept->push_back(stack);
    if (!find_worst) continue;
    const double apple_s = best_time_s(kRepetitions, [&] { (void)hqp::solve(stack, workspace, {.warm_start = false}); });
    const double qpmad_s = best_time_s(kRepetitions, [&] { (void)qpmad.solve(stack, x); });
    const double lexls_s = best_time_s(kRepetitions, [&] { (void)lexls.solve(stack, x); });
    const double ratio = std::min(qpmad_s, lexls_s) / apple_s;
    if (ratio < 1.0) ++peer_faster;
    if (ratio < worst_ratio) {
      worst_ratio = ratio;
      worst = kept->size() - 1;
    }
  }
  if (kept->size() < stacks.size()) {
    fmt::print(stderr, "bench hqp: {}: {} of {} stacks left out: a peer failed on them or disagreed with apple\n",
               name, stacks.size() - kept->size(), stacks.size());
  }
  PeerComparison comparison{.kept = kept, .worst = nullptr};
  if (find_worst && kept->size() > 1) {
    fmt::print(stderr, "bench hqp: {}: a peer faster than apple on {} of {} stacks (each alone, best of {}); "
               "the worst, stack {}, is case {}_worst (pre-pass ratio {:.2f})\n",
               name, peer_faster, kept->size(), kRepetitions, worst, name, worst_ratio);
    comparison.worst = std::make_shared<const Stacks>(Stacks{(*kept)[worst]});
  }
  return comparison;
}
#endif

/// `name`_cold: apple and, when built with them, the peers, every one cold; with `warm` also
/// `name`_warm: apple warm-started from the previous stack of the sequence (the peers are given
/// no warm start, so their cold rows are the comparison).
void add_stack_cases(const std::string& name, std::shared_ptr<const Stacks> stacks, bool warm) {
#if APPLE_WITH_HQP_PEERS
  // A sequence stays whole: its warm case needs consecutive ticks. The generated families and the
  // MPC stacks also get their worst stack for apple on its own.
  PeerComparison comparison{.kept = stacks, .worst = nullptr};
  if (!warm) comparison = compare_with_peers(name, *stacks);
  if (comparison.kept->empty()) return;
  for (const auto& [suffix, cases] : {std::pair{"_cold", comparison.kept}, std::pair{"_worst", comparison.worst}}) {
    if (!cases) continue;
    add_apple_case(name + suffix, cases, false);
    add_peer_case<QpmadCascade>(name + suffix, "qpmad", cases);
    add_peer_case<LexlsSolver>(name + suffix, "lexls", cases);
  }
#else
  add_apple_case(name + "_cold", stacks, false);
#endif
  if (warm) add_apple_case(name + "_warm", stacks, true);
}

/// 16 stacks of each generated family (apple/testing/random_stacks.hpp) at each size, cold.
void add_family_cases() {
  constexpr int kStacksPerCase = 16;
  constexpr apple::testing::StackFamily kFamilies[] = {
      apple::testing::StackFamily::kFeasible, apple::testing::StackFamily::kInfeasible,
      apple::testing::StackFamily::kRankDeficient, apple::testing::StackFamily::kMixed};
  for (const int n : {8, 14, 20, 30}) {
    for (const apple::testing::StackFamily family : kFamilies) {
      auto stacks = std::make_shared<const Stacks>(apple::testing::make_stack_family(family, n, kStacksPerCase, 1000));
      add_stack_cases(fmt::format("{}_n{}", apple::testing::to_string(family), n), stacks, false);
    }
  }
}

}  // namespace

void add_hqp_cases() {
  add_stack_cases("stack_a", std::make_shared<const Stacks>(Stacks{apple::testing::make_stack_a()}), true);
  add_stack_cases("stack_b", std::make_shared<const Stacks>(Stacks{apple::testing::make_stack_b()}), true);
  add_stack_cases("grasp", std::make_shared<const Stacks>(record_grasp_stacks()), true);
  add_stack_cases("grasp_sequence", std::make_shared<const Stacks>(record_grasp_sequence()), true);
  add_stack_cases("grasp_synthetic", std::make_shared<const Stacks>(Stacks{apple::testing::make_grasp_like_stack()}), true);
  add_family_cases();
  Stacks mpc;
  for (std::uint32_t seed = 1; seed <= 8; ++seed) mpc.push_back(apple::testing::make_mpc_stack(seed));
  add_stack_cases("mpc", std::make_shared<const Stacks>(std::move(mpc)), false);
}

}  // namespace apple::bench
