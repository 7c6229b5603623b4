#pragma once
// Internals of hqp::solve: the workspace layout. Not installed; only solver.cpp and its tests use it.

#include <cstdint>
#include <vector>

#include "apple/hqp/solver.hpp"

namespace apple::hqp {

/// What a row currently does in the active-set method.
enum class Role : std::uint8_t {
  kInactive,   // not held; must stay inside its bounds (blocks steps) if its level is done or current
  kObjective,  // a row of the current level counted in the least-squares objective, at `side`
  kActive,     // in the working set W, held at its bound `side`; may be released
  kFrozen,     // in W, held at its value (an equality or a violated row of a finished level)
  kImplied,    // frozen, but linearly dependent on frozen rows in W, so held without being in W
};

inline constexpr std::uint8_t kLower = 0;
inline constexpr std::uint8_t kUpper = 1;

/// Vectors over the variables are stored with this many entries when the workspace holds at most
/// this many variables, zero-padded beyond n: the solver's hot loops then have a compile-time
/// length and vectorise (docs/hqp.md, "Implementation").
inline constexpr int kFixedStride = 8;

struct HqpWorkspace::Impl {
  Impl(int max_variables, int max_rows_per_level, int max_levels);

  int max_n;
  int max_rows;
  int max_levels;
  int max_total;
  int stride;  // entries of every vector over the variables: kFixedStride, or max_n if larger

  // The stack being solved, flattened: flat row r is row (r - row_offset[p]) of level p.
  int n = 0;
  int levels = 0;
  int total_rows = 0;
  std::vector<int> row_offset;     // (P + 1)
  Eigen::MatrixXd coeff;           // (stride x max_total) column r = coefficients of row r, zero-padded
  std::vector<int> variable;       // (T) bound rows: variable index; general rows: -1
  std::vector<double> lo, hi;      // (T)
  std::vector<double> row_norm;    // (T)
  std::vector<Role> role;          // (T)
  std::vector<std::uint8_t> side;  // (T) kLower / kUpper
  // a_r x for the current x, kept up to date by every step for the rows the step can move (rows
  // of started levels that are neither in W nor implied); a_r d of the last step.
  std::vector<double> value;       // (T)
  std::vector<double> slope;       // (T)

  // Working set W: k independent rows, W^T = Q(:, 0:k) R, and Z = Q(:, k:n) spans its nullspace.
  // Q is block-diagonal: the orthogonal (n x n) block, then the identity up to stride.
  Eigen::MatrixXd Q;       // (stride x stride)
  Eigen::MatrixXd R;       // (max_n x max_n) upper triangular in its leading k x k block
  std::vector<int> w_row;  // (max_n) flat row of each column of R
  int k = 0;
  int active_in_w = 0;     // columns of W that are active inequalities (releasable)
  // A frozen row is held by W but perhaps only through an active inequality: W must be rebuilt
  // frozen rows first before any active inequality leaves it.
  bool rebuild_pending = false;

  // Scratch, (stride) and zero beyond n unless noted.
  Eigen::VectorXd x, d, u, g, z, x_ref;
  Eigen::VectorXd work;                                // (max(stride, max_rows)) any content
  Eigen::MatrixXd M;                                   // (stride x max_rows) least-squares matrix, transposed
  Eigen::VectorXd rho;                                 // (max_rows) least-squares right side
  std::vector<int> s_row;                              // (max_rows) objective rows
  std::vector<int> perm;                               // (max_n)
  std::vector<int> releasable;                         // (max_n)

  // Warm start: the side each row had in its level's objective at the end of the last solve.
  std::vector<std::uint8_t> warm_side;  // (max_total) 0 none, 1 + kLower, 1 + kUpper
  // The first level at whose end each row was an active inequality in W (-1: none): for the
  // solve in progress, and for the last one (to seed W at that level).
  std::vector<int> warm_active_level;   // (max_total)
  std::vector<int> enter_level;         // (max_total)
  Eigen::VectorXd warm_x;               // (stride) the last solution
  std::vector<int> warm_offset;         // (max_levels + 1) shape of the last stack
  int warm_n = -1;
  bool warm_valid = false;

  HqpResult result;
};

}  // namespace apple::hqp
