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
// A row violated by more than this many tolerances at the end of its level is frozen at its
// value; one violated by less is held as a releasable inequality (freeze_level).
constexpr double kFrozenViolation = 1e4;
// A downdated squared column norm below this fraction of its last exact value is recomputed.
constexpr double kRecomputeFraction = 1.5e-8;

bool is_equality(const Impl& w, int r) { return w.lo[r] == w.hi[r]; }

double bound_of(const Impl& w, int r) { return w.side[r] == kUpper ? w.hi[r] : w.lo[r]; }

/// The value an objective row is pulled to.
double target_of(const Impl& w, int r) { return is_equality(w, r) ? w.lo[r] : bound_of(w, r); }

/// dist(v, [lo_r, hi_r]): the violation of row r at the value v, in its scaled units.
double distance_to_bounds(const Impl& w, int r, double v) {
  return v > w.hi[r] ? v - w.hi[r] : (v < w.lo[r] ? w.lo[r] - v : 0.0);
}

/// Rows a step moves: those neither held in W nor implied by it (a_r d is zero for those).
bool moves_with_step(Role role) { return role == Role::kInactive || role == Role::kObjective; }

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

double& r_at(Impl& w, int i, int j) { return w.R.data()[static_cast<Eigen::Index>(j) * w.max_n + i]; }

struct Block {
  double alpha = 1.0;
  int row = -1;
  std::uint8_t side = kLower;
};

/// The active-set cascade on the workspace. kStride is the compile-time length of every vector
/// over the variables (Impl::stride, one of kFixedStrides), or Eigen::Dynamic for wider
/// workspaces: with a fixed length, dot products, Q^T a and the Givens rotations unroll and
/// vectorise.
template <int kStride>
class Cascade {
 public:
  explicit Cascade(Impl& workspace) : w(workspace) {}

  /// Solves the loaded stack and writes the result, x included; returns the status (kSolved or
  /// kMaxIterations).
  HqpStatus run(bool warm, const SolveOptions& options);

 private:
  static constexpr int kAlignment = kStride == Eigen::Dynamic ? Eigen::Unaligned : Eigen::Aligned16;
  using Vector = Eigen::Matrix<double, kStride, 1>;
  using Matrix = Eigen::Matrix<double, kStride, kStride>;
  using VectorMap = Eigen::Map<Vector, kAlignment>;
  using ConstVectorMap = Eigen::Map<const Vector, kAlignment>;
  using MatrixMap = Eigen::Map<Matrix, kAlignment>;

  [[nodiscard]] int len() const {
    if constexpr (kStride == Eigen::Dynamic) {
      return w.stride;
    } else {
      return kStride;
    }
  }
  VectorMap vec(Eigen::VectorXd& v) const { return VectorMap(v.data(), len()); }
  ConstVectorMap coeff(int r) const { return ConstVectorMap(w.coeff.data() + static_cast<Eigen::Index>(r) * len(), len()); }
  double* q_col(int c) const { return w.Q.data() + static_cast<Eigen::Index>(c) * len(); }
  MatrixMap q_matrix() const { return MatrixMap(w.Q.data(), len(), len()); }

  /// a_r . v
  double row_dot(int r, Eigen::VectorXd& v) const {
    const int j = w.variable[static_cast<std::size_t>(r)];
    return j >= 0 ? v[j] : coeff(r).dot(vec(v));
  }
  /// out = Q^T a_r (the coordinates of a_r in W's range, then in its nullspace Z).
  void project(int r, double* out) const {
    const int j = w.variable[static_cast<std::size_t>(r)];
    VectorMap u(out, len());
    if (j >= 0) {
      u = q_matrix().row(j).transpose();
    } else {
      u.noalias() = q_matrix().transpose().lazyProduct(coeff(r));
    }
  }

  void rotate_q(int i, int j, double c, double s);
  void forget_projections();
  void project_objective_row(int r, double* out);
  bool add_to_working_set(int r, Role new_role);
  void remove_from_working_set(int j);
  int collect_objective(int p);
  void least_squares(int ns, double floor);
  template <int kLength>
  void householder_least_squares(int ns, double floor, int offset, int length);
  void compute_step(int p, bool regularisation);
  Block ratio_test(int end_row, double tolerance);
  void take_step(double alpha, int end_row);
  bool fix_objective_signs(int p, double tolerance);
  bool release_constraint(int p, bool regularisation, double tolerance);
  void rebuild_working_set();
  void freeze_level(int p, double tolerance);
  int start_level(int p, bool warm, double tolerance);
  int seed_working_set(int p, double tolerance);
  void write_result(double tolerance);
  double stable_violation_norm(int p);

  Impl& w;
};

/// Q(:, i), Q(:, j) <- c Q(:, i) + s Q(:, j), -s Q(:, i) + c Q(:, j)
template <int kStride>
void Cascade<kStride>::rotate_q(int i, int j, double c, double s) {
  double* qi = q_col(i);
  double* qj = q_col(j);
  if constexpr (kStride != Eigen::Dynamic) {
    VectorMap col_i(qi);
    VectorMap col_j(qj);
    const Vector a = col_i;
    col_i = c * a + s * col_j;
    col_j = c * col_j - s * a;
  } else {
    for (int t = 0; t < len(); ++t) {
      const double a = qi[t];
      const double b = qj[t];
      qi[t] = c * a + s * b;
      qj[t] = -s * a + c * b;
    }
  }
}

/// Drops every kept projection (Q was reset, or a new level starts).
template <int kStride>
void Cascade<kStride>::forget_projections() {
  for (int i = 0; i < w.projected_count; ++i) w.projection_slot[static_cast<std::size_t>(w.projected[static_cast<std::size_t>(i)])] = -1;
  w.projected_count = 0;
}

/// out = Q^T a_r for an objective row r of the current level, from its kept projection; a row
/// seen for the first time is projected and kept. Kept rows that left the objective are dropped.
/// The shortest stride projects afresh.
template <int kStride>
void Cascade<kStride>::project_objective_row(int r, double* out) {
  if constexpr (kStride == kFixedStrides[0]) {
    // An 8 x 8 product is cheaper than keeping it.
    project(r, out);
    return;
  }
  int slot = w.projection_slot[static_cast<std::size_t>(r)];
  if (slot < 0) {
    // Reuse the column of a row no longer in the objective, else take a new one.
    slot = w.projected_count;
    for (int i = 0; i < w.projected_count; ++i) {
      const int other = w.projected[static_cast<std::size_t>(i)];
      if (w.role[static_cast<std::size_t>(other)] != Role::kObjective) {
        w.projection_slot[static_cast<std::size_t>(other)] = -1;
        slot = i;
        break;
      }
    }
    if (slot == w.projected_count) ++w.projected_count;
    w.projected[static_cast<std::size_t>(slot)] = r;
    w.projection_slot[static_cast<std::size_t>(r)] = slot;
    project(r, w.projection.data() + static_cast<Eigen::Index>(slot) * len());
  }
  VectorMap(out, len()) = VectorMap(w.projection.data() + static_cast<Eigen::Index>(slot) * len(), len());
}

/// Adds flat row r to W with `new_role` if it is independent of W; returns whether it was added.
/// One Householder reflection of Z's columns turns the row's nullspace part into a multiple of
/// Q(:, k), which becomes part of W's range: R gains the column (Q^T a)(0:k+1).
template <int kStride>
bool Cascade<kStride>::add_to_working_set(int r, Role new_role) {
  if (w.k == w.n) return false;
  double* u = w.u.data();
  project(r, u);
  const int k = w.k;
  const double tail2 = w.u.segment(k + 1, w.n - k - 1).squaredNorm();
  const double null_norm2 = u[k] * u[k] + tail2;
  const double limit = kDependentFraction * w.row_norm[static_cast<std::size_t>(r)];
  if (null_norm2 <= limit * limit) return false;
  if (tail2 > 0.0) {
    // H = I - tau v v^T with v = (1, u(k+1:n) / (u_k - beta)) maps u(k:n) to beta e_k.
    const double norm = std::sqrt(null_norm2);
    const double beta = u[k] <= 0.0 ? norm : -norm;
    const double inv_v0 = 1.0 / (u[k] - beta);
    const double tau = (beta - u[k]) / beta;
    VectorMap t = vec(w.g);
    t = VectorMap(q_col(k), len());
    for (int i = k + 1; i < w.n; ++i) {
      u[i] *= inv_v0;
      t += u[i] * VectorMap(q_col(i), len());
    }
    t *= tau;
    VectorMap(q_col(k), len()) -= t;
    for (int i = k + 1; i < w.n; ++i) VectorMap(q_col(i), len()) -= u[i] * t;
    // The kept projections p = Q^T a become H p: coordinates k..n-1 change.
    u[k] = 1.0;
    const auto v = w.u.segment(k, w.n - k);
    for (int i = 0; i < w.projected_count; ++i) {
      Eigen::Map<Eigen::VectorXd> p(w.projection.data() + static_cast<Eigen::Index>(i) * len() + k, w.n - k);
      p -= (tau * v.dot(p)) * v;
    }
    u[k] = beta;
  }
  for (int i = 0; i <= k; ++i) r_at(w, i, k) = u[i];
  w.w_row[static_cast<std::size_t>(k)] = r;
  ++w.k;
  w.role[static_cast<std::size_t>(r)] = new_role;
  if (new_role == Role::kActive) ++w.active_in_w;
  return true;
}

/// Removes column j of W (its row becomes inactive), restoring R's triangle by Givens rotations.
template <int kStride>
void Cascade<kStride>::remove_from_working_set(int j) {
  const auto row = static_cast<std::size_t>(w.w_row[static_cast<std::size_t>(j)]);
  if (w.role[row] == Role::kActive) --w.active_in_w;
  w.role[row] = Role::kInactive;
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
    rotate_q(i, i + 1, c, s);
    w.rotation_c[static_cast<std::size_t>(i)] = c;
    w.rotation_s[static_cast<std::size_t>(i)] = s;
  }
  // The kept projections p = Q^T a rotate with Q's columns.
  for (int t = 0; t < w.projected_count; ++t) {
    double* p = w.projection.data() + static_cast<Eigen::Index>(t) * len();
    for (int i = j; i + 1 < w.k; ++i) {
      const double c = w.rotation_c[static_cast<std::size_t>(i)];
      const double s = w.rotation_s[static_cast<std::size_t>(i)];
      const double a = p[i];
      p[i] = c * a + s * p[i + 1];
      p[i + 1] = -s * a + c * p[i + 1];
    }
  }
  --w.k;
}

/// Collects the objective rows of level p into s_row; returns their count.
template <int kStride>
int Cascade<kStride>::collect_objective(int p) {
  int count = 0;
  for (int r = w.row_offset[p]; r < w.row_offset[p + 1]; ++r) {
    if (w.role[r] == Role::kObjective) w.s_row[static_cast<std::size_t>(count++)] = r;
  }
  return count;
}

/// Basic least-squares solution z of min |M z - rho| by Householder QR with column pivoting, for
/// M = A_O Z (ns x (n-k)). M is held transposed in w.M: column s is Q^T a of objective row s with
/// its range part zeroed, so a column of M is a coordinate of these vectors and every operation
/// is on whole columns. Pivots below kRankFraction of the first one, or below `floor` (the size of
/// a numerically zero column), end the factorization. z (w.z) is in the coordinates of Q and zero
/// outside the pivoted nullspace coordinates; w.M and w.rho are overwritten.
template <int kStride>
void Cascade<kStride>::least_squares(int ns, double floor) {
  // Short strides run on whole fixed-length columns (unrolled); longer ones only on the nullspace
  // coordinates k..n-1, the only nonzero ones, which pays once the stride is 32 or more.
  if constexpr (kStride != Eigen::Dynamic && kStride < 32) {
    householder_least_squares<kStride>(ns, floor, 0, kStride);
  } else {
    householder_least_squares<Eigen::Dynamic>(ns, floor, w.k, w.n - w.k);
  }
}

/// least_squares on the coordinates [offset, offset + length) of M's columns, which hold every
/// nonzero one; kLength is `length` if known at compile time, else Eigen::Dynamic.
template <int kStride>
template <int kLength>
void Cascade<kStride>::householder_least_squares(int ns, double floor, int offset, int length) {
  static constexpr int kSegmentAlignment = kLength == Eigen::Dynamic ? Eigen::Unaligned : kAlignment;
  using Segment = Eigen::Map<Eigen::Matrix<double, kLength, 1>, kSegmentAlignment>;
  auto col = [&](int s) { return Segment(w.M.data() + static_cast<Eigen::Index>(s) * len() + offset, length); };
  double* rho = w.rho.data();
  double* v = w.work.data();
  int* pivot = w.perm.data();  // relative to offset
  Segment norm2(w.u.data(), length);
  Segment exact_norm2(w.column_norm2.data(), length);
  Segment t(w.g.data(), length);
  const int steps = std::min(ns, w.n - w.k);
  double first = 0.0;
  int rank = 0;
  // Squared norms of M's columns over rows j..ns-1 (pivoted and range coordinates are zero):
  // computed at the start, then downdated by each step's pivot row, and computed again once
  // cancellation may have cost more than half of their digits (as LAPACK's xGEQP3 does).
  auto compute_norms = [&](int j) {
    norm2 = col(j).cwiseAbs2();
    for (int i = j + 1; i < ns; ++i) norm2 += col(i).cwiseAbs2();
    exact_norm2 = norm2;
  };
  compute_norms(0);
  for (int j = 0; j < steps; ++j) {
    if (j > 0) {
      norm2 -= col(j - 1).cwiseAbs2();
      norm2[pivot[j - 1]] = 0.0;
      exact_norm2[pivot[j - 1]] = 0.0;
      if ((norm2.array() < kRecomputeFraction * exact_norm2.array()).any()) compute_norms(j);
    }
    int best = 0;
    const double best_norm2 = norm2.maxCoeff(&best);
    if (j == 0) first = best_norm2;
    if (best_norm2 <= kRankFraction * kRankFraction * first || best_norm2 <= floor * floor) break;
    const double alpha = col(j)[best];
    double tail2 = 0.0;
    for (int i = j + 1; i < ns; ++i) tail2 += col(i)[best] * col(i)[best];
    if (tail2 > 0.0) {
      // The reflector of column `best` of M, applied to every column of M and to rho.
      const double norm = std::sqrt(best_norm2);
      const double beta = alpha <= 0.0 ? norm : -norm;
      const double inv_v0 = 1.0 / (alpha - beta);
      const double tau = (beta - alpha) / beta;
      t = col(j);
      double s = rho[j];
      for (int i = j + 1; i < ns; ++i) {
        v[i] = col(i)[best] * inv_v0;
        t += v[i] * col(i);
        s += v[i] * rho[i];
      }
      t *= tau;
      s *= tau;
      col(j) -= t;
      rho[j] -= s;
      for (int i = j + 1; i < ns; ++i) {
        col(i) -= v[i] * t;
        col(i)[best] = 0.0;
        rho[i] -= s * v[i];
      }
      col(j)[best] = beta;
    }
    pivot[j] = best;
    rank = j + 1;
  }
  VectorMap z = vec(w.z);
  z.setZero();
  for (int i = rank - 1; i >= 0; --i) {
    double s = rho[i];
    for (int q = i + 1; q < rank; ++q) s -= col(i)[pivot[q]] * z[offset + pivot[q]];
    z[offset + pivot[i]] = s / col(i)[pivot[i]];
  }
}

/// The step d from x to the least-squares minimiser of the objective rows (or, for the
/// regularisation level, of |x - x_ref|) within the nullspace of W.
template <int kStride>
void Cascade<kStride>::compute_step(int p, bool regularisation) {
  VectorMap d = vec(w.d);
  d.setZero();
  if (w.k == w.n) return;
  // z in the coordinates of Q: zero on W's range (and on the padding), the step on Z.
  VectorMap z = vec(w.z);
  if (regularisation) {
    z.noalias() = q_matrix().transpose().lazyProduct(vec(w.x_ref) - vec(w.x));
    z.head(w.k).setZero();
  } else {
    const int ns = collect_objective(p);
    if (ns == 0) return;
    double scale = 0.0;
    for (int s = 0; s < ns; ++s) {
      const int r = w.s_row[static_cast<std::size_t>(s)];
      const double weight = w.weight[r];
      scale = std::max(scale, weight * w.row_norm[r]);
      double* m = w.M.data() + static_cast<Eigen::Index>(s) * len();
      project_objective_row(r, m);
      std::fill(m, m + w.k, 0.0);
      VectorMap(m, len()) *= weight;
      w.rho[s] = weight * (target_of(w, r) - w.value[r]);
    }
    // A column of M below kDependentFraction of the rows' size is the nullspace of rows that
    // depend on W: numerically zero.
    least_squares(ns, kDependentFraction * scale);
  }
  d.noalias() = q_matrix().lazyProduct(z);
}

/// Largest alpha <= 1 such that x + alpha d keeps every inactive row of levels [0, end_row)
/// inside its bounds, and the row that blocks first. Records a_r d of every row the step moves
/// (zero for the rows W holds).
/// A row blocks only if the full step would take it more than `tolerance` past its bound, so
/// numerically zero steps do not pivot.
template <int kStride>
Block Cascade<kStride>::ratio_test(int end_row, double tolerance) {
  Block block;
  const double d_norm = vec(w.d).cwiseAbs().maxCoeff();
  if (d_norm == 0.0) return block;
  const double negligible_per_norm = kDependentFraction * d_norm;
  for (int r = 0; r < end_row; ++r) {
    const Role role = w.role[r];
    if (!moves_with_step(role)) {
      w.slope[r] = 0.0;
      continue;
    }
    const double s = row_dot(r, w.d);
    w.slope[r] = s;
    if (role != Role::kInactive) continue;
    const double negligible = negligible_per_norm * w.row_norm[r] + 1e-300;
    const double v = w.value[r];
    double alpha = 1.0;
    std::uint8_t side = kLower;
    if (s > negligible && w.hi[r] < kInf) {
      if (v + s <= w.hi[r] + tolerance) continue;
      alpha = (w.hi[r] - v) / s;
      side = kUpper;
    } else if (s < -negligible && w.lo[r] > -kInf) {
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

/// x += alpha d, and the cached a_r x (the ratio test left a_r d in slope, zero for rows held).
template <int kStride>
void Cascade<kStride>::take_step(double alpha, int end_row) {
  if (alpha == 0.0 || vec(w.d).isZero(0.0)) return;
  vec(w.x) += alpha * vec(w.d);
  Eigen::Map<Eigen::VectorXd>(w.value.data(), end_row) += alpha * Eigen::Map<const Eigen::VectorXd>(w.slope.data(), end_row);
}

/// At the least-squares minimiser of the objective rows: drops every objective inequality now
/// inside its bounds, and moves to its other bound every one past it, so the objective is again
/// the level's violated rows (its rows met exactly stay). Returns whether the objective changed.
/// All at once, not the worst one: the level's true objective near x counts only the rows it
/// violates, so the next step is a descent step for it either way, and one step replaces a run
/// of single fixes.
template <int kStride>
bool Cascade<kStride>::fix_objective_signs(int p, double tolerance) {
  bool changed = false;
  for (int r = w.row_offset[p]; r < w.row_offset[p + 1]; ++r) {
    if (w.role[r] != Role::kObjective || is_equality(w, r)) continue;
    const double v = w.value[r];
    const double amount = w.side[r] == kUpper ? w.hi[r] - v : v - w.lo[r];
    if (amount <= tolerance) continue;
    changed = true;
    if (w.side[r] == kUpper && v < w.lo[r] - tolerance) {
      w.side[r] = kLower;
    } else if (w.side[r] == kLower && v > w.hi[r] + tolerance) {
      w.side[r] = kUpper;
    } else {
      w.role[r] = Role::kInactive;
    }
  }
  return changed;
}

/// Releases the active constraint of W whose multiplier for the current objective has the wrong
/// sign the most. Returns whether one was released.
template <int kStride>
bool Cascade<kStride>::release_constraint(int p, bool regularisation, double tolerance) {
  if (w.active_in_w == 0) return false;
  VectorMap g = vec(w.g);
  if (regularisation) {
    g = vec(w.x) - vec(w.x_ref);
  } else {
    g.setZero();
    const int ns = collect_objective(p);
    for (int s = 0; s < ns; ++s) {
      const int r = w.s_row[static_cast<std::size_t>(s)];
      // The gradient of (1/2) sum (weight (a x - target))^2.
      const double residual = w.weight[r] * w.weight[r] * (w.value[r] - target_of(w, r));
      const int j = w.variable[static_cast<std::size_t>(r)];
      if (j >= 0) {
        g[j] += residual;
      } else {
        g += residual * coeff(r);
      }
    }
  }
  const double g_norm = g.cwiseAbs().maxCoeff();
  // g = W^T lambda = Q1 R lambda  =>  R lambda = Q1^T g
  VectorMap lambda = vec(w.z);
  lambda.noalias() = q_matrix().transpose().lazyProduct(g);
  for (int i = w.k - 1; i >= 0; --i) {
    double s = lambda[i];
    for (int c = i + 1; c < w.k; ++c) s -= r_at(w, i, c) * lambda[c];
    lambda[i] = s / r_at(w, i, i);
  }
  int worst = -1;
  double worst_amount = 10.0 * tolerance * (1.0 + g_norm);
  for (int j = 0; j < w.k; ++j) {
    const int r = w.w_row[static_cast<std::size_t>(j)];
    if (w.role[r] != Role::kActive) continue;
    // min f s.t. a x <= ub needs grad f = -mu a with mu >= 0, so lambda <= 0 at an upper bound.
    const double amount = w.side[r] == kUpper ? lambda[j] : -lambda[j];
    if (amount > worst_amount) {
      worst_amount = amount;
      worst = j;
    }
  }
  if (worst < 0) return false;
  if (w.rebuild_pending) {
    // A frozen row may be held only through the constraint to release: rebuild W frozen rows
    // first instead, and let the next iteration test the multipliers on that W.
    rebuild_working_set();
    w.rebuild_pending = false;
    return true;
  }
  remove_from_working_set(worst);
  return true;
}

/// Rebuilds W from scratch, frozen rows first, so that a frozen row is only ever implied by other
/// frozen rows (never by an active inequality that a lower level may release).
template <int kStride>
void Cascade<kStride>::rebuild_working_set() {
  int releasable = 0;
  for (int j = 0; j < w.k; ++j) {
    const int r = w.w_row[static_cast<std::size_t>(j)];
    if (w.role[r] == Role::kActive) w.releasable[static_cast<std::size_t>(releasable++)] = r;
  }
  q_matrix().setIdentity();
  forget_projections();
  w.k = 0;
  w.active_in_w = 0;
  for (int r = 0; r < w.total_rows; ++r) {
    if (w.role[r] == Role::kFrozen || w.role[r] == Role::kImplied) {
      if (!add_to_working_set(r, Role::kFrozen)) w.role[r] = Role::kImplied;
    }
  }
  for (int i = 0; i < releasable; ++i) {
    const int r = w.releasable[static_cast<std::size_t>(i)];
    if (!add_to_working_set(r, Role::kActive)) w.role[r] = Role::kInactive;
  }
}

/// After level p: its equalities and clearly violated rows are frozen at their values (eq. 4);
/// its other objective rows, met at a bound or violated by little more than the tolerance, become
/// active inequalities held at their values for the levels below. The level's optimal violation
/// vector is unique, so holding a violated row one-sided (releasable) instead is exact too, but
/// costs degenerate pivots; held as an equality, a row met at its bound that ended 1e-10 outside
/// it in floating point could keep a lower level from its optimum. A frozen row that depends on
/// W while W holds active inequalities sets rebuild_pending (release_constraint).
template <int kStride>
void Cascade<kStride>::freeze_level(int p, double tolerance) {
  const bool has_active = w.active_in_w > 0;
  for (int r = w.row_offset[p]; r < w.row_offset[p + 1]; ++r) {
    w.warm_side[static_cast<std::size_t>(r)] = 0;
    if (w.role[r] != Role::kObjective) continue;
    const double violation = std::abs(w.value[r] - bound_of(w, r));
    // A violated row: the next solve starts it in the objective (rows met at a bound are found
    // by the ratio test or seeded into W instead).
    if (!is_equality(w, r) && violation > tolerance) w.warm_side[static_cast<std::size_t>(r)] = static_cast<std::uint8_t>(1 + w.side[r]);
    if (!is_equality(w, r) && violation <= kFrozenViolation * tolerance) continue;
    if (!add_to_working_set(r, Role::kFrozen)) {
      // Held by W; if W holds active inequalities it may be held only through them.
      w.role[r] = Role::kImplied;
      w.rebuild_pending = w.rebuild_pending || has_active;
    }
  }
  for (int r = w.row_offset[p]; r < w.row_offset[p + 1]; ++r) {
    if (w.role[r] == Role::kObjective && !add_to_working_set(r, Role::kActive)) w.role[r] = Role::kInactive;
  }
}

/// Computes a_r x for level p's rows and puts its violated rows, and (warm) the rows of its last
/// active set, into the objective. Returns the number of objective rows.
template <int kStride>
int Cascade<kStride>::start_level(int p, bool warm, double tolerance) {
  int objective = 0;
  for (int r = w.row_offset[p]; r < w.row_offset[p + 1]; ++r) {
    const double v = row_dot(r, w.x);
    w.value[r] = v;
    if (is_equality(w, r) || v > w.hi[r] + tolerance) {
      w.role[r] = Role::kObjective;
      w.side[r] = kUpper;
    } else if (v < w.lo[r] - tolerance) {
      w.role[r] = Role::kObjective;
      w.side[r] = kLower;
    } else if (warm && w.warm_side[static_cast<std::size_t>(r)] != 0) {
      // Any row may be in the objective (its residual is free); the bound must exist, as the
      // stack may have changed since.
      w.role[r] = Role::kObjective;
      w.side[r] = static_cast<std::uint8_t>(w.warm_side[static_cast<std::size_t>(r)] - 1);
      if (!std::isfinite(bound_of(w, r))) w.role[r] = Role::kInactive;
    } else {
      w.role[r] = Role::kInactive;
    }
    if (w.role[r] == Role::kObjective) ++objective;
  }
  return objective;
}

/// Warm start: the rows of higher levels that entered W at level p in the last solve re-enter it
/// now, at their nearer bound. From one control tick to the next they are near it but rarely on it
/// (the bounds move with the robot), so x first moves onto them: the least-norm step d in W's range
/// with W d = 0 for the rows held before and a d = bound - a x for the seeded ones. If d would take
/// a row of a higher level out of its bounds, only the rows already at their bound are kept (the
/// others are found again by the ratio test). A wrong guess is released by its multiplier like any
/// other constraint. Returns how many of level p's rows the step put into the objective.
template <int kStride>
int Cascade<kStride>::seed_working_set(int p, double tolerance) {
  const int held = w.k;
  auto seeded_here = [&](int r) { return w.warm_active_level[static_cast<std::size_t>(r)] == p && w.role[r] == Role::kInactive; };
  for (int r = 0; r < w.row_offset[p]; ++r) {
    if (!seeded_here(r)) continue;
    const double v = w.value[r];
    const double to_upper = w.hi[r] - v;
    const double to_lower = v - w.lo[r];
    if (!std::isfinite(std::min(to_upper, to_lower))) continue;
    w.side[r] = to_upper <= to_lower ? kUpper : kLower;
    (void)add_to_working_set(r, Role::kActive);
  }
  if (w.k == held) return 0;
  // R^T y = e, forward; d = Q(:, 0:k) y.
  VectorMap y = vec(w.z);
  y.setZero();
  bool moves = false;
  for (int j = held; j < w.k; ++j) {
    const int r = w.w_row[static_cast<std::size_t>(j)];
    double e = bound_of(w, r) - w.value[r];
    moves = moves || e != 0.0;
    for (int i = held; i < j; ++i) e -= r_at(w, i, j) * y[i];
    y[j] = e / r_at(w, j, j);
  }
  if (!moves) return 0;
  vec(w.d).noalias() = q_matrix().lazyProduct(y);
  const int end_row = w.row_offset[static_cast<std::size_t>(p) + (p == w.levels ? 0 : 1)];
  bool feasible = true;
  for (int r = 0; r < end_row; ++r) {
    if (!moves_with_step(w.role[r])) {
      w.slope[r] = 0.0;
      continue;
    }
    const double s = row_dot(r, w.d);
    w.slope[r] = s;
    const double moved = w.value[r] + s;
    if (r < w.row_offset[p] && (moved > w.hi[r] + tolerance || moved < w.lo[r] - tolerance)) feasible = false;
  }
  if (!feasible) {
    // Removing W's last columns needs no rotation. The rows already at their bound re-enter.
    while (w.k > held) remove_from_working_set(w.k - 1);
    for (int r = 0; r < w.row_offset[p]; ++r) {
      if (seeded_here(r) && std::abs(w.value[r] - bound_of(w, r)) <= tolerance) (void)add_to_working_set(r, Role::kActive);
    }
    return 0;
  }
  take_step(1.0, end_row);
  for (int j = held; j < w.k; ++j) {
    const int r = w.w_row[static_cast<std::size_t>(j)];
    w.value[r] = bound_of(w, r);
  }
  if (p == w.levels) return 0;
  // The step moved level p's rows: those it took outside their bounds join the objective.
  int joined = 0;
  for (int r = w.row_offset[p]; r < w.row_offset[p + 1]; ++r) {
    if (w.role[r] != Role::kInactive) continue;
    if (w.value[r] > w.hi[r] + tolerance) {
      w.role[r] = Role::kObjective;
      w.side[r] = kUpper;
      ++joined;
    } else if (w.value[r] < w.lo[r] - tolerance) {
      w.role[r] = Role::kObjective;
      w.side[r] = kLower;
      ++joined;
    }
  }
  return joined;
}

/// The 2-norm of solver level p's weighted violations at x, for when the plain sum of squares
/// overflows.
template <int kStride>
double Cascade<kStride>::stable_violation_norm(int p) {
  ScaledNorm norm;
  for (int r = w.row_offset[p]; r < w.row_offset[p + 1]; ++r) {
    norm.add(w.weight[r] * distance_to_bounds(w, r, row_dot(r, w.x)));
  }
  return norm.value();
}

/// x, each level's violation and each row's state at x into the workspace's HqpResult, in the
/// stack's numbering and units.
template <int kStride>
void Cascade<kStride>::write_result(double tolerance) {
  HqpResult& result = w.result;
  result.x.resize(static_cast<std::size_t>(w.n));
  for (int i = 0; i < w.n; ++i) result.x[static_cast<std::size_t>(i)] = w.x[i];
  result.row_state.resize(static_cast<std::size_t>(w.total_rows));
  std::fill_n(w.level_norm.begin(), w.stack_levels, ScaledNorm{});
  for (int p = 0; p < w.levels; ++p) {
    // In the tier's units (rows times their weight) the sum of squares is of ordinary size.
    double sum = 0.0;
    for (int r = w.row_offset[p]; r < w.row_offset[p + 1]; ++r) {
      // Recomputed rather than cached: rows held in W or implied are not tracked by the steps,
      // and the report should be exactly that of x.
      const double v = row_dot(r, w.x);
      const double distance = distance_to_bounds(w, r, v);
      const double violation = w.weight[r] * distance;
      sum += violation * violation;
      // Active means "holds with equality": frozen rows, violated rows (held at their value), and
      // rows at a bound within tolerance.
      RowState state = RowState::kInactive;
      if (w.role[r] == Role::kFrozen || w.role[r] == Role::kImplied || is_equality(w, r) || distance > tolerance) {
        state = RowState::kFixed;
      } else if (std::abs(v - w.hi[r]) <= tolerance) {
        state = RowState::kAtUpper;
      } else if (std::abs(v - w.lo[r]) <= tolerance) {
        state = RowState::kAtLower;
      }
      result.row_state[static_cast<std::size_t>(w.source_row[static_cast<std::size_t>(r)])] = state;
    }
    // The tier's norm in the stack's units, added to its stack level's (a row of scale 1e300 may
    // violate by more than the square root of double's range).
    const double tier_norm = std::isfinite(sum) ? std::sqrt(sum) : stable_violation_norm(p);
    const double norm = times_power_of_two(tier_norm, w.tier_scale[static_cast<std::size_t>(p)]);
    w.level_norm[static_cast<std::size_t>(w.level_of[static_cast<std::size_t>(p)])].add(norm);
  }
  result.violation.resize(static_cast<std::size_t>(w.stack_levels));
  for (int level = 0; level < w.stack_levels; ++level) {
    const auto l = static_cast<std::size_t>(level);
    result.violation[l] = w.level_norm[l].value();
  }
}

template <int kStride>
HqpStatus Cascade<kStride>::run(bool warm, const SolveOptions& options) {
  HqpResult& result = w.result;
  const double tolerance = options.tolerance;
  vec(w.x) = warm ? vec(w.warm_x) : vec(w.x_ref);
  q_matrix().setIdentity();
  w.k = 0;
  w.active_in_w = 0;
  w.rebuild_pending = false;

  // Levels 0 .. P-1, then the regularisation level P: min |x - x_ref| over all lexicographic optima.
  for (int p = 0; p <= w.levels; ++p) {
    const bool regularisation = p == w.levels;
    forget_projections();  // (also those a previous solve left)
    int objective_rows = regularisation ? 0 : start_level(p, warm, tolerance);
    if (warm) objective_rows += seed_working_set(p, tolerance);
    // Nothing to do: a level with no row outside its bounds has a zero gradient (no step, no
    // multiplier to test, nothing to freeze); the regularisation has no freedom left when W has
    // no nullspace and nothing releasable.
    const bool idle = regularisation ? w.k == w.n && w.active_in_w == 0 : objective_rows == 0;
    const int end_row = w.row_offset[static_cast<std::size_t>(p) + (regularisation ? 0 : 1)];
    while (!idle) {
      if (result.iterations >= options.max_iterations) {
        write_result(tolerance);
        return HqpStatus::kMaxIterations;
      }
      ++result.iterations;
      ++result.level_iterations[static_cast<std::size_t>(w.level_of[static_cast<std::size_t>(p)])];
      compute_step(p, regularisation);
      const Block block = ratio_test(end_row, tolerance);
      take_step(block.alpha, end_row);
      if (block.row >= 0) {
        w.side[block.row] = block.side;
        if (block.row >= w.row_offset[static_cast<std::size_t>(p)] && !regularisation) {
          w.role[block.row] = Role::kObjective;
        } else if (!add_to_working_set(block.row, Role::kActive)) {
          // Numerically dependent on W although the step moves it: nothing can block along d.
          w.role[block.row] = Role::kImplied;
        }
        continue;
      }
      if (!regularisation && fix_objective_signs(p, tolerance)) continue;
      if (release_constraint(p, regularisation, tolerance)) continue;
      break;
    }
    for (int j = 0; j < w.k; ++j) {
      const auto r = static_cast<std::size_t>(w.w_row[static_cast<std::size_t>(j)]);
      if (w.role[r] == Role::kActive && w.enter_level[r] < 0) w.enter_level[r] = p;
    }
    if (!regularisation) freeze_level(p, tolerance);
  }
  write_result(tolerance);
  return HqpStatus::kSolved;
}

bool warm_shape_matches(const Impl& w) {
  if (!w.warm_valid || w.warm_n != w.n) return false;
  for (int p = 0; p <= w.levels; ++p) {
    if (w.warm_offset[static_cast<std::size_t>(p)] != w.row_offset[static_cast<std::size_t>(p)]) return false;
  }
  return w.warm_offset[static_cast<std::size_t>(w.levels) + 1] == -1;
}

}  // namespace

HqpWorkspace::Impl::Impl(int max_variables, int max_rows_per_level, int max_levels_)
    : max_n(max_variables),
      max_rows(max_rows_per_level),
      max_levels(max_levels_),
      max_total(max_rows_per_level * max_levels_),
      max_solver_levels(max_levels_ + max_total),
      stride(stride_for(max_variables)),
      row_offset(static_cast<std::size_t>(max_solver_levels) + 1),
      level_of(static_cast<std::size_t>(max_solver_levels) + 1),
      tier_scale(static_cast<std::size_t>(max_solver_levels)),
      coeff(Eigen::MatrixXd::Zero(stride, max_total)),
      variable(static_cast<std::size_t>(max_total)),
      lo(static_cast<std::size_t>(max_total)),
      hi(static_cast<std::size_t>(max_total)),
      row_norm(static_cast<std::size_t>(max_total)),
      exponent(static_cast<std::size_t>(max_total)),
      weight(static_cast<std::size_t>(max_total)),
      source_row(static_cast<std::size_t>(max_total)),
      role(static_cast<std::size_t>(max_total)),
      side(static_cast<std::size_t>(max_total)),
      value(static_cast<std::size_t>(max_total)),
      slope(static_cast<std::size_t>(max_total)),
      Q(Eigen::MatrixXd::Identity(stride, stride)),
      R(max_variables, max_variables),
      w_row(static_cast<std::size_t>(max_variables)),
      projection(stride, max_rows_per_level),
      projected(static_cast<std::size_t>(max_rows_per_level)),
      projection_slot(static_cast<std::size_t>(max_total), -1),
      rotation_c(static_cast<std::size_t>(max_variables)),
      rotation_s(static_cast<std::size_t>(max_variables)),
      x(Eigen::VectorXd::Zero(stride)),
      d(Eigen::VectorXd::Zero(stride)),
      u(Eigen::VectorXd::Zero(stride)),
      g(Eigen::VectorXd::Zero(stride)),
      z(Eigen::VectorXd::Zero(stride)),
      x_ref(Eigen::VectorXd::Zero(stride)),
      column_norm2(Eigen::VectorXd::Zero(stride)),
      work(std::max(stride, max_rows_per_level)),
      M(stride, max_rows_per_level),
      rho(max_rows_per_level),
      s_row(static_cast<std::size_t>(max_rows_per_level)),
      perm(static_cast<std::size_t>(max_variables)),
      releasable(static_cast<std::size_t>(max_variables)),
      level_exponent(static_cast<std::size_t>(max_rows_per_level)),
      tier_top(static_cast<std::size_t>(max_rows_per_level) + 1),
      level_norm(static_cast<std::size_t>(max_levels_)),
      warm_side(static_cast<std::size_t>(max_total), 0),
      warm_active_level(static_cast<std::size_t>(max_total), -1),
      enter_level(static_cast<std::size_t>(max_total), -1),
      warm_x(Eigen::VectorXd::Zero(stride)),
      warm_offset(static_cast<std::size_t>(max_solver_levels) + 2, -1) {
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

const HqpResult& solve(const Stack& stack, HqpWorkspace& workspace, const SolveOptions& options) {
  Impl& w = workspace.impl();
  HqpResult& result = w.result;
  result.iterations = 0;
  result.bad = validate_shape(stack, w.max_n, w.max_rows, w.max_levels);
  if (result.bad.reason == BadInputReason::kNone) result.bad = load_stack(w, stack);
  if (result.bad.reason != BadInputReason::kNone) {
    result.status = HqpStatus::kBadInput;
    w.warm_valid = false;
    return result;
  }
  const bool warm = options.warm_start && warm_shape_matches(w);
  result.level_iterations.resize(static_cast<std::size_t>(w.stack_levels) + 1);
  std::fill(result.level_iterations.begin(), result.level_iterations.end(), 0);
  switch (w.stride) {
    case kFixedStrides[0]: result.status = Cascade<kFixedStrides[0]>(w).run(warm, options); break;
    case kFixedStrides[1]: result.status = Cascade<kFixedStrides[1]>(w).run(warm, options); break;
    case kFixedStrides[2]: result.status = Cascade<kFixedStrides[2]>(w).run(warm, options); break;
    default: result.status = Cascade<Eigen::Dynamic>(w).run(warm, options); break;
  }
  w.warm_valid = result.status == HqpStatus::kSolved;
  w.warm_x = w.x;
  std::copy(w.enter_level.begin(), w.enter_level.begin() + w.total_rows, w.warm_active_level.begin());
  w.warm_n = w.n;
  for (int p = 0; p <= w.levels; ++p) w.warm_offset[static_cast<std::size_t>(p)] = w.row_offset[static_cast<std::size_t>(p)];
  w.warm_offset[static_cast<std::size_t>(w.levels) + 1] = -1;
  return result;
}

}  // namespace apple::hqp
