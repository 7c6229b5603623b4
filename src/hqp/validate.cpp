// hqp::validate: the solver's input contract, checked before anything is loaded.

#include <cmath>

#include "solver_internal.hpp"

namespace apple::hqp {
namespace {

bool check_bounds(double lower, double upper, BadInputReason& reason) {
  if (std::isnan(lower) || std::isnan(upper)) {
    reason = BadInputReason::kNanBound;
  } else if (lower > upper || lower == kInf || upper == -kInf) {
    reason = BadInputReason::kLowerAboveUpper;
  } else {
    return true;
  }
  return false;
}

/// `a` is a row expression (no copy: this runs inside solve, which must not allocate).
template <typename Row>
bool check_row(const Row& a, double lower, double upper, BadInputReason& reason) {
  if (!a.allFinite()) {
    reason = BadInputReason::kNonFiniteCoefficient;
    return false;
  }
  return check_bounds(lower, upper, reason);
}

}  // namespace

BadInput validate_shape(const Stack& stack, int max_variables, int max_rows_per_level, int max_levels) {
  const int levels = static_cast<int>(stack.levels.size());
  if (stack.n < 0 || (stack.x_ref.size() != 0 && stack.x_ref.size() != stack.n)) {
    return {.level = -1, .row = -1, .reason = BadInputReason::kSizeMismatch};
  }
  if (!stack.x_ref.allFinite()) return {.level = -1, .row = -1, .reason = BadInputReason::kNonFiniteCoefficient};
  if ((max_variables >= 0 && stack.n > max_variables) || (max_levels >= 0 && levels > max_levels)) {
    return {.level = -1, .row = -1, .reason = BadInputReason::kExceedsWorkspace};
  }
  for (int p = 0; p < levels; ++p) {
    const Level& level = stack.levels[static_cast<std::size_t>(p)];
    const Eigen::Index m = level.A.rows();
    if ((m > 0 && level.A.cols() != stack.n) || level.lb.size() != m || level.ub.size() != m ||
        level.bound_lb.size() != level.bound_variable.size() ||
        level.bound_ub.size() != level.bound_variable.size()) {
      return {.level = p, .row = -1, .reason = BadInputReason::kSizeMismatch};
    }
    if (max_rows_per_level >= 0 && level.rows() > max_rows_per_level) {
      return {.level = p, .row = -1, .reason = BadInputReason::kExceedsWorkspace};
    }
    BadInputReason reason = BadInputReason::kNone;
    // One vectorised finiteness test of the whole matrix (a - a is 0 for finite a, NaN for the
    // rest); rows are tested only to find the bad one.
    const bool finite = (level.A - level.A).sum() == 0.0;
    for (int i = 0; i < level.general_rows(); ++i) {
      const bool row_ok = finite ? check_bounds(level.lb[i], level.ub[i], reason)
                                 : check_row(level.A.row(i), level.lb[i], level.ub[i], reason);
      if (!row_ok) return {.level = p, .row = i, .reason = reason};
    }
    for (int i = 0; i < level.bound_rows(); ++i) {
      const int row = level.general_rows() + i;
      const int j = level.bound_variable[i];
      if (j < 0 || j >= stack.n) return {.level = p, .row = row, .reason = BadInputReason::kVariableOutOfRange};
      if (!check_bounds(level.bound_lb[i], level.bound_ub[i], reason)) {
        return {.level = p, .row = row, .reason = reason};
      }
    }
  }
  return {};
}

BadInput validate(const Stack& stack, int max_variables, int max_rows_per_level, int max_levels) {
  if (const BadInput bad = validate_shape(stack, max_variables, max_rows_per_level, max_levels);
      bad.reason != BadInputReason::kNone) {
    return bad;
  }
  for (int p = 0; p < static_cast<int>(stack.levels.size()); ++p) {
    const Level& level = stack.levels[static_cast<std::size_t>(p)];
    for (int i = 0; i < level.general_rows(); ++i) {
      const double* a = level.A.data() + i;
      const int e = row_exponent(a, level.A.rows(), stack.n, level.A.row(i).squaredNorm());
      if (!bounds_representable(level.lb[i], level.ub[i], scale_exponent(e))) {
        return {.level = p, .row = i, .reason = BadInputReason::kNotRepresentable};
      }
    }
  }
  return {};
}

const char* to_string(HqpStatus status) {
  switch (status) {
    case HqpStatus::kSolved: return "solved";
    case HqpStatus::kMaxIterations: return "max_iterations";
    case HqpStatus::kBadInput: return "bad_input";
  }
  return "unknown";
}

const char* to_string(BadInputReason reason) {
  switch (reason) {
    case BadInputReason::kNone: return "none";
    case BadInputReason::kSizeMismatch: return "size_mismatch";
    case BadInputReason::kNonFiniteCoefficient: return "non_finite_coefficient";
    case BadInputReason::kNanBound: return "nan_bound";
    case BadInputReason::kLowerAboveUpper: return "lower_above_upper";
    case BadInputReason::kVariableOutOfRange: return "variable_out_of_range";
    case BadInputReason::kExceedsWorkspace: return "exceeds_workspace";
    case BadInputReason::kNotRepresentable: return "not_representable";
  }
  return "unknown";
}

const char* to_string(RowState state) {
  switch (state) {
    case RowState::kInactive: return "inactive";
    case RowState::kAtLower: return "at_lower";
    case RowState::kAtUpper: return "at_upper";
    case RowState::kFixed: return "fixed";
  }
  return "unknown";
}

}  // namespace apple::hqp
