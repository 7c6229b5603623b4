#include "apple/hqp/solver.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "solver_internal.hpp"

namespace apple::hqp {
namespace {

using Impl = HqpWorkspace::Impl;

// A row whose component in the nullspace is below this fraction of its norm is dependent on W.
constexpr double kDependentFraction = 1e-8;
// Pivots of a least-squares matrix below this fraction of the largest one are rank deficiency.
constexpr double kRankFraction = 1e-9;

bool is_equality(const Impl& w, int r) { return w.lo[r] == w.hi[r]; }

double bound_of(const Impl& w, int r) { return w.side[r] == kUpper ? w.hi[r] : w.lo[r]; }

/// a_r . v for a vector v of size n.
inline __attribute__((always_inline)) double row_dot(const Impl& w, int r, const double* v) {
  const int j = w.variable[r];
  if (j >= 0) return v[j];
  const double* a = w.coeff.data() + static_cast<Eigen::Index>(r) * w.max_n;
  double s = 0.0;
  for (int i = 0; i < w.n; ++i) s += a[i] * v[i];
  return s;
}

double* q_col(Impl& w, int c) { return w.Q.data() + static_cast<Eigen::Index>(c) * w.max_n; }
double& r_at(Impl& w, int i, int j) { return w.R.data()[static_cast<Eigen::Index>(j) * w.max_n + i]; }

/// a_r . Q(:, c)
inline __attribute__((always_inline)) double row_dot_q(Impl& w, int r, int c) { return row_dot(w, r, q_col(w, c)); }

void givens(double a, double b, double& c, double& s, double& r) {
  r = std::sqrt(a * a + b * b);
  if (r == 0.0) {
    c = 1.0;
    s = 0.0;
    return;
  }
  c = a / r;
  s = b / r;
}

/// Q(:, i), Q(:, j) <- c Q(:, i) + s Q(:, j), -s Q(:, i) + c Q(:, j)
void rotate_q(Impl& w, int i, int j, double c, double s) {
  double* qi = q_col(w, i);
  double* qj = q_col(w, j);
  for (int t = 0; t < w.n; ++t) {
    const double a = qi[t];
    const double b = qj[t];
    qi[t] = c * a + s * b;
    qj[t] = -s * a + c * b;
  }
}

/// Adds flat row r to W with `new_role` if it is independent of W; returns whether it was added.
bool add_to_working_set(Impl& w, int r, Role new_role) {
  if (w.k == w.n) return false;
  // The nullspace part first: most dependent rows (posture rows once the arm is fully used) are
  // rejected without the rest.
  double* u = w.u.data();
  double null_norm2 = 0.0;
  for (int c = w.k; c < w.n; ++c) {
    u[c] = row_dot_q(w, r, c);
    null_norm2 += u[c] * u[c];
  }
  const double limit = kDependentFraction * w.row_norm[r];
  if (null_norm2 <= limit * limit) return false;
  for (int c = 0; c < w.k; ++c) u[c] = row_dot_q(w, r, c);
  for (int i = w.n - 1; i > w.k; --i) {
    if (u[i] == 0.0) continue;
    double c = 1.0;
    double s = 0.0;
    double rr = 0.0;
    givens(u[i - 1], u[i], c, s, rr);
    u[i - 1] = rr;
    u[i] = 0.0;
    rotate_q(w, i - 1, i, c, s);
  }
  for (int i = 0; i <= w.k; ++i) r_at(w, i, w.k) = u[i];
  w.w_row[static_cast<std::size_t>(w.k)] = r;
  ++w.k;
  w.role[r] = new_role;
  return true;
}

/// Removes column j of W (its row becomes inactive), restoring R's triangle by Givens rotations.
void remove_from_working_set(Impl& w, int j) {
  w.role[w.w_row[static_cast<std::size_t>(j)]] = Role::inactive;
  for (int c = j; c + 1 < w.k; ++c) {
    for (int i = 0; i <= c + 1; ++i) r_at(w, i, c) = r_at(w, i, c + 1);
    w.w_row[static_cast<std::size_t>(c)] = w.w_row[static_cast<std::size_t>(c + 1)];
  }
  for (int i = j; i + 1 < w.k; ++i) {
    double c = 1.0;
    double s = 0.0;
    double rr = 0.0;
    givens(r_at(w, i, i), r_at(w, i + 1, i), c, s, rr);
    r_at(w, i, i) = rr;
    r_at(w, i + 1, i) = 0.0;
    for (int cc = i + 1; cc + 1 < w.k; ++cc) {
      const double a = r_at(w, i, cc);
      const double b = r_at(w, i + 1, cc);
      r_at(w, i, cc) = c * a + s * b;
      r_at(w, i + 1, cc) = -s * a + c * b;
    }
    rotate_q(w, i, i + 1, c, s);
  }
  --w.k;
}

/// Basic least-squares solution of min |M z - rhs| by Householder QR with column pivoting.
/// M (m x c, leading dimension ld) and rhs are overwritten. Pivots below kRankFraction of the
/// first one, or below `floor` (the size of a numerically zero column), end the factorization.
void pivoted_least_squares(double* M, int ld, int m, int c, double* rhs, double* z, int* perm,
                           double* zp, double floor) {
  for (int j = 0; j < c; ++j) perm[j] = j;
  const int steps = std::min(m, c);
  double first = 0.0;
  int rank = 0;
  for (int j = 0; j < steps; ++j) {
    int best = j;
    double best_norm2 = -1.0;
    for (int q = j; q < c; ++q) {
      const double* col = M + static_cast<std::ptrdiff_t>(q) * ld;
      double s = 0.0;
      for (int i = j; i < m; ++i) s += col[i] * col[i];
      if (s > best_norm2) {
        best_norm2 = s;
        best = q;
      }
    }
    if (j == 0) first = best_norm2;
    if (best_norm2 <= kRankFraction * kRankFraction * first || best_norm2 <= floor * floor) break;
    if (best != j) {
      double* a = M + static_cast<std::ptrdiff_t>(j) * ld;
      double* b = M + static_cast<std::ptrdiff_t>(best) * ld;
      for (int i = 0; i < m; ++i) std::swap(a[i], b[i]);
      std::swap(perm[j], perm[best]);
    }
    double* v = M + static_cast<std::ptrdiff_t>(j) * ld;
    double tail2 = 0.0;
    for (int i = j + 1; i < m; ++i) tail2 += v[i] * v[i];
    if (tail2 > 0.0) {
      const double alpha = v[j];
      const double norm = std::sqrt(alpha * alpha + tail2);
      const double beta = alpha <= 0.0 ? norm : -norm;
      const double v0 = alpha - beta;
      const double tau = (beta - alpha) / beta;
      for (int i = j + 1; i < m; ++i) v[i] /= v0;
      auto reflect = [&](double* col) {
        double s = col[j];
        for (int i = j + 1; i < m; ++i) s += v[i] * col[i];
        s *= tau;
        col[j] -= s;
        for (int i = j + 1; i < m; ++i) col[i] -= s * v[i];
      };
      for (int q = j + 1; q < c; ++q) reflect(M + static_cast<std::ptrdiff_t>(q) * ld);
      reflect(rhs);
      v[j] = beta;
    }
    rank = j + 1;
  }
  for (int i = rank - 1; i >= 0; --i) {
    double s = rhs[i];
    for (int q = i + 1; q < rank; ++q) s -= M[static_cast<std::ptrdiff_t>(q) * ld + i] * zp[q];
    zp[i] = s / M[static_cast<std::ptrdiff_t>(i) * ld + i];
  }
  for (int i = 0; i < c; ++i) z[perm[i]] = i < rank ? zp[i] : 0.0;
}

/// Collects the objective rows of level p into s_row; returns their count.
int collect_objective(Impl& w, int p) {
  int count = 0;
  for (int r = w.row_offset[p]; r < w.row_offset[p + 1]; ++r) {
    if (w.role[r] == Role::objective) w.s_row[static_cast<std::size_t>(count++)] = r;
  }
  return count;
}

/// The step d from x to the least-squares minimiser of the objective rows (or, for the
/// regularisation level, of |x - x_ref|) within the nullspace of W.
void compute_step(Impl& w, int p, bool regularisation) {
  double* d = w.d.data();
  std::fill(d, d + w.n, 0.0);
  const int nz = w.n - w.k;
  if (nz == 0) return;
  double* z = w.z.data();
  if (regularisation) {
    for (int i = 0; i < w.n; ++i) w.work[i] = w.x_ref[i] - w.x[i];
    for (int c = 0; c < nz; ++c) {
      const double* q = q_col(w, w.k + c);
      double s = 0.0;
      for (int i = 0; i < w.n; ++i) s += q[i] * w.work[i];
      z[c] = s;
    }
  } else {
    const int ns = collect_objective(w, p);
    if (ns == 0) return;
    const int ld = w.max_rows;
    double* M = w.M.data();
    double scale = 0.0;
    for (int s = 0; s < ns; ++s) {
      const int r = w.s_row[static_cast<std::size_t>(s)];
      scale = std::max(scale, w.row_norm[r]);
      for (int c = 0; c < nz; ++c) M[static_cast<std::ptrdiff_t>(c) * ld + s] = row_dot_q(w, r, w.k + c);
      w.rho[s] = (is_equality(w, r) ? w.lo[r] : bound_of(w, r)) - row_dot(w, r, w.x.data());
    }
    // A column of M below kDependentFraction of the rows' size is the nullspace of rows that
    // depend on W: numerically zero.
    pivoted_least_squares(M, ld, ns, nz, w.rho.data(), z, w.perm.data(), w.work.data(),
                          kDependentFraction * scale);
  }
  for (int c = 0; c < nz; ++c) {
    const double* q = q_col(w, w.k + c);
    for (int i = 0; i < w.n; ++i) d[i] += z[c] * q[i];
  }
}

struct Block {
  double alpha = 1.0;
  int row = -1;
  std::uint8_t side = kLower;
};

/// Largest alpha <= 1 such that x + alpha d keeps every inactive row of levels [0, end_row)
/// inside its bounds, and the row that blocks first.
/// A row blocks only if the full step would take it more than `tolerance` past its bound, so
/// numerically zero steps do not pivot.
Block ratio_test(const Impl& w, int end_row, double tolerance) {
  Block block;
  double d_norm = 0.0;
  for (int i = 0; i < w.n; ++i) d_norm = std::max(d_norm, std::abs(w.d[i]));
  if (d_norm == 0.0) return block;
  for (int r = 0; r < end_row; ++r) {
    if (w.role[r] != Role::inactive) continue;
    const double s = row_dot(w, r, w.d.data());
    const double negligible = kDependentFraction * w.row_norm[r] * d_norm + 1e-300;
    double alpha = 1.0;
    std::uint8_t side = kLower;
    if (s > negligible && w.hi[r] < kInf) {
      const double v = row_dot(w, r, w.x.data());
      if (v + s <= w.hi[r] + tolerance) continue;
      alpha = (w.hi[r] - v) / s;
      side = kUpper;
    } else if (s < -negligible && w.lo[r] > -kInf) {
      const double v = row_dot(w, r, w.x.data());
      if (v + s >= w.lo[r] - tolerance) continue;
      alpha = (w.lo[r] - v) / s;
    } else {
      continue;
    }
    alpha = std::max(alpha, 0.0);
    if (alpha < block.alpha) block = {.alpha = alpha, .row = r, .side = side};
  }
  return block;
}

/// Drops (or moves to its other bound) the objective inequality whose residual has the wrong
/// sign the most. Returns whether the objective changed.
bool fix_objective_signs(Impl& w, int p, double tolerance) {
  int worst = -1;
  double worst_amount = tolerance;
  for (int r = w.row_offset[p]; r < w.row_offset[p + 1]; ++r) {
    if (w.role[r] != Role::objective || is_equality(w, r)) continue;
    const double v = row_dot(w, r, w.x.data());
    const double amount = w.side[r] == kUpper ? w.hi[r] - v : v - w.lo[r];
    if (amount > worst_amount) {
      worst_amount = amount;
      worst = r;
    }
  }
  if (worst < 0) return false;
  const double v = row_dot(w, worst, w.x.data());
  if (w.side[worst] == kUpper && v < w.lo[worst] - tolerance) {
    w.side[worst] = kLower;
  } else if (w.side[worst] == kLower && v > w.hi[worst] + tolerance) {
    w.side[worst] = kUpper;
  } else {
    w.role[worst] = Role::inactive;
  }
  return true;
}

/// Releases the active constraint of W whose multiplier for the current objective has the wrong
/// sign the most. Returns whether one was released.
bool release_constraint(Impl& w, int p, bool regularisation, double tolerance) {
  bool any = false;
  for (int j = 0; j < w.k; ++j) any = any || w.role[w.w_row[static_cast<std::size_t>(j)]] == Role::active;
  if (!any) return false;
  double* g = w.g.data();
  if (regularisation) {
    for (int i = 0; i < w.n; ++i) g[i] = w.x[i] - w.x_ref[i];
  } else {
    std::fill(g, g + w.n, 0.0);
    const int ns = collect_objective(w, p);
    for (int s = 0; s < ns; ++s) {
      const int r = w.s_row[static_cast<std::size_t>(s)];
      const double residual = row_dot(w, r, w.x.data()) - (is_equality(w, r) ? w.lo[r] : bound_of(w, r));
      const int j = w.variable[r];
      if (j >= 0) {
        g[j] += residual;
      } else {
        const double* a = w.coeff.data() + static_cast<Eigen::Index>(r) * w.max_n;
        for (int i = 0; i < w.n; ++i) g[i] += residual * a[i];
      }
    }
  }
  double g_norm = 0.0;
  for (int i = 0; i < w.n; ++i) g_norm = std::max(g_norm, std::abs(g[i]));
  // g = W^T lambda = Q1 R lambda  =>  R lambda = Q1^T g
  double* lambda = w.lambda.data();
  for (int c = 0; c < w.k; ++c) {
    const double* q = q_col(w, c);
    double s = 0.0;
    for (int i = 0; i < w.n; ++i) s += q[i] * g[i];
    lambda[c] = s;
  }
  for (int i = w.k - 1; i >= 0; --i) {
    double s = lambda[i];
    for (int c = i + 1; c < w.k; ++c) s -= r_at(w, i, c) * lambda[c];
    lambda[i] = s / r_at(w, i, i);
  }
  int worst = -1;
  double worst_amount = 10.0 * tolerance * (1.0 + g_norm);
  for (int j = 0; j < w.k; ++j) {
    const int r = w.w_row[static_cast<std::size_t>(j)];
    if (w.role[r] != Role::active) continue;
    // min f s.t. a x <= ub needs grad f = -mu a with mu >= 0, so lambda <= 0 at an upper bound.
    const double amount = w.side[r] == kUpper ? lambda[j] : -lambda[j];
    if (amount > worst_amount) {
      worst_amount = amount;
      worst = j;
    }
  }
  if (worst < 0) return false;
  remove_from_working_set(w, worst);
  return true;
}

/// Rebuilds W from scratch, frozen rows first, so that a frozen row is only ever implied by other
/// frozen rows (never by an active inequality that a lower level may release).
void rebuild_working_set(Impl& w) {
  int releasable = 0;
  for (int j = 0; j < w.k; ++j) {
    const int r = w.w_row[static_cast<std::size_t>(j)];
    if (w.role[r] == Role::active) w.releasable[static_cast<std::size_t>(releasable++)] = r;
  }
  w.Q.topLeftCorner(w.n, w.n).setIdentity();
  w.k = 0;
  for (int r = 0; r < w.total_rows; ++r) {
    if (w.role[r] == Role::frozen || w.role[r] == Role::implied) {
      if (!add_to_working_set(w, r, Role::frozen)) w.role[r] = Role::implied;
    }
  }
  for (int i = 0; i < releasable; ++i) {
    const int r = w.releasable[static_cast<std::size_t>(i)];
    if (!add_to_working_set(w, r, Role::active)) w.role[r] = Role::inactive;
  }
}

/// After level p: its violated rows and equalities are frozen at their values (eq. 4); its rows
/// met exactly at a bound become active inequalities for the levels below.
void freeze_level(Impl& w, int p, double tolerance) {
  bool has_active = false;
  for (int j = 0; j < w.k; ++j) has_active = has_active || w.role[w.w_row[static_cast<std::size_t>(j)]] == Role::active;
  bool need_rebuild = false;
  for (int r = w.row_offset[p]; r < w.row_offset[p + 1]; ++r) {
    if (w.role[r] != Role::objective) {
      w.warm_side[static_cast<std::size_t>(r)] = 0;
      continue;
    }
    w.warm_side[static_cast<std::size_t>(r)] = 0;
    const double v = row_dot(w, r, w.x.data());
    if (is_equality(w, r) || std::abs(v - bound_of(w, r)) > tolerance) {
      // A violated row: the next solve starts it in the objective (rows met at a bound are found
      // by the ratio test or seeded into W instead).
      if (!is_equality(w, r)) w.warm_side[static_cast<std::size_t>(r)] = static_cast<std::uint8_t>(1 + w.side[r]);
      if (!add_to_working_set(w, r, Role::frozen)) {
        if (has_active) {
          w.role[r] = Role::frozen;
          need_rebuild = true;
        } else {
          w.role[r] = Role::implied;
        }
      }
    }
  }
  if (need_rebuild) rebuild_working_set(w);
  for (int r = w.row_offset[p]; r < w.row_offset[p + 1]; ++r) {
    if (w.role[r] == Role::objective && !add_to_working_set(w, r, Role::active)) w.role[r] = Role::inactive;
  }
}

/// Puts level p's violated rows, and (warm) the rows of its last active set, into the objective.
void start_level(Impl& w, int p, bool warm, double tolerance) {
  for (int r = w.row_offset[p]; r < w.row_offset[p + 1]; ++r) {
    const double v = row_dot(w, r, w.x.data());
    if (is_equality(w, r) || v > w.hi[r] + tolerance) {
      w.role[r] = Role::objective;
      w.side[r] = kUpper;
    } else if (v < w.lo[r] - tolerance) {
      w.role[r] = Role::objective;
      w.side[r] = kLower;
    } else if (warm && w.warm_side[static_cast<std::size_t>(r)] != 0) {
      // Any row may be in the objective (its residual is free); the bound must exist, as the
      // stack may have changed since.
      w.role[r] = Role::objective;
      w.side[r] = static_cast<std::uint8_t>(w.warm_side[static_cast<std::size_t>(r)] - 1);
      if (!std::isfinite(bound_of(w, r))) w.role[r] = Role::inactive;
    } else {
      w.role[r] = Role::inactive;
    }
  }
}

/// Warm start: the rows of higher levels that entered W at level p in the last solve re-enter it
/// now, if they are at that bound (the solve starts from the last solution, so they are when the
/// stack has not changed much). A wrong guess is released by its multiplier like any other.
void seed_working_set(Impl& w, int p, double tolerance) {
  for (int r = 0; r < w.row_offset[p]; ++r) {
    if (w.warm_active_level[static_cast<std::size_t>(r)] != p || w.role[r] != Role::inactive) continue;
    const double v = row_dot(w, r, w.x.data());
    if (std::abs(v - w.hi[r]) <= tolerance) {
      w.side[r] = kUpper;
    } else if (std::abs(v - w.lo[r]) <= tolerance) {
      w.side[r] = kLower;
    } else {
      continue;
    }
    (void)add_to_working_set(w, r, Role::active);
  }
}

/// Copies the stack into the flat row layout. Assumes validate() passed.
void load(Impl& w, const Stack& stack) {
  w.n = stack.n;
  w.levels = static_cast<int>(stack.levels.size());
  int r = 0;
  for (int p = 0; p < w.levels; ++p) {
    const Level& level = stack.levels[static_cast<std::size_t>(p)];
    w.row_offset[static_cast<std::size_t>(p)] = r;
    for (int i = 0; i < level.general_rows(); ++i, ++r) {
      double* a = w.coeff.data() + static_cast<Eigen::Index>(r) * w.max_n;
      double norm2 = 0.0;
      for (int j = 0; j < w.n; ++j) {
        a[j] = level.A(i, j);
        norm2 += a[j] * a[j];
      }
      w.variable[static_cast<std::size_t>(r)] = -1;
      w.lo[static_cast<std::size_t>(r)] = level.lb[i];
      w.hi[static_cast<std::size_t>(r)] = level.ub[i];
      w.row_norm[static_cast<std::size_t>(r)] = std::sqrt(norm2);
    }
    for (int i = 0; i < level.bound_rows(); ++i, ++r) {
      w.variable[static_cast<std::size_t>(r)] = level.bound_variable[i];
      w.lo[static_cast<std::size_t>(r)] = level.bound_lb[i];
      w.hi[static_cast<std::size_t>(r)] = level.bound_ub[i];
      w.row_norm[static_cast<std::size_t>(r)] = 1.0;
    }
  }
  w.row_offset[static_cast<std::size_t>(w.levels)] = r;
  w.total_rows = r;
  std::fill(w.role.begin(), w.role.begin() + r, Role::inactive);
  std::fill(w.enter_level.begin(), w.enter_level.begin() + r, -1);
  for (int i = 0; i < w.n; ++i) w.x_ref[i] = stack.x_ref.size() == 0 ? 0.0 : stack.x_ref[i];
}

bool warm_shape_matches(const Impl& w) {
  if (!w.warm_valid || w.warm_n != w.n) return false;
  for (int p = 0; p <= w.levels; ++p) {
    if (w.warm_offset[static_cast<std::size_t>(p)] != w.row_offset[static_cast<std::size_t>(p)]) return false;
  }
  return w.warm_offset[static_cast<std::size_t>(w.levels) + 1] == -1;
}

void write_result(Impl& w, double tolerance) {
  HqpResult& result = w.result;
  result.x.resize(static_cast<std::size_t>(w.n));
  for (int i = 0; i < w.n; ++i) result.x[static_cast<std::size_t>(i)] = w.x[i];
  result.violation.resize(static_cast<std::size_t>(w.levels));
  result.row_state.resize(static_cast<std::size_t>(w.total_rows));
  result.row_offset.resize(static_cast<std::size_t>(w.levels) + 1);
  for (int p = 0; p <= w.levels; ++p) result.row_offset[static_cast<std::size_t>(p)] = w.row_offset[static_cast<std::size_t>(p)];
  for (int p = 0; p < w.levels; ++p) {
    double sum = 0.0;
    for (int r = w.row_offset[p]; r < w.row_offset[p + 1]; ++r) {
      const double v = row_dot(w, r, w.x.data());
      const double violation = v > w.hi[r] ? v - w.hi[r] : (v < w.lo[r] ? w.lo[r] - v : 0.0);
      sum += violation * violation;
      // Active means "holds with equality": frozen rows, and rows at a bound within tolerance.
      RowState state = RowState::inactive;
      if (w.role[r] == Role::frozen || w.role[r] == Role::implied || is_equality(w, r)) {
        state = RowState::fixed;
      } else if (std::abs(v - w.hi[r]) <= tolerance) {
        state = RowState::at_upper;
      } else if (std::abs(v - w.lo[r]) <= tolerance) {
        state = RowState::at_lower;
      }
      result.row_state[static_cast<std::size_t>(r)] = state;
    }
    result.violation[static_cast<std::size_t>(p)] = std::sqrt(sum);
  }
}

/// `a` is a row expression (no copy: this runs inside solve, which must not allocate).
template <typename Row>
bool check_row(const Row& a, double lower, double upper, BadInputReason& reason) {
  if (!a.allFinite()) {
    reason = BadInputReason::non_finite_coefficient;
  } else if (std::isnan(lower) || std::isnan(upper)) {
    reason = BadInputReason::nan_bound;
  } else if (lower > upper || lower == kInf || upper == -kInf) {
    reason = BadInputReason::lower_above_upper;
  } else {
    return true;
  }
  return false;
}

}  // namespace

void Level::add_row(const Eigen::Ref<const Eigen::RowVectorXd>& a, double lower, double upper) {
  const Eigen::Index m = A.rows();
  A.conservativeResize(m + 1, a.size());
  A.row(m) = a;
  lb.conservativeResize(m + 1);
  ub.conservativeResize(m + 1);
  lb[m] = lower;
  ub[m] = upper;
}

void Level::add_bound(int variable, double lower, double upper) {
  const Eigen::Index m = bound_variable.size();
  bound_variable.conservativeResize(m + 1);
  bound_lb.conservativeResize(m + 1);
  bound_ub.conservativeResize(m + 1);
  bound_variable[m] = variable;
  bound_lb[m] = lower;
  bound_ub[m] = upper;
}

HqpWorkspace::Impl::Impl(int max_variables, int max_rows_per_level, int max_levels_)
    : max_n(max_variables),
      max_rows(max_rows_per_level),
      max_levels(max_levels_),
      max_total(max_rows_per_level * max_levels_),
      row_offset(static_cast<std::size_t>(max_levels_) + 1),
      coeff(max_variables, max_total),
      variable(static_cast<std::size_t>(max_total)),
      lo(static_cast<std::size_t>(max_total)),
      hi(static_cast<std::size_t>(max_total)),
      row_norm(static_cast<std::size_t>(max_total)),
      role(static_cast<std::size_t>(max_total)),
      side(static_cast<std::size_t>(max_total)),
      Q(max_variables, max_variables),
      R(max_variables, max_variables),
      w_row(static_cast<std::size_t>(max_variables)),
      x(max_variables),
      d(max_variables),
      u(max_variables),
      g(max_variables),
      lambda(max_variables),
      z(max_variables),
      work(std::max(max_variables, max_rows_per_level)),
      x_ref(max_variables),
      M(max_rows_per_level, max_variables),
      rho(max_rows_per_level),
      s_row(static_cast<std::size_t>(max_rows_per_level)),
      perm(static_cast<std::size_t>(max_variables)),
      releasable(static_cast<std::size_t>(max_variables)),
      warm_side(static_cast<std::size_t>(max_total), 0),
      warm_active_level(static_cast<std::size_t>(max_total), -1),
      enter_level(static_cast<std::size_t>(max_total), -1),
      warm_x(max_variables),
      warm_offset(static_cast<std::size_t>(max_levels_) + 2, -1) {
  result.x.reserve(static_cast<std::size_t>(max_n));
  result.violation.reserve(static_cast<std::size_t>(max_levels));
  result.level_iterations.reserve(static_cast<std::size_t>(max_levels) + 1);
  result.row_state.reserve(static_cast<std::size_t>(max_total));
  result.row_offset.reserve(static_cast<std::size_t>(max_levels) + 1);
}

HqpWorkspace::HqpWorkspace(int max_variables, int max_rows_per_level, int max_levels) {
  if (max_variables < 1 || max_rows_per_level < 1 || max_levels < 1) {
    throw std::invalid_argument("HqpWorkspace: sizes must be >= 1, got max_variables=" +
                                std::to_string(max_variables) + ", max_rows_per_level=" +
                                std::to_string(max_rows_per_level) + ", max_levels=" +
                                std::to_string(max_levels));
  }
  impl_ = std::make_unique<Impl>(max_variables, max_rows_per_level, max_levels);
}

HqpWorkspace::~HqpWorkspace() = default;
HqpWorkspace::HqpWorkspace(HqpWorkspace&&) noexcept = default;
HqpWorkspace& HqpWorkspace::operator=(HqpWorkspace&&) noexcept = default;

void HqpWorkspace::reset_warm_start() { impl_->warm_valid = false; }

BadInput validate(const Stack& stack, int max_variables, int max_rows_per_level, int max_levels) {
  const int levels = static_cast<int>(stack.levels.size());
  if (stack.n < 0 || (stack.x_ref.size() != 0 && stack.x_ref.size() != stack.n)) {
    return {.level = -1, .row = -1, .reason = BadInputReason::size_mismatch};
  }
  if (!stack.x_ref.allFinite()) return {.level = -1, .row = -1, .reason = BadInputReason::non_finite_coefficient};
  if ((max_variables >= 0 && stack.n > max_variables) || (max_levels >= 0 && levels > max_levels)) {
    return {.level = -1, .row = -1, .reason = BadInputReason::exceeds_workspace};
  }
  for (int p = 0; p < levels; ++p) {
    const Level& level = stack.levels[static_cast<std::size_t>(p)];
    const Eigen::Index m = level.A.rows();
    if ((m > 0 && level.A.cols() != stack.n) || level.lb.size() != m || level.ub.size() != m ||
        level.bound_lb.size() != level.bound_variable.size() ||
        level.bound_ub.size() != level.bound_variable.size()) {
      return {.level = p, .row = -1, .reason = BadInputReason::size_mismatch};
    }
    if (max_rows_per_level >= 0 && level.rows() > max_rows_per_level) {
      return {.level = p, .row = -1, .reason = BadInputReason::exceeds_workspace};
    }
    BadInputReason reason = BadInputReason::none;
    for (int i = 0; i < level.general_rows(); ++i) {
      if (!check_row(level.A.row(i), level.lb[i], level.ub[i], reason)) return {.level = p, .row = i, .reason = reason};
    }
    for (int i = 0; i < level.bound_rows(); ++i) {
      const int row = level.general_rows() + i;
      const int j = level.bound_variable[i];
      if (j < 0 || j >= stack.n) return {.level = p, .row = row, .reason = BadInputReason::variable_out_of_range};
      if (!check_row(Eigen::RowVector<double, 1>::Zero(), level.bound_lb[i], level.bound_ub[i], reason)) {
        return {.level = p, .row = row, .reason = reason};
      }
    }
  }
  return {};
}

const HqpResult& solve(const Stack& stack, HqpWorkspace& workspace, const SolveOptions& options) {
  Impl& w = workspace.impl();
  HqpResult& result = w.result;
  result.iterations = 0;
  result.bad = validate(stack, w.max_n, w.max_rows, w.max_levels);
  if (result.bad.reason != BadInputReason::none) {
    result.status = HqpStatus::bad_input;
    w.warm_valid = false;
    return result;
  }
  load(w, stack);
  const bool warm = options.warm_start && warm_shape_matches(w);
  const double tolerance = options.tolerance;

  for (int i = 0; i < w.n; ++i) w.x[i] = warm ? w.warm_x[i] : w.x_ref[i];
  w.Q.topLeftCorner(w.n, w.n).setIdentity();
  w.k = 0;
  result.status = HqpStatus::solved;
  result.level_iterations.resize(static_cast<std::size_t>(w.levels) + 1);
  std::fill(result.level_iterations.begin(), result.level_iterations.end(), 0);

  // Levels 0 .. P-1, then the regularisation level P: min |x - x_ref| over all lexicographic optima.
  for (int p = 0; p <= w.levels && result.status == HqpStatus::solved; ++p) {
    const bool regularisation = p == w.levels;
    if (!regularisation) start_level(w, p, warm, tolerance);
    if (warm) seed_working_set(w, p, tolerance);
    const int end_row = w.row_offset[static_cast<std::size_t>(p) + (regularisation ? 0 : 1)];
    while (true) {
      if (result.iterations >= options.max_iterations) {
        result.status = HqpStatus::max_iterations;
        break;
      }
      ++result.iterations;
      ++result.level_iterations[static_cast<std::size_t>(p)];
      compute_step(w, p, regularisation);
      const Block block = ratio_test(w, end_row, tolerance);
      for (int i = 0; i < w.n; ++i) w.x[i] += block.alpha * w.d[i];
      if (block.row >= 0) {
        w.side[block.row] = block.side;
        if (block.row >= w.row_offset[static_cast<std::size_t>(p)] && !regularisation) {
          w.role[block.row] = Role::objective;
        } else if (!add_to_working_set(w, block.row, Role::active)) {
          // Numerically dependent on W although the step moves it: nothing can block along d.
          w.role[block.row] = Role::implied;
        }
        continue;
      }
      if (!regularisation && fix_objective_signs(w, p, tolerance)) continue;
      if (release_constraint(w, p, regularisation, tolerance)) continue;
      break;
    }
    for (int j = 0; j < w.k; ++j) {
      const auto r = static_cast<std::size_t>(w.w_row[static_cast<std::size_t>(j)]);
      if (w.role[r] == Role::active && w.enter_level[r] < 0) w.enter_level[r] = p;
    }
    if (!regularisation && result.status == HqpStatus::solved) freeze_level(w, p, tolerance);
  }

  write_result(w, tolerance);
  w.warm_valid = result.status == HqpStatus::solved;
  for (int i = 0; i < w.n; ++i) w.warm_x[i] = w.x[i];
  std::copy(w.enter_level.begin(), w.enter_level.begin() + w.total_rows, w.warm_active_level.begin());
  w.warm_n = w.n;
  for (int p = 0; p <= w.levels; ++p) w.warm_offset[static_cast<std::size_t>(p)] = w.row_offset[static_cast<std::size_t>(p)];
  for (int p = w.levels + 1; p < static_cast<int>(w.warm_offset.size()); ++p) w.warm_offset[static_cast<std::size_t>(p)] = -1;
  return result;
}

const char* to_string(HqpStatus status) {
  switch (status) {
    case HqpStatus::solved: return "solved";
    case HqpStatus::max_iterations: return "max_iterations";
    case HqpStatus::bad_input: return "bad_input";
  }
  return "unknown";
}

const char* to_string(BadInputReason reason) {
  switch (reason) {
    case BadInputReason::none: return "none";
    case BadInputReason::size_mismatch: return "size_mismatch";
    case BadInputReason::non_finite_coefficient: return "non_finite_coefficient";
    case BadInputReason::nan_bound: return "nan_bound";
    case BadInputReason::lower_above_upper: return "lower_above_upper";
    case BadInputReason::variable_out_of_range: return "variable_out_of_range";
    case BadInputReason::exceeds_workspace: return "exceeds_workspace";
  }
  return "unknown";
}

const char* to_string(RowState state) {
  switch (state) {
    case RowState::inactive: return "inactive";
    case RowState::at_lower: return "at_lower";
    case RowState::at_upper: return "at_upper";
    case RowState::fixed: return "fixed";
  }
  return "unknown";
}

std::vector<double> level_violations(const Stack& stack, const Eigen::Ref<const Eigen::VectorXd>& x) {
  std::vector<double> out;
  for (const Level& level : stack.levels) {
    double sum = 0.0;
    auto add = [&sum](double v, double lower, double upper) {
      const double e = v > upper ? v - upper : (v < lower ? lower - v : 0.0);
      sum += e * e;
    };
    for (int i = 0; i < level.general_rows(); ++i) add(level.A.row(i).dot(x), level.lb[i], level.ub[i]);
    for (int i = 0; i < level.bound_rows(); ++i) add(x[level.bound_variable[i]], level.bound_lb[i], level.bound_ub[i]);
    out.push_back(std::sqrt(sum));
  }
  return out;
}

}  // namespace apple::hqp
