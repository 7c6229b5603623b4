#pragma once
// Internals of hqp::solve: the workspace layout, and loading a stack into it. Not installed; only
// the solver's sources and its tests use it.

#include <bit>
#include <cmath>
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

/// Vectors over the variables are stored with the first of these lengths that holds the
/// workspace's variables, zero-padded beyond n: the solver's hot loops then have a compile-time
/// length and vectorise (docs/hqp.md, "Implementation"). Wider workspaces use their own width at
/// run time.
inline constexpr int kFixedStrides[] = {8, 16, 32};

/// The stride of a workspace for `max_variables` variables.
[[nodiscard]] constexpr int stride_for(int max_variables) {
  for (const int stride : kFixedStrides) {
    if (max_variables <= stride) return stride;
  }
  return max_variables;
}

/// A 2-norm accumulated as largest * sqrt(sum of squares relative to it), which cannot overflow
/// before the norm itself does.
struct ScaledNorm {
  double largest = 0.0;
  double sum = 0.0;

  void add(double v) {
    if (v > largest) {
      sum = sum * (largest / v) * (largest / v) + 1.0;
      largest = v;
    } else if (v > 0.0) {
      sum += (v / largest) * (v / largest);
    }
  }
  [[nodiscard]] double value() const { return largest * std::sqrt(sum); }
};

struct HqpWorkspace::Impl {
  Impl(int max_variables, int max_rows_per_level, int max_levels);

  int max_n;
  int max_rows;
  int max_levels;
  int max_total;
  int max_solver_levels;  // max_levels + max_total: every tier holds a row, an empty level is one
  int stride;  // entries of every vector over the variables: stride_for(max_n)

  // The stack being solved, flattened and scaled (load_stack). A general row of extreme size
  // (2-norm outside [2^-20, 2^21)) is multiplied with its bounds by 2^-exponent, the exact power of
  // two (exponent a multiple of 10) that brings its 2-norm into [2^-5, 2^5): no row's scale then
  // costs accuracy or overflows a product. Each stack level is one or more solver levels
  // ("tiers"): a level whose rows' scales span more than kTierGap binary orders is solved largest
  // rows first, as the weighted least squares does in the limit. In a tier, a row's scaled
  // residual is weighted by 2^(exponent - tier_scale), so the tier's least squares is the stack's
  // own, divided by 2^tier_scale: 0 for a tier of ordinary rows, else the binary exponent of its
  // largest row (whose weighted norm is then in [1, 2)).
  // Flat row r belongs to solver level p if row_offset[p] <= r < row_offset[p + 1].
  int n = 0;
  int levels = 0;                  // solver levels
  int stack_levels = 0;            // the stack's levels
  int total_rows = 0;
  std::vector<int> row_offset;     // (levels + 1)
  std::vector<int> level_of;       // (levels + 1) stack level of each solver level; the last: stack_levels
  std::vector<int> tier_scale;     // (levels) a weighted residual times 2^tier_scale is in the
                                   // stack's units (the comment above)
  Eigen::MatrixXd coeff;           // (stride x max_total) column r = scaled coefficients of row r, zero-padded
  std::vector<int> variable;       // (T) bound rows: variable index; general rows: -1
  std::vector<double> lo, hi;      // (T) scaled bounds
  std::vector<double> row_norm;    // (T) 2-norm of the scaled row
  std::vector<int> exponent;       // (T) the row was scaled by 2^-exponent (0 for bound rows)
  std::vector<double> weight;      // (T) factor of the row's scaled residual in its level's
                                   // objective: 2^(exponent - tier_scale)
  std::vector<int> source_row;     // (T) the row's index in the stack's flat numbering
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

  // Q^T a_r of the current level's objective rows, kept up to date through every change of Q, so
  // that a least-squares step costs O(n) per objective row instead of a fresh O(n^2) projection.
  Eigen::MatrixXd projection;               // (stride x max_rows) column i: row projected[i]
  std::vector<int> projected;               // (max_rows) the rows whose projection is kept, any order
  int projected_count = 0;
  std::vector<int> projection_slot;         // (max_total) column of `projection` of each row, -1: none
  std::vector<double> rotation_c, rotation_s;  // (max_n) the Givens rotations of one removal from W

  // Scratch, (stride) and zero beyond n unless noted.
  Eigen::VectorXd x, d, u, g, z, x_ref;
  Eigen::VectorXd column_norm2;                        // least_squares: exact column norms
  Eigen::VectorXd work;                                // (max(stride, max_rows)) any content
  Eigen::MatrixXd M;                                   // (stride x max_rows) least-squares matrix, transposed
  Eigen::VectorXd rho;                                 // (max_rows) least-squares right side
  std::vector<int> s_row;                              // (max_rows) objective rows
  std::vector<int> perm;                               // (max_n)
  std::vector<int> releasable;                         // (max_n)
  std::vector<int> level_exponent;                     // (max_rows) load_stack: exponents of one level's rows
  std::vector<int> tier_top;                           // (max_rows + 1) load_stack: largest exponent of each tier
  std::vector<ScaledNorm> level_norm;                  // (max_levels) write_result: violation norms

  // Warm start: the side each row had in its level's objective at the end of the last solve.
  std::vector<std::uint8_t> warm_side;  // (max_total) 0 none, 1 + kLower, 1 + kUpper
  // The first level at whose end each row was an active inequality in W (-1: none): for the
  // solve in progress, and for the last one (to seed W at that level).
  std::vector<int> warm_active_level;   // (max_total)
  std::vector<int> enter_level;         // (max_total)
  Eigen::VectorXd warm_x;               // (stride) the last solution
  std::vector<int> warm_offset;         // (max_solver_levels + 2) shape of the last stack, -1 beyond
  int warm_n = -1;
  bool warm_valid = false;

  HqpResult result;
};

/// Stack levels whose rows' binary exponents differ by this much or more are solved as separate
/// tiers: their weights differ by at least 2^20, so the weighted optimum is the tiered one to
/// about 2^-40 relative, while one least-squares problem over both would lose the small rows to
/// the rank test.
inline constexpr int kTierGap = 20;

/// validate() without the representability test, which load_stack does as it scales the rows.
[[nodiscard]] BadInput validate_shape(const Stack& stack, int max_variables, int max_rows_per_level,
                                      int max_levels);

/// Copies `stack` into the workspace's flat, scaled, tiered layout (the comment on Impl). Returns
/// kNotRepresentable for a row whose scaled bound leaves double's range; assumes the rest of
/// validate() passed.
[[nodiscard]] BadInput load_stack(HqpWorkspace::Impl& w, const Stack& stack);

/// 2^k, exactly and without a library call, for k in [-1022, 1023] (the normal range).
[[nodiscard]] inline double power_of_two(int k) {
  return std::bit_cast<double>(static_cast<std::uint64_t>(k + 1023) << 52);
}

/// x * 2^e, exact unless the result leaves the normal range; e may be any int (one factor of the
/// normal range, or two for the exponents of products of extreme rows).
[[nodiscard]] inline double times_power_of_two(double x, int e) {
  if (e == 0) return x;
  if (e >= -1022 && e <= 1023) return x * power_of_two(e);
  if (e < -2044) return x * 0.0;
  if (e > 2046) return x * kInf;
  const int half = e / 2;
  return x * power_of_two(half) * power_of_two(e - half);
}

/// e with |x| in [2^e, 2^(e+1)) for finite x != 0; 0 for x == 0.
[[nodiscard]] inline int binary_exponent(double x) {
  if (x == 0.0) return 0;
  // The exponent field of a normal number; ilogb only for subnormals.
  const int biased = static_cast<int>((std::bit_cast<std::uint64_t>(x) >> 52) & 0x7ff);
  return biased != 0 ? biased - 1023 : std::ilogb(x);
}

/// Rows whose binary exponent is within this of 0 (2-norms in [2^-20, 2^21), about 1e-6 to 2e6)
/// are solved unscaled.
inline constexpr int kUnscaledExponent = 20;

/// The exponent a row of binary exponent e is scaled by: 0 for rows of ordinary size, else the
/// multiple of 10 nearest e (the scaled 2-norm is then in [2^-5, 2^5)).
[[nodiscard]] inline int scale_exponent(int e) {
  if (e >= -kUnscaledExponent && e <= kUnscaledExponent) return 0;
  return e >= 0 ? (e + 5) / 10 * 10 : -((-e + 4) / 10 * 10);
}

/// The binary exponent e of a row's 2-norm (|a| in [2^e, 2^(e+1)); 0 for a zero row): the n
/// coefficients a[0], a[stride], ..., and norm2, their sum of squares as computed (which may have
/// overflowed or underflowed: then it is computed again, scaled).
[[nodiscard]] int row_exponent(const double* a, Eigen::Index stride, int n, double norm2);

/// Whether lower <= a x <= upper still constrains representable x after the row is scaled by
/// 2^-e: false if the lower bound overflows to +inf or the upper one to -inf.
[[nodiscard]] bool bounds_representable(double lower, double upper, int e);

}  // namespace apple::hqp
