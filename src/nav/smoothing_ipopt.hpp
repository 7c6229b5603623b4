#pragma once
// Ipopt as the path smoother's solver: the adapter from SmoothingProblem to Ipopt's TNLP, and one
// IpoptApplication kept across solves (registering its options costs more than a small solve).
// Ipopt's headers stay in the .cpp.

#include <chrono>
#include <memory>

#include "smoothing_problem.hpp"

namespace apple::nav::detail {

class IpoptSmoothingSolver {
 public:
  /// `tolerance`: how far the constraints may be violated at the solution (m, rad).
  IpoptSmoothingSolver(int max_iterations, double tolerance);
  ~IpoptSmoothingSolver();
  IpoptSmoothingSolver(IpoptSmoothingSolver&&) noexcept;
  IpoptSmoothingSolver& operator=(IpoptSmoothingSolver&&) noexcept;

  /// Runs until solved, failed, out of iterations or past `deadline` (checked every iteration).
  [[nodiscard]] SmoothingSolve solve(const SmoothingProblem& problem, std::chrono::steady_clock::time_point deadline);

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace apple::nav::detail
