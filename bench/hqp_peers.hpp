#pragma once
// Peer solvers of `apple bench hqp`: the strict hierarchy of docs/hqp.md solved with two public
// libraries, compiled only when bench/CMakeLists.txt is given their sources (APPLE_HQP_PEERS_DIR;
// the build then defines APPLE_WITH_HQP_PEERS). Their headers stay in hqp_peers.cpp.
//
//   * QpmadCascade: qpmad (Goldfarb-Idnani dual active set, github.com/asherikov/qpmad), the
//     problem of docs/hqp.md solved literally, one dense QP per level with frozen slacks, then
//     min |x - x_ref|^2: a careful user's cascade of a general-purpose QP solver.
//   * LexlsSolver: LexLS's LexLSI (lexicographic primal active set on the l-QR,
//     github.com/jrl-umi3218/lexls), all levels in one problem plus the level x = x_ref.
//
// Both are sized once for the largest stack and reuse every object across calls; both solve cold
// (neither is given the last solution), like hqp::solve with SolveOptions{.warm_start = false}.

#include <Eigen/Core>

#include <memory>

#include "apple/hqp/stack.hpp"

namespace apple::bench {

class QpmadCascade {
 public:
  /// Sizes as for hqp::HqpWorkspace: variables, rows of a level (general plus bound), levels.
  QpmadCascade(int max_n, int max_rows_per_level, int max_levels);
  ~QpmadCascade();
  QpmadCascade(QpmadCascade&&) noexcept;
  QpmadCascade& operator=(QpmadCascade&&) noexcept;

  /// x (resized to stack.n) is the lexicographic optimum. False for a stack hqp::validate refuses
  /// (or larger than the sizes), or if a QP failed (qpmad threw or hit its iteration limit).
  bool solve(const hqp::Stack& stack, Eigen::VectorXd& x);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

class LexlsSolver {
 public:
  LexlsSolver(int max_n, int max_rows_per_level, int max_levels);
  ~LexlsSolver();
  LexlsSolver(LexlsSolver&&) noexcept;
  LexlsSolver& operator=(LexlsSolver&&) noexcept;

  /// As QpmadCascade::solve; false also if LexLSI stopped at its factorization limit.
  bool solve(const hqp::Stack& stack, Eigen::VectorXd& x);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace apple::bench
