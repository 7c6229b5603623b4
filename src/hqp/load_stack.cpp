// Loading a stack into the solver's workspace: rows flattened, scaled by exact powers of two, and
// levels of widely different row scales split into tiers (solver_internal.hpp).

#include <algorithm>
#include <climits>
#include <cmath>
#include <limits>
#include <span>

#include "solver_internal.hpp"

namespace apple::hqp {
namespace {

using Impl = HqpWorkspace::Impl;

/// Splits the rows of one level (their exponents in w.level_exponent[0, m)) into tiers: a tier ends
/// where the next smaller exponent is kTierGap or more below the last one taken. Writes each
/// tier's largest exponent to w.tier_top, descending, and returns the number of tiers (1 for an
/// empty level). Tier t holds the rows with tier_top[t + 1] < exponent <= tier_top[t].
int split_into_tiers(Impl& w, int m) {
  const auto exponents = std::span<const int>(w.level_exponent).first(static_cast<std::size_t>(m));
  if (m == 0) {
    w.tier_top[0] = 0;
    return 1;
  }
  const auto [low, high] = std::minmax_element(exponents.begin(), exponents.end());
  w.tier_top[0] = *high;
  if (*high - *low < kTierGap) return 1;  // the usual case: one tier
  int tiers = 1;
  int last = *high;
  for (;;) {
    int next = INT_MIN;
    for (const int e : exponents) {
      if (e < last) next = std::max(next, e);
    }
    if (next == INT_MIN) return tiers;
    if (last - next >= kTierGap) w.tier_top[static_cast<std::size_t>(tiers++)] = next;
    last = next;
  }
}

/// Coefficients of general row i of `level` into flat row r, zero-padded, and their 2-norm into
/// row_norm (finish_row recomputes it once scaled). Returns the row's binary exponent.
int copy_coefficients(Impl& w, const Level& level, int i, int r) {
  double* a = w.coeff.data() + static_cast<Eigen::Index>(r) * w.stride;
  double norm2 = 0.0;
  for (int j = 0; j < w.n; ++j) {
    a[j] = level.A(i, j);
    norm2 += a[j] * a[j];
  }
  std::fill(a + w.n, a + w.stride, 0.0);
  w.row_norm[static_cast<std::size_t>(r)] = std::sqrt(norm2);
  return row_exponent(a, 1, w.n, norm2);
}

/// Flat row r, whose coefficients copy_coefficients wrote, becomes row i of `level` scaled by
/// 2^-s, s = scale_exponent(e) (a bound row, if i is one, unscaled), with weight 2^(s - tier_scale).
void finish_row(Impl& w, const Level& level, int i, int r, int e, int tier_scale) {
  const auto row = static_cast<std::size_t>(r);
  const int s = scale_exponent(e);
  w.exponent[row] = s;
  w.weight[row] = times_power_of_two(1.0, s - tier_scale);
  if (i >= level.general_rows()) {
    const int b = i - level.general_rows();
    w.variable[row] = level.bound_variable[b];
    w.lo[row] = level.bound_lb[b];
    w.hi[row] = level.bound_ub[b];
    w.row_norm[row] = 1.0;
    return;
  }
  w.variable[row] = -1;
  w.lo[row] = times_power_of_two(level.lb[i], -s);
  w.hi[row] = times_power_of_two(level.ub[i], -s);
  if (s == 0) return;
  double* a = w.coeff.data() + static_cast<Eigen::Index>(r) * w.stride;
  double norm2 = 0.0;
  for (int j = 0; j < w.n; ++j) {
    a[j] = times_power_of_two(a[j], -s);
    norm2 += a[j] * a[j];
  }
  w.row_norm[row] = std::sqrt(norm2);
}

}  // namespace

int row_exponent(const double* a, Eigen::Index stride, int n, double norm2) {
  // The usual case: the sum of squares neither overflowed nor underflowed.
  if (norm2 >= std::numeric_limits<double>::min() && norm2 <= std::numeric_limits<double>::max()) {
    return binary_exponent(norm2) >> 1;  // floor(log2 |a|) = floor(floor(log2 |a|^2) / 2)
  }
  double largest = 0.0;
  for (int j = 0; j < n; ++j) largest = std::max(largest, std::abs(a[j * stride]));
  if (largest == 0.0) return 0;
  const int e = binary_exponent(largest);
  double scaled2 = 0.0;
  for (int j = 0; j < n; ++j) {
    const double v = times_power_of_two(a[j * stride], -e);
    scaled2 += v * v;
  }
  return e + (binary_exponent(scaled2) >> 1);
}

bool bounds_representable(double lower, double upper, int e) {
  return times_power_of_two(lower, -e) != kInf && times_power_of_two(upper, -e) != -kInf;
}

BadInput load_stack(Impl& w, const Stack& stack) {
  w.n = stack.n;
  w.stack_levels = static_cast<int>(stack.levels.size());
  HqpResult& result = w.result;
  result.row_offset.resize(static_cast<std::size_t>(w.stack_levels) + 1);
  int r = 0;
  int p = 0;
  for (int level_index = 0; level_index < w.stack_levels; ++level_index) {
    const Level& level = stack.levels[static_cast<std::size_t>(level_index)];
    const int first_source = r;
    result.row_offset[static_cast<std::size_t>(level_index)] = first_source;
    const int m = level.rows();
    // One pass for the usual case: one tier, whose largest row needs no scaling (tier_scale 0).
    int low = 0;
    int high = 0;
    for (int i = 0; i < m; ++i) {
      int e = 0;
      if (i < level.general_rows()) {
        e = copy_coefficients(w, level, i, r + i);
        if (!bounds_representable(level.lb[i], level.ub[i], scale_exponent(e))) {
          return {.level = level_index, .row = i, .reason = BadInputReason::kNotRepresentable};
        }
      }
      w.level_exponent[static_cast<std::size_t>(i)] = e;
      low = i == 0 ? e : std::min(low, e);
      high = i == 0 ? e : std::max(high, e);
      finish_row(w, level, i, r + i, e, 0);
      w.source_row[static_cast<std::size_t>(r + i)] = first_source + i;
    }
    if (high - low < kTierGap && scale_exponent(high) == 0) {
      w.row_offset[static_cast<std::size_t>(p)] = r;
      w.level_of[static_cast<std::size_t>(p)] = level_index;
      w.tier_scale[static_cast<std::size_t>(p)] = 0;
      r += m;
      ++p;
      continue;
    }
    // Otherwise the rows are laid out again, tier by tier, with their weights in their tier.
    const int tiers = split_into_tiers(w, m);
    for (int t = 0; t < tiers; ++t, ++p) {
      w.row_offset[static_cast<std::size_t>(p)] = r;
      w.level_of[static_cast<std::size_t>(p)] = level_index;
      const int top = w.tier_top[static_cast<std::size_t>(t)];
      const int below = t + 1 < tiers ? w.tier_top[static_cast<std::size_t>(t) + 1] : INT_MIN;
      w.tier_scale[static_cast<std::size_t>(p)] = scale_exponent(top) == 0 ? 0 : top;
      for (int i = 0; i < m; ++i) {
        const int e = w.level_exponent[static_cast<std::size_t>(i)];
        if (e > top || e <= below) continue;
        if (i < level.general_rows()) (void)copy_coefficients(w, level, i, r);
        finish_row(w, level, i, r, e, w.tier_scale[static_cast<std::size_t>(p)]);
        w.source_row[static_cast<std::size_t>(r)] = first_source + i;
        ++r;
      }
    }
  }
  w.levels = p;
  w.row_offset[static_cast<std::size_t>(p)] = r;
  w.level_of[static_cast<std::size_t>(p)] = w.stack_levels;
  result.row_offset[static_cast<std::size_t>(w.stack_levels)] = r;
  w.total_rows = r;
  std::fill(w.role.begin(), w.role.begin() + r, Role::kInactive);
  std::fill(w.enter_level.begin(), w.enter_level.begin() + r, -1);
  w.x_ref.setZero();
  if (stack.x_ref.size() != 0) w.x_ref.head(w.n) = stack.x_ref;
  return {};
}

}  // namespace apple::hqp
