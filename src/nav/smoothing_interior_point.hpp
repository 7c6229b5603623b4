#pragma once
// The path smoother's own solver (docs/nav.md, "Path smoother"): a primal-dual interior-point
// method for SmoothingProblem, the algorithm of Waechter and Biegler (Math. Programming 106,
// 2006) that Ipopt implements: Newton steps on the primal-dual equations of a barrier problem
// with inertia correction, a filter line search with second-order corrections, and Ipopt's
// adaptive barrier update (Mehrotra's probing while the KKT error falls, else a fixed mu until
// its barrier problem is solved). What differs is the linear algebra: the KKT system of a
// smoothing problem is small and banded along the path, and here it is factored by Eigen's
// simplicial sparse LDL^T (regularized to be quasi-definite, refined against the exact system),
// its pattern and ordering analysed once per problem, where Ipopt spends most of a solve in
// MUMPS's per-factorization overhead. No restoration phase: where the line search cannot make
// progress the solve fails and the smoother keeps the lattice path, as it does when Ipopt fails.

#include <chrono>
#include <memory>

#include "smoothing_problem.hpp"

namespace apple::nav::detail {

class InteriorPointSmoothingSolver {
 public:
  /// `tolerance`: how far the constraints may be violated at the solution (m, rad).
  InteriorPointSmoothingSolver(int max_iterations, double tolerance);
  ~InteriorPointSmoothingSolver();
  InteriorPointSmoothingSolver(InteriorPointSmoothingSolver&&) noexcept;
  InteriorPointSmoothingSolver& operator=(InteriorPointSmoothingSolver&&) noexcept;

  /// Runs until solved, failed, out of iterations or past `deadline` (checked every iteration).
  [[nodiscard]] SmoothingSolve solve(const SmoothingProblem& problem, std::chrono::steady_clock::time_point deadline);

  struct Workspace;

 private:
  int max_iterations_;
  double tolerance_;
  std::unique_ptr<Workspace> workspace_;  // sized by the last problem, reused when the next fits
};

}  // namespace apple::nav::detail
