#pragma once
// hqp::solve: the strictly hierarchical least-squares solver (equations (2)-(4) of the paper).
//
// Level p minimises the squared 2-norm of its own violations v_i = dist(a_i x, [lb_i, ub_i]) over
// the set of x where every higher level keeps its optimal violations (the frozen slacks of eq. 4).
// Rows are weighted by their own scale (a row scaled by 10 counts 100 times more in its level's
// sum), but the solver scales rows of extreme size by exact powers of two, so a row's scale never
// costs accuracy: a row of 1e300 or 1e-300 is solved like a row of 1, and a level whose
// rows' scales differ by more than 2^20 is solved largest rows first (docs/hqp.md, "Scaling").
// Below the last level, x is made unique by a strict regularisation level: the x closest to
// Stack::x_ref (zero if empty) among all lexicographic optima. Infeasible levels are an expected
// outcome and are reported through HqpResult::violation, not as a failure.
//
// Algorithm (docs/hqp.md): a cascade of primal active-set least-squares problems, each solved in
// the nullspace Z of the working constraints of the levels above. One orthonormal basis Q = [Y Z]
// and one triangular factor R of the working constraints are shared by all levels and updated
// when a constraint enters (one Householder reflection) or leaves (Givens rotations). The
// workspace keeps each level's active set for a warm start at the next tick.
//
// Model / workspace / free function: the Stack is read only, every buffer the solve writes is in
// the HqpWorkspace, and solve() allocates nothing once the workspace is built.

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "apple/hqp/stack.hpp"

namespace apple::hqp {

enum class [[nodiscard]] HqpStatus : std::uint8_t {
  kSolved,         // every level met optimally (feasible or in the least-squares sense)
  kMaxIterations,  // SolveOptions::max_iterations reached; x is the last iterate, feasible for
                   // the levels already finished
  kBadInput,       // HqpResult::bad says which level and row, and why; x is not computed
};

enum class BadInputReason : std::uint8_t {
  kNone,
  kSizeMismatch,           // A.cols() != n, lb/ub size != rows, or x_ref size not 0 or n
  kNonFiniteCoefficient,   // NaN or infinity in A
  kNanBound,               // NaN in lb or ub
  kLowerAboveUpper,        // lb > ub, lb == +inf or ub == -inf
  kVariableOutOfRange,     // bound_variable not in [0, n)
  kExceedsWorkspace,       // more variables, rows or levels than the workspace was built for
  kNotRepresentable,       // a bound divided by its row's scale leaves double's range: meeting it
                           // needs an x that double cannot hold (a = 1e-300, a x = 1e300)
};

struct BadInput {
  int level = -1;  // 0-based level, -1 for the stack itself (n, x_ref, number of levels)
  int row = -1;    // 0-based row in the level's numbering (stack.hpp), -1 for the whole level
  BadInputReason reason = BadInputReason::kNone;
};

/// State of one row at the solution.
enum class RowState : std::uint8_t {
  kInactive,  // strictly inside its bounds, or at a bound without holding anything
  kAtLower,   // held at its lower bound (an active inequality)
  kAtUpper,   // held at its upper bound
  kFixed,     // an equality, or a violated row frozen at its least-squares value
};

struct SolveOptions {
  int max_iterations = 1000;  // least-squares solves (active-set steps) over all levels
  bool warm_start = true;     // start each level from the workspace's last active set
  double tolerance = 1e-10;   // feasibility, multiplier and rank tolerance, for rows of
                              // order one (rows of extreme size are scaled to that first)
};

/// Output of solve(). Storage is preallocated by the workspace; do not grow the vectors.
struct HqpResult {
  HqpStatus status = HqpStatus::kSolved;
  BadInput bad;                   // valid when status == kBadInput
  int iterations = 0;             // least-squares solves over all levels
  std::vector<double> x;          // (n) the solution
  std::vector<double> violation;  // (P) 2-norm of each level's violation vector at x
  std::vector<int> level_iterations;  // (P + 1) solves per level, the last one the regularisation
  std::vector<RowState> row_state;    // (sum of rows) every row of every level, level by level
  std::vector<int> row_offset;        // (P + 1) level p's rows are [row_offset[p], row_offset[p+1])

  [[nodiscard]] Eigen::Map<const Eigen::VectorXd> x_vector() const {
    return {x.data(), static_cast<Eigen::Index>(x.size())};
  }
  /// The active set of `level`: one RowState per row in the level's numbering.
  [[nodiscard]] std::span<const RowState> active_set(int level) const {
    return std::span<const RowState>(row_state).subspan(
        static_cast<std::size_t>(row_offset[level]),
        static_cast<std::size_t>(row_offset[level + 1] - row_offset[level]));
  }
};

/// Every buffer a solve writes, sized once for the largest stack it will see. It also remembers
/// the last active set, so reuse one workspace per controller for warm starts.
class HqpWorkspace {
 public:
  /// max_variables >= 1, max_rows_per_level >= 1 (general plus bound rows), max_levels >= 1.
  /// Throws std::invalid_argument otherwise.
  HqpWorkspace(int max_variables, int max_rows_per_level, int max_levels);
  ~HqpWorkspace();
  HqpWorkspace(HqpWorkspace&&) noexcept;
  HqpWorkspace& operator=(HqpWorkspace&&) noexcept;
  HqpWorkspace(const HqpWorkspace&) = delete;
  HqpWorkspace& operator=(const HqpWorkspace&) = delete;

  /// Forgets the last active set: the next solve is a cold start.
  void reset_warm_start();

  struct Impl;
  [[nodiscard]] Impl& impl() { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

/// Solves `stack`. Returns a reference to the result held in `workspace`, valid until the next
/// solve with it. Never throws and never allocates; bad input is reported in the result.
[[nodiscard]] const HqpResult& solve(const Stack& stack, HqpWorkspace& workspace,
                                     const SolveOptions& options = {});

/// Checks `stack` against the solver's input contract (and, if given, a workspace's capacity).
/// Returns BadInputReason::kNone if it is valid.
[[nodiscard]] BadInput validate(const Stack& stack, int max_variables = -1,
                                int max_rows_per_level = -1, int max_levels = -1);

/// "solved", "max_iterations", "bad_input"; the names of BadInputReason and RowState values.
[[nodiscard]] const char* to_string(HqpStatus status);
[[nodiscard]] const char* to_string(BadInputReason reason);
[[nodiscard]] const char* to_string(RowState state);

/// Violation 2-norm of every level at x, (P). Allocates; for tests and tools.
[[nodiscard]] std::vector<double> level_violations(const Stack& stack,
                                                   const Eigen::Ref<const Eigen::VectorXd>& x);

}  // namespace apple::hqp
