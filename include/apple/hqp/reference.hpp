#pragma once
// Slow, obviously correct solvers of the same problem as hqp::solve, for tests and benchmarks.
//
// Both solve equation (4) literally, one level after the other: level p is a dense QP over
// y = (x, w_p),  min |w_p|^2  s.t.  lb_i <= a_i x - w_i <= ub_i (rows of level p), and every row of
// a higher level kept inside its bounds relaxed to include the value it reached at its own level
// (the frozen slacks w_i*), by 1e-12. The last step is min |x - x_ref|^2 over the same constraints.
// Each QP is solved by a textbook primal active-set method in the full (x, w) space, with Bland's
// rule against cycling, rebuilding every factorization from scratch at every step:
//   * solve_reference: the oracle; nullspaces and least-squares by SVD (JacobiSVD).
//   * solve_plain_cascade: the same with column-pivoted QR instead of SVD, a second opinion in the
//     tests. (It was the benchmark baseline until issue 11: a model rebuilt per level per tick, as
//     the paper's Gurobi cascade, it is 9-11x slower than a careful qpmad cascade, so ratios
//     against it flattered; `apple bench hqp` now compares with qpmad and LexLS.)
// They allocate freely and may throw std::invalid_argument on bad input (they are not tick code).

#include <vector>

#include "apple/hqp/stack.hpp"

namespace apple::hqp {

struct ReferenceResult {
  Eigen::VectorXd x;               // (n)
  std::vector<double> violation;   // (P) 2-norm of each level's violations at x
  int iterations = 0;              // active-set steps over all levels
  bool converged = true;           // false if a QP hit the iteration limit
};

[[nodiscard]] ReferenceResult solve_reference(const Stack& stack);
[[nodiscard]] ReferenceResult solve_plain_cascade(const Stack& stack);

}  // namespace apple::hqp
