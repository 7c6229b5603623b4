#include "smoothing_interior_point.hpp"

#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

namespace apple::nav::detail {
namespace {

using Eigen::VectorXd;
using Clock = std::chrono::steady_clock;

constexpr double kEpsilon = std::numeric_limits<double>::epsilon();

// The paper's (and Ipopt's) default constants; their symbols in the comments.
constexpr double kOptimalityTolerance = 1e-6;     // epsilon_tol, on the scaled KKT error
constexpr double kMaxDualInfeasibility = 1.0;     // unscaled, at the solution
constexpr double kMaxComplementarity = 1e-4;      // unscaled, at the solution
constexpr double kBoundPush = 1e-2;               // kappa_1 = kappa_2: the start's distance from its bounds
constexpr double kMuMax = 1e5;
// The adaptive barrier update (Nocedal, Waechter and Waltz 2009, as Ipopt's adaptive strategy
// with its probing oracle and the KKT-error globalization): free while the error keeps falling.
constexpr std::size_t kFreeModeMemory = 4;
constexpr double kFreeModeDecrease = 0.9999;
constexpr double kMonotoneStartFactor = 0.8;     // mu on entering the monotone mode, of the average complementarity
constexpr double kBarrierToleranceFactor = 10.0;  // kappa_epsilon
constexpr double kTauMin = 0.99;                  // fraction to the boundary
constexpr double kMultiplierSafeguard = 1e10;     // kappa_Sigma
constexpr double kScalingThreshold = 100.0;       // s_max
constexpr double kMaxInitialMultiplier = 1e3;     // a least-squares estimate above this starts at 0
constexpr double kGammaTheta = 1e-5;              // filter margins
constexpr double kGammaPhi = 1e-8;
constexpr double kSwitchDelta = 1.0;              // switching condition: delta, s_theta, s_phi
constexpr double kSwitchSTheta = 1.1;
constexpr double kSwitchSPhi = 2.3;
constexpr double kArmijoEta = 1e-8;               // eta_phi
constexpr double kGammaAlpha = 0.05;              // the smallest step, as a share of its estimate
constexpr double kThetaMaxFactor = 1e4;
constexpr double kThetaMinFactor = 1e-4;
constexpr int kMaxCorrections = 4;                // second-order corrections per iteration, p_max
constexpr double kCorrectionDecrease = 0.99;      // kappa_soc: each must cut theta by this much
// Inertia correction: delta_w on the Hessian block until the KKT matrix has n positive and m
// negative pivots.
constexpr double kDeltaWFirst = 1e-4;
constexpr double kDeltaWMin = 1e-20;
constexpr double kDeltaWMax = 1e40;
constexpr double kDeltaWGrowFirst = 100.0;
constexpr double kDeltaWGrow = 8.0;
constexpr double kDeltaWShrink = 1.0 / 3.0;
// The factored KKT matrix is regularized, +kRegularization on the variables' diagonal and
// -kRegularization on the rows': quasi-definite, so that LDL^T without pivoting is stable in any
// ordering (the positions x, y have no curvature of their own: their pivots would be 0, and a
// 2 x 2 pivot with their motion row is what a pivoting solver would take). The pivots' growth is
// bounded by 1 / kRegularization; iterative refinement against the unregularized matrix removes
// what the regularization changes.
constexpr double kRegularization = 1e-7;
constexpr int kMaxRefinements = 8;
constexpr double kRefinementTolerance = 1e-12;    // on the residual, relative to the right-hand side

// `value` moved inside its bounds by a share of their magnitude and gap (Ipopt's bound_push and
// bound_frac), so that the barrier terms are finite at the start.
double pushed_inside(double value, double lower, double upper) {
  const bool has_lower = std::isfinite(lower);
  const bool has_upper = std::isfinite(upper);
  if (has_lower && has_upper) {
    const double p_lower = std::min(kBoundPush * std::max(1.0, std::abs(lower)), kBoundPush * (upper - lower));
    const double p_upper = std::min(kBoundPush * std::max(1.0, std::abs(upper)), kBoundPush * (upper - lower));
    return std::clamp(value, lower + p_lower, upper - p_upper);
  }
  if (has_lower) return std::max(value, lower + kBoundPush * std::max(1.0, std::abs(lower)));
  if (has_upper) return std::min(value, upper - kBoundPush * std::max(1.0, std::abs(upper)));
  return value;
}

}  // namespace

// The problem's structure, the iterate and the KKT system; sized per problem, the storage kept.
struct InteriorPointSmoothingSolver::Workspace {
  int n = 0;        // variables
  int m = 0;        // constraint rows
  int n_free = 0;   // variables that are not fixed by equal bounds
  VectorXd x_lower, x_upper, g_lower, g_upper;
  std::vector<int> free_index;      // per variable: its index among the free ones, -1 when fixed
  std::vector<char> x_has_lower, x_has_upper, equality, s_has_lower, s_has_upper;
  int bound_count = 0;              // finite bounds on free variables and slacks
  std::vector<int> jacobian_rows, jacobian_columns;
  std::vector<int> jacobian_slot, hessian_slot, diagonal_slot;  // into kkt's values; -1: a fixed variable's entry

  Eigen::SparseMatrix<double> kkt;  // lower triangle of [W + Sigma_x + delta_w, J^T; J, -D]
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Lower, Eigen::AMDOrdering<int>> ldlt;

  // The iterate: primal x and slacks s (inequality rows), multipliers y (rows), bound multipliers
  // z (variables) and v (slacks).
  VectorXd x, s, y, z_lower, z_upper, v_lower, v_upper;
  double f = 0.0;
  VectorXd gradient, g, jacobian, hessian, jacobian_t_y;
  // Newton directions: the step and a second-order correction of it.
  struct Direction {
    VectorXd dx, ds, dy, dz_lower, dz_upper, dv_lower, dv_upper;
  };
  Direction step, correction;
  VectorXd rows, corrected_rows, trial_rows;  // the rows' residuals: g - g_lower (equality) or g - s, and those a correction aims at
  VectorXd rhs, solution, residual;
  // A trial point of the line search.
  VectorXd x_trial, s_trial, g_trial;
  std::vector<std::pair<double, double>> filter;  // (theta, phi) pairs no trial may be dominated by

  void set_up(const SmoothingProblem& problem);
  [[nodiscard]] double sigma_x(int i) const;
  [[nodiscard]] double sigma_s(int r) const;
  void evaluate_derivatives(const SmoothingProblem& problem);
  [[nodiscard]] double barrier_objective(double f_at, const VectorXd& x_at, const VectorXd& s_at, double mu) const;  // phi
  struct Errors {
    double primal = 0.0;           // max-norm of the constraints' violation
    double dual = 0.0;             // max-norm of the Lagrangian's gradient
    double complementarity = 0.0;  // max-norm of the perturbed complementarity
    double scaled = 0.0;           // the paper's E_mu
  };
  [[nodiscard]] Errors errors(double mu) const;
  // The slack's dual equation's right-hand side, y + mu / (s - s_lower) - mu / (s_upper - s).
  [[nodiscard]] double slack_rhs(int r, double mu) const;
  // The barrier objective's derivative in free variable i: grad f - mu / (x - x_lower) + mu / (x_upper - x).
  [[nodiscard]] double barrier_gradient(int i, double mu) const;
  // The barrier objective's derivative along a direction.
  [[nodiscard]] double barrier_slope(double mu, const Direction& d) const;
  // The rows' residuals at (g_at, s_at) into `out`.
  void row_residuals(const VectorXd& g_at, const VectorXd& s_at, VectorXd& out) const;
  // The KKT matrix's values zeroed but for the Jacobian's (the part both factorizations share).
  void reset_kkt_values();
  // Assembles and factors the KKT matrix at the iterate; false when singular or of the wrong
  // inertia (the Hessian not positive definite on the constraints' null space).
  [[nodiscard]] bool factor(double delta_w);
  // The Newton direction of the factored system towards rows' residuals `target` (the iterate's
  // own for a step, a corrected one for a second-order correction).
  void direction(double mu, double delta_w, const VectorXd& target, Direction& d);
  // The average complementarity (distance to bound times multiplier) after a step of alpha
  // (primal) and alpha_dual along `d`, or at the iterate when `d` is null.
  [[nodiscard]] double average_complementarity(const Direction* d, double alpha, double alpha_dual) const;
  // rhs -> solution through the factored matrix, refined against the unregularized one.
  void solve_refined();
  // The largest primal and dual step lengths that keep a share (1 - tau) of every bound's distance.
  [[nodiscard]] std::pair<double, double> step_lengths(const Direction& d, double tau) const;
  // The multipliers that best satisfy the dual equations at the start (least squares), or 0 when
  // they come out large.
  void least_squares_multipliers();
};

void InteriorPointSmoothingSolver::Workspace::set_up(const SmoothingProblem& problem) {
  n = problem.variable_count();
  m = problem.constraint_count();
  x_lower.resize(n);
  x_upper.resize(n);
  g_lower.resize(m);
  g_upper.resize(m);
  problem.variable_bounds({x_lower.data(), static_cast<std::size_t>(n)}, {x_upper.data(), static_cast<std::size_t>(n)});
  problem.constraint_bounds({g_lower.data(), static_cast<std::size_t>(m)}, {g_upper.data(), static_cast<std::size_t>(m)});
  free_index.assign(static_cast<std::size_t>(n), -1);
  x_has_lower.assign(static_cast<std::size_t>(n), 0);
  x_has_upper.assign(static_cast<std::size_t>(n), 0);
  n_free = 0;
  bound_count = 0;
  for (int i = 0; i < n; ++i) {
    if (x_lower[i] == x_upper[i]) continue;
    free_index[static_cast<std::size_t>(i)] = n_free++;
    x_has_lower[static_cast<std::size_t>(i)] = std::isfinite(x_lower[i]) ? 1 : 0;
    x_has_upper[static_cast<std::size_t>(i)] = std::isfinite(x_upper[i]) ? 1 : 0;
    bound_count += x_has_lower[static_cast<std::size_t>(i)] + x_has_upper[static_cast<std::size_t>(i)];
  }
  equality.assign(static_cast<std::size_t>(m), 0);
  s_has_lower.assign(static_cast<std::size_t>(m), 0);
  s_has_upper.assign(static_cast<std::size_t>(m), 0);
  for (int r = 0; r < m; ++r) {
    if (g_lower[r] == g_upper[r]) {
      equality[static_cast<std::size_t>(r)] = 1;
      continue;
    }
    s_has_lower[static_cast<std::size_t>(r)] = std::isfinite(g_lower[r]) ? 1 : 0;
    s_has_upper[static_cast<std::size_t>(r)] = std::isfinite(g_upper[r]) ? 1 : 0;
    bound_count += s_has_lower[static_cast<std::size_t>(r)] + s_has_upper[static_cast<std::size_t>(r)];
  }

  // The KKT matrix's pattern: the Hessian's lower triangle and a diagonal on the free variables,
  // the Jacobian below them, a diagonal on the rows.
  const int nnz_j = problem.jacobian_nonzeros();
  const int nnz_h = problem.hessian_nonzeros();
  jacobian_rows.resize(static_cast<std::size_t>(nnz_j));
  jacobian_columns.resize(static_cast<std::size_t>(nnz_j));
  std::vector<int> hessian_rows(static_cast<std::size_t>(nnz_h));
  std::vector<int> hessian_columns(static_cast<std::size_t>(nnz_h));
  problem.jacobian_structure(jacobian_rows, jacobian_columns);
  problem.hessian_structure(hessian_rows, hessian_columns);
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(static_cast<std::size_t>(nnz_j + nnz_h + n_free + m));
  auto free_of = [&](int i) { return free_index[static_cast<std::size_t>(i)]; };
  for (int k = 0; k < nnz_h; ++k) {
    const int r = free_of(hessian_rows[static_cast<std::size_t>(k)]);
    const int c = free_of(hessian_columns[static_cast<std::size_t>(k)]);
    if (r >= 0 && c >= 0) triplets.emplace_back(std::max(r, c), std::min(r, c), 0.0);
  }
  for (int k = 0; k < nnz_j; ++k) {
    const int c = free_of(jacobian_columns[static_cast<std::size_t>(k)]);
    if (c >= 0) triplets.emplace_back(n_free + jacobian_rows[static_cast<std::size_t>(k)], c, 0.0);
  }
  for (int k = 0; k < n_free + m; ++k) triplets.emplace_back(k, k, 0.0);
  const int size = n_free + m;
  kkt.resize(size, size);
  kkt.setFromTriplets(triplets.begin(), triplets.end());
  kkt.makeCompressed();
  auto slot = [&](int row, int column) {
    const int* begin = kkt.innerIndexPtr() + kkt.outerIndexPtr()[column];
    const int* end = kkt.innerIndexPtr() + kkt.outerIndexPtr()[column + 1];
    return static_cast<int>(std::lower_bound(begin, end, row) - kkt.innerIndexPtr());
  };
  hessian_slot.resize(static_cast<std::size_t>(nnz_h));
  for (int k = 0; k < nnz_h; ++k) {
    const int r = free_of(hessian_rows[static_cast<std::size_t>(k)]);
    const int c = free_of(hessian_columns[static_cast<std::size_t>(k)]);
    hessian_slot[static_cast<std::size_t>(k)] = (r >= 0 && c >= 0) ? slot(std::max(r, c), std::min(r, c)) : -1;
  }
  jacobian_slot.resize(static_cast<std::size_t>(nnz_j));
  for (int k = 0; k < nnz_j; ++k) {
    const int c = free_of(jacobian_columns[static_cast<std::size_t>(k)]);
    jacobian_slot[static_cast<std::size_t>(k)] = c >= 0 ? slot(n_free + jacobian_rows[static_cast<std::size_t>(k)], c) : -1;
  }
  diagonal_slot.resize(static_cast<std::size_t>(size));
  for (int k = 0; k < size; ++k) diagonal_slot[static_cast<std::size_t>(k)] = slot(k, k);
  ldlt.analyzePattern(kkt);

  for (VectorXd* v : {&x, &z_lower, &z_upper, &gradient, &jacobian_t_y, &x_trial}) v->setZero(n);
  for (VectorXd* v : {&s, &y, &v_lower, &v_upper, &g, &s_trial, &g_trial, &rows, &corrected_rows, &trial_rows}) v->setZero(m);
  for (Direction* d : {&step, &correction}) {
    for (VectorXd* v : {&d->dx, &d->dz_lower, &d->dz_upper}) v->setZero(n);
    for (VectorXd* v : {&d->ds, &d->dy, &d->dv_lower, &d->dv_upper}) v->setZero(m);
  }
  for (VectorXd* v : {&rhs, &solution, &residual}) v->setZero(size);
  jacobian.setZero(nnz_j);
  hessian.setZero(nnz_h);
  filter.clear();
}

double InteriorPointSmoothingSolver::Workspace::sigma_x(int i) const {
  double sigma = 0.0;
  if (x_has_lower[static_cast<std::size_t>(i)]) sigma += z_lower[i] / (x[i] - x_lower[i]);
  if (x_has_upper[static_cast<std::size_t>(i)]) sigma += z_upper[i] / (x_upper[i] - x[i]);
  return sigma;
}

double InteriorPointSmoothingSolver::Workspace::sigma_s(int r) const {
  double sigma = 0.0;
  if (s_has_lower[static_cast<std::size_t>(r)]) sigma += v_lower[r] / (s[r] - g_lower[r]);
  if (s_has_upper[static_cast<std::size_t>(r)]) sigma += v_upper[r] / (g_upper[r] - s[r]);
  return sigma;
}

void InteriorPointSmoothingSolver::Workspace::evaluate_derivatives(const SmoothingProblem& problem) {
  const std::span<const double> at(x.data(), static_cast<std::size_t>(n));
  problem.objective_gradient(at, {gradient.data(), static_cast<std::size_t>(n)});
  problem.jacobian_values(at, {jacobian.data(), static_cast<std::size_t>(jacobian.size())});
  problem.hessian_values(at, 1.0, {y.data(), static_cast<std::size_t>(m)}, {hessian.data(), static_cast<std::size_t>(hessian.size())});
  jacobian_t_y.setZero();
  for (std::size_t k = 0; k < jacobian_rows.size(); ++k) jacobian_t_y[jacobian_columns[k]] += jacobian[static_cast<Eigen::Index>(k)] * y[jacobian_rows[k]];
}

double InteriorPointSmoothingSolver::Workspace::barrier_objective(double f_at, const VectorXd& x_at, const VectorXd& s_at, double mu) const {
  double logs = 0.0;
  for (int i = 0; i < n; ++i) {
    if (x_has_lower[static_cast<std::size_t>(i)]) logs += std::log(x_at[i] - x_lower[i]);
    if (x_has_upper[static_cast<std::size_t>(i)]) logs += std::log(x_upper[i] - x_at[i]);
  }
  for (int r = 0; r < m; ++r) {
    if (s_has_lower[static_cast<std::size_t>(r)]) logs += std::log(s_at[r] - g_lower[r]);
    if (s_has_upper[static_cast<std::size_t>(r)]) logs += std::log(g_upper[r] - s_at[r]);
  }
  return f_at - mu * logs;
}

InteriorPointSmoothingSolver::Workspace::Errors InteriorPointSmoothingSolver::Workspace::errors(double mu) const {
  Errors e;
  double multipliers = y.lpNorm<1>();
  double bound_multipliers = 0.0;
  for (int i = 0; i < n; ++i) {
    if (free_index[static_cast<std::size_t>(i)] < 0) continue;
    e.dual = std::max(e.dual, std::abs(gradient[i] + jacobian_t_y[i] - z_lower[i] + z_upper[i]));
    if (x_has_lower[static_cast<std::size_t>(i)]) e.complementarity = std::max(e.complementarity, std::abs((x[i] - x_lower[i]) * z_lower[i] - mu));
    if (x_has_upper[static_cast<std::size_t>(i)]) e.complementarity = std::max(e.complementarity, std::abs((x_upper[i] - x[i]) * z_upper[i] - mu));
    bound_multipliers += z_lower[i] + z_upper[i];
  }
  for (int r = 0; r < m; ++r) {
    if (equality[static_cast<std::size_t>(r)]) {
      e.primal = std::max(e.primal, std::abs(g[r] - g_lower[r]));
      continue;
    }
    e.primal = std::max(e.primal, std::abs(g[r] - s[r]));
    e.dual = std::max(e.dual, std::abs(-y[r] - v_lower[r] + v_upper[r]));
    if (s_has_lower[static_cast<std::size_t>(r)]) e.complementarity = std::max(e.complementarity, std::abs((s[r] - g_lower[r]) * v_lower[r] - mu));
    if (s_has_upper[static_cast<std::size_t>(r)]) e.complementarity = std::max(e.complementarity, std::abs((g_upper[r] - s[r]) * v_upper[r] - mu));
    bound_multipliers += v_lower[r] + v_upper[r];
  }
  // The paper's scaling: large multipliers (a degenerate solution) should not hold up convergence.
  const double s_d = std::max(kScalingThreshold, (multipliers + bound_multipliers) / std::max(1, m + bound_count)) / kScalingThreshold;
  const double s_c = std::max(kScalingThreshold, bound_multipliers / std::max(1, bound_count)) / kScalingThreshold;
  e.scaled = std::max({e.dual / s_d, e.primal, e.complementarity / s_c});
  return e;
}

void InteriorPointSmoothingSolver::Workspace::reset_kkt_values() {
  double* values = kkt.valuePtr();
  std::fill(values, values + kkt.nonZeros(), 0.0);
  for (std::size_t k = 0; k < jacobian_slot.size(); ++k) {
    if (jacobian_slot[k] >= 0) values[jacobian_slot[k]] += jacobian[static_cast<Eigen::Index>(k)];
  }
}

bool InteriorPointSmoothingSolver::Workspace::factor(double delta_w) {
  reset_kkt_values();
  double* values = kkt.valuePtr();
  for (std::size_t k = 0; k < hessian_slot.size(); ++k) {
    if (hessian_slot[k] >= 0) values[hessian_slot[k]] += hessian[static_cast<Eigen::Index>(k)];
  }
  for (int i = 0; i < n; ++i) {
    const int a = free_index[static_cast<std::size_t>(i)];
    if (a >= 0) values[diagonal_slot[static_cast<std::size_t>(a)]] += sigma_x(i) + delta_w + kRegularization;
  }
  for (int r = 0; r < m; ++r) {
    values[diagonal_slot[static_cast<std::size_t>(n_free + r)]] -= (equality[static_cast<std::size_t>(r)] ? 0.0 : 1.0 / (sigma_s(r) + delta_w)) + kRegularization;
  }
  ldlt.factorize(kkt);
  if (ldlt.info() != Eigen::Success) return false;
  // The inertia: as many positive pivots as free variables, negative ones as rows.
  const VectorXd& d = ldlt.vectorD();
  int positive = 0;
  for (Eigen::Index k = 0; k < d.size(); ++k) {
    if (!std::isfinite(d[k]) || d[k] == 0.0) return false;
    positive += d[k] > 0.0 ? 1 : 0;
  }
  return positive == n_free;
}

void InteriorPointSmoothingSolver::Workspace::row_residuals(const VectorXd& g_at, const VectorXd& s_at, VectorXd& out) const {
  for (int r = 0; r < m; ++r) out[r] = g_at[r] - (equality[static_cast<std::size_t>(r)] ? g_lower[r] : s_at[r]);
}

void InteriorPointSmoothingSolver::Workspace::direction(double mu, double delta_w, const VectorXd& target, Direction& d) {
  // The right-hand side of the reduced system: the barrier problem's Lagrangian gradient and the
  // rows' residuals, the slacks' equations folded into their rows.
  for (int i = 0; i < n; ++i) {
    const int a = free_index[static_cast<std::size_t>(i)];
    if (a < 0) continue;
    rhs[a] = -(barrier_gradient(i, mu) + jacobian_t_y[i]);
  }
  for (int r = 0; r < m; ++r) {
    rhs[n_free + r] = -target[r] + (equality[static_cast<std::size_t>(r)] ? 0.0 : slack_rhs(r, mu) / (sigma_s(r) + delta_w));
  }
  solve_refined();

  for (int i = 0; i < n; ++i) {
    const int a = free_index[static_cast<std::size_t>(i)];
    d.dx[i] = a >= 0 ? solution[a] : 0.0;
    d.dz_lower[i] = x_has_lower[static_cast<std::size_t>(i)] ? mu / (x[i] - x_lower[i]) - z_lower[i] - z_lower[i] / (x[i] - x_lower[i]) * d.dx[i] : 0.0;
    d.dz_upper[i] = x_has_upper[static_cast<std::size_t>(i)] ? mu / (x_upper[i] - x[i]) - z_upper[i] + z_upper[i] / (x_upper[i] - x[i]) * d.dx[i] : 0.0;
  }
  for (int r = 0; r < m; ++r) {
    d.dy[r] = solution[n_free + r];
    if (equality[static_cast<std::size_t>(r)]) {
      d.ds[r] = d.dv_lower[r] = d.dv_upper[r] = 0.0;
      continue;
    }
    d.ds[r] = (slack_rhs(r, mu) + d.dy[r]) / (sigma_s(r) + delta_w);
    d.dv_lower[r] = s_has_lower[static_cast<std::size_t>(r)] ? mu / (s[r] - g_lower[r]) - v_lower[r] - v_lower[r] / (s[r] - g_lower[r]) * d.ds[r] : 0.0;
    d.dv_upper[r] = s_has_upper[static_cast<std::size_t>(r)] ? mu / (g_upper[r] - s[r]) - v_upper[r] + v_upper[r] / (g_upper[r] - s[r]) * d.ds[r] : 0.0;
  }
}

double InteriorPointSmoothingSolver::Workspace::average_complementarity(const Direction* d, double alpha, double alpha_dual) const {
  if (bound_count == 0) return 0.0;
  auto moved = [&](const VectorXd& value, const VectorXd Direction::*change, int k, double a) {
    return value[k] + (d != nullptr ? a * (d->*change)[k] : 0.0);
  };
  double sum = 0.0;
  for (int i = 0; i < n; ++i) {
    const double xi = moved(x, &Direction::dx, i, alpha);
    if (x_has_lower[static_cast<std::size_t>(i)]) sum += (xi - x_lower[i]) * moved(z_lower, &Direction::dz_lower, i, alpha_dual);
    if (x_has_upper[static_cast<std::size_t>(i)]) sum += (x_upper[i] - xi) * moved(z_upper, &Direction::dz_upper, i, alpha_dual);
  }
  for (int r = 0; r < m; ++r) {
    const double sr = moved(s, &Direction::ds, r, alpha);
    if (s_has_lower[static_cast<std::size_t>(r)]) sum += (sr - g_lower[r]) * moved(v_lower, &Direction::dv_lower, r, alpha_dual);
    if (s_has_upper[static_cast<std::size_t>(r)]) sum += (g_upper[r] - sr) * moved(v_upper, &Direction::dv_upper, r, alpha_dual);
  }
  return sum / bound_count;
}

void InteriorPointSmoothingSolver::Workspace::solve_refined() {
  solution = ldlt.solve(rhs);
  const double target = kRefinementTolerance * std::max(1.0, rhs.lpNorm<Eigen::Infinity>());
  double last = std::numeric_limits<double>::infinity();
  for (int k = 0; k < kMaxRefinements; ++k) {
    // The residual of the unregularized system: the factored matrix's product, the
    // regularization taken back out.
    residual.noalias() = rhs - kkt.selfadjointView<Eigen::Lower>() * solution;
    residual.head(n_free) += kRegularization * solution.head(n_free);
    residual.tail(m) -= kRegularization * solution.tail(m);
    const double size = residual.lpNorm<Eigen::Infinity>();
    if (size <= target || size >= last) break;
    last = size;
    solution += ldlt.solve(residual);
  }
}

std::pair<double, double> InteriorPointSmoothingSolver::Workspace::step_lengths(const Direction& d, double tau) const {
  double primal = 1.0;
  double dual = 1.0;
  auto limit = [&](double& alpha, double distance, double change) {
    if (change < 0.0) alpha = std::min(alpha, -tau * distance / change);
  };
  for (int i = 0; i < n; ++i) {
    if (x_has_lower[static_cast<std::size_t>(i)]) {
      limit(primal, x[i] - x_lower[i], d.dx[i]);
      limit(dual, z_lower[i], d.dz_lower[i]);
    }
    if (x_has_upper[static_cast<std::size_t>(i)]) {
      limit(primal, x_upper[i] - x[i], -d.dx[i]);
      limit(dual, z_upper[i], d.dz_upper[i]);
    }
  }
  for (int r = 0; r < m; ++r) {
    if (s_has_lower[static_cast<std::size_t>(r)]) {
      limit(primal, s[r] - g_lower[r], d.ds[r]);
      limit(dual, v_lower[r], d.dv_lower[r]);
    }
    if (s_has_upper[static_cast<std::size_t>(r)]) {
      limit(primal, g_upper[r] - s[r], -d.ds[r]);
      limit(dual, v_upper[r], d.dv_upper[r]);
    }
  }
  return {primal, dual};
}

double InteriorPointSmoothingSolver::Workspace::slack_rhs(int r, double mu) const {
  double value = y[r];
  if (s_has_lower[static_cast<std::size_t>(r)]) value += mu / (s[r] - g_lower[r]);
  if (s_has_upper[static_cast<std::size_t>(r)]) value -= mu / (g_upper[r] - s[r]);
  return value;
}

double InteriorPointSmoothingSolver::Workspace::barrier_gradient(int i, double mu) const {
  double value = gradient[i];
  if (x_has_lower[static_cast<std::size_t>(i)]) value -= mu / (x[i] - x_lower[i]);
  if (x_has_upper[static_cast<std::size_t>(i)]) value += mu / (x_upper[i] - x[i]);
  return value;
}

double InteriorPointSmoothingSolver::Workspace::barrier_slope(double mu, const Direction& d) const {
  double slope = 0.0;
  for (int i = 0; i < n; ++i) {
    if (free_index[static_cast<std::size_t>(i)] >= 0) slope += barrier_gradient(i, mu) * d.dx[i];
  }
  for (int r = 0; r < m; ++r) {
    double barrier_gradient = 0.0;
    if (s_has_lower[static_cast<std::size_t>(r)]) barrier_gradient -= mu / (s[r] - g_lower[r]);
    if (s_has_upper[static_cast<std::size_t>(r)]) barrier_gradient += mu / (g_upper[r] - s[r]);
    slope += barrier_gradient * d.ds[r];
  }
  return slope;
}

void InteriorPointSmoothingSolver::Workspace::least_squares_multipliers() {
  // [I J^T; J -D] [w; y] = [-(grad f - z_lower + z_upper); v_lower - v_upper], the slacks' rows
  // with D = 1 (their dual equation -y - v_lower + v_upper = 0 folded in).
  reset_kkt_values();
  double* values = kkt.valuePtr();
  for (int a = 0; a < n_free; ++a) values[diagonal_slot[static_cast<std::size_t>(a)]] = 1.0;
  for (int r = 0; r < m; ++r) values[diagonal_slot[static_cast<std::size_t>(n_free + r)]] = equality[static_cast<std::size_t>(r)] ? -kRegularization : -1.0;
  ldlt.factorize(kkt);
  y.setZero();
  if (ldlt.info() != Eigen::Success) return;
  for (int i = 0; i < n; ++i) {
    const int a = free_index[static_cast<std::size_t>(i)];
    if (a >= 0) rhs[a] = -(gradient[i] - z_lower[i] + z_upper[i]);
  }
  for (int r = 0; r < m; ++r) rhs[n_free + r] = equality[static_cast<std::size_t>(r)] ? 0.0 : v_lower[r] - v_upper[r];
  solution = ldlt.solve(rhs);
  y = solution.tail(m);
  if (!y.allFinite() || y.lpNorm<Eigen::Infinity>() > kMaxInitialMultiplier) y.setZero();
}

InteriorPointSmoothingSolver::InteriorPointSmoothingSolver(int max_iterations, double tolerance)
    : max_iterations_(max_iterations), tolerance_(tolerance), workspace_(std::make_unique<Workspace>()) {}

InteriorPointSmoothingSolver::~InteriorPointSmoothingSolver() = default;
InteriorPointSmoothingSolver::InteriorPointSmoothingSolver(InteriorPointSmoothingSolver&&) noexcept = default;
InteriorPointSmoothingSolver& InteriorPointSmoothingSolver::operator=(InteriorPointSmoothingSolver&&) noexcept = default;

SmoothingSolve InteriorPointSmoothingSolver::solve(const SmoothingProblem& problem, Clock::time_point deadline) {
  Workspace& w = *workspace_;
  w.set_up(problem);
  const auto n = static_cast<std::size_t>(w.n);
  const auto m = static_cast<std::size_t>(w.m);
  SmoothingSolve result;
  auto finish = [&](SmoothingSolve::Outcome outcome, std::string message, int iterations) {
    result.outcome = outcome;
    result.message = std::move(message);
    result.iterations = iterations;
    result.x.assign(w.x.data(), w.x.data() + w.n);
    return result;
  };
  auto evaluate = [&](const VectorXd& x, VectorXd& g) {
    problem.constraints({x.data(), n}, {g.data(), m});
    return problem.objective({x.data(), n});
  };

  // The start: the problem's initial point moved inside its bounds, the slacks at the rows'
  // values moved inside theirs, bound multipliers 1, the rows' multipliers by least squares.
  problem.initial_point({w.x.data(), n});
  for (int i = 0; i < w.n; ++i) w.x[i] = w.free_index[static_cast<std::size_t>(i)] < 0 ? w.x_lower[i] : pushed_inside(w.x[i], w.x_lower[i], w.x_upper[i]);
  w.f = evaluate(w.x, w.g);
  if (!std::isfinite(w.f) || !w.g.allFinite()) return finish(SmoothingSolve::Outcome::kFailed, "the objective or a constraint is not finite at the start", 0);
  for (int r = 0; r < w.m; ++r) w.s[r] = w.equality[static_cast<std::size_t>(r)] ? 0.0 : pushed_inside(w.g[r], w.g_lower[r], w.g_upper[r]);
  for (int i = 0; i < w.n; ++i) {
    w.z_lower[i] = w.x_has_lower[static_cast<std::size_t>(i)] ? 1.0 : 0.0;
    w.z_upper[i] = w.x_has_upper[static_cast<std::size_t>(i)] ? 1.0 : 0.0;
  }
  for (int r = 0; r < w.m; ++r) {
    w.v_lower[r] = w.s_has_lower[static_cast<std::size_t>(r)] ? 1.0 : 0.0;
    w.v_upper[r] = w.s_has_upper[static_cast<std::size_t>(r)] ? 1.0 : 0.0;
  }
  w.y.setZero();
  w.evaluate_derivatives(problem);
  w.least_squares_multipliers();
  w.evaluate_derivatives(problem);

  const double mu_min = kOptimalityTolerance / (kBarrierToleranceFactor + 1.0);
  bool free_mode = true;                // mu by the probing oracle, else fixed until its barrier problem is solved
  double mu = 0.0;                      // set by the oracle in the first iteration
  double tau = kTauMin;
  std::vector<double> recent_errors;    // the KKT errors of the free mode's iterates
  w.row_residuals(w.g, w.s, w.rows);
  const double theta_start = w.rows.lpNorm<1>();
  const double theta_max = kThetaMaxFactor * std::max(1.0, theta_start);
  const double theta_min = kThetaMinFactor * std::max(1.0, theta_start);
  double last_delta_w = 0.0;
  for (int iteration = 0;; ++iteration) {
    const Workspace::Errors e = w.errors(0.0);
    if (e.scaled <= kOptimalityTolerance && e.primal <= tolerance_ && e.dual <= kMaxDualInfeasibility && e.complementarity <= kMaxComplementarity) {
      return finish(SmoothingSolve::Outcome::kSolved, "solved", iteration);
    }
    if (iteration >= max_iterations_) return finish(SmoothingSolve::Outcome::kBudgetSpent, "maximum iterations exceeded", iteration);
    if (Clock::now() >= deadline) return finish(SmoothingSolve::Outcome::kBudgetSpent, "time budget spent", iteration);
    if (free_mode && iteration > 0) {
      // The free mode lasts while the KKT error falls: below the largest of the last few.
      const bool progress = recent_errors.size() < kFreeModeMemory ||
                            e.scaled <= kFreeModeDecrease * *std::max_element(recent_errors.end() - kFreeModeMemory, recent_errors.end());
      recent_errors.push_back(e.scaled);
      if (!progress) {
        free_mode = false;
        mu = std::max(mu_min, kMonotoneStartFactor * w.average_complementarity(nullptr, 0.0, 0.0));
        tau = std::max(kTauMin, 1.0 - mu);
        w.filter.clear();
      }
    }
    if (!free_mode && w.errors(mu).scaled <= kBarrierToleranceFactor * mu) {
      // The monotone mode's barrier problem is solved well enough: mu from the oracle again.
      free_mode = true;
      recent_errors.clear();
    }

    // The Newton direction, the Hessian block shifted until the KKT matrix has the right inertia.
    double delta_w = 0.0;
    if (!w.factor(0.0)) {
      delta_w = last_delta_w == 0.0 ? kDeltaWFirst : std::max(kDeltaWMin, kDeltaWShrink * last_delta_w);
      const double grow = last_delta_w == 0.0 ? kDeltaWGrowFirst : kDeltaWGrow;
      while (!w.factor(delta_w)) {
        delta_w *= grow;
        if (delta_w > kDeltaWMax) return finish(SmoothingSolve::Outcome::kFailed, "the KKT matrix stays singular", iteration);
      }
      last_delta_w = delta_w;
    }
    w.row_residuals(w.g, w.s, w.rows);
    if (free_mode) {
      // Mehrotra's probing: mu from how far an affine-scaling step (mu = 0) would cut the
      // average complementarity.
      w.direction(0.0, delta_w, w.rows, w.correction);
      const auto [alpha_affine, alpha_affine_dual] = w.step_lengths(w.correction, 1.0);
      const double average = w.average_complementarity(nullptr, 0.0, 0.0);
      const double affine = w.average_complementarity(&w.correction, alpha_affine, alpha_affine_dual);
      mu = average > 0.0 ? std::clamp(std::pow(affine / average, 3.0) * average, mu_min, kMuMax) : mu_min;
      tau = std::max(kTauMin, 1.0 - mu);
      w.filter.clear();
    }
    w.direction(mu, delta_w, w.rows, w.step);
    const auto [alpha_max, alpha_dual_max] = w.step_lengths(w.step, tau);

    // The filter line search on (theta, phi): the rows' infeasibility and the barrier objective.
    const double theta = w.rows.lpNorm<1>();
    const double phi = w.barrier_objective(w.f, w.x, w.s, mu);
    const double slope = w.barrier_slope(mu, w.step);
    const double roundoff = 10.0 * kEpsilon * std::abs(phi);
    double largest_change = 0.0;
    for (int i = 0; i < w.n; ++i) largest_change = std::max(largest_change, std::abs(w.step.dx[i]) / (1.0 + std::abs(w.x[i])));
    const bool tiny_step = largest_change < 10.0 * kEpsilon;
    double alpha_min = kGammaAlpha * kGammaTheta;
    if (slope < 0.0) {
      alpha_min = std::min(kGammaTheta, kGammaPhi * theta / -slope);
      if (theta <= theta_min) alpha_min = std::min(alpha_min, kSwitchDelta * std::pow(theta, kSwitchSTheta) / std::pow(-slope, kSwitchSPhi));
      alpha_min *= kGammaAlpha;
    }
    // Whether the trial point (x_trial, s_trial) is acceptable after a step of `alpha` along the
    // step direction: sufficient decrease in theta or phi against the filter, or Armijo on phi
    // where the step is mostly optimising (the switching condition).
    bool armijo_step = false;
    double f_trial = 0.0;
    auto acceptable = [&](double alpha) {
      f_trial = evaluate(w.x_trial, w.g_trial);
      if (!std::isfinite(f_trial) || !w.g_trial.allFinite()) return false;
      w.row_residuals(w.g_trial, w.s_trial, w.trial_rows);
      if (tiny_step) return true;
      const double theta_trial = w.trial_rows.lpNorm<1>();
      const double phi_trial = w.barrier_objective(f_trial, w.x_trial, w.s_trial, mu);
      if (theta_trial > theta_max) return false;
      for (const auto& [theta_f, phi_f] : w.filter) {
        if (theta_trial >= theta_f && phi_trial >= phi_f) return false;
      }
      const bool switching = slope < 0.0 && alpha * std::pow(-slope, kSwitchSPhi) > kSwitchDelta * std::pow(theta, kSwitchSTheta);
      if (theta <= theta_min && switching) {
        armijo_step = phi_trial <= phi + kArmijoEta * alpha * slope + roundoff;
        return armijo_step;
      }
      armijo_step = false;
      return theta_trial <= (1.0 - kGammaTheta) * theta || phi_trial <= phi - kGammaPhi * theta + roundoff;
    };
    const Workspace::Direction* taken = &w.step;
    double alpha = alpha_max;
    double alpha_dual = alpha_dual_max;
    w.x_trial = w.x + alpha * w.step.dx;
    w.s_trial = w.s + alpha * w.step.ds;
    bool accepted = acceptable(alpha);
    if (!accepted && std::isfinite(f_trial) && w.g_trial.allFinite() && w.trial_rows.lpNorm<1>() >= theta) {
      // Second-order corrections of the full step (the Maratos effect: curved constraints reject a
      // step that is good): aim at the rows' residuals the step would leave.
      double theta_corrected = w.trial_rows.lpNorm<1>();
      w.corrected_rows = w.trial_rows + alpha_max * w.rows;
      for (int p = 0; p < kMaxCorrections; ++p) {
        w.direction(mu, delta_w, w.corrected_rows, w.correction);
        const auto [alpha_c, alpha_c_dual] = w.step_lengths(w.correction, tau);
        w.x_trial = w.x + alpha_c * w.correction.dx;
        w.s_trial = w.s + alpha_c * w.correction.ds;
        if (acceptable(alpha_max)) {
          accepted = true;
          taken = &w.correction;
          alpha = alpha_c;
          alpha_dual = alpha_c_dual;
          break;
        }
        if (!std::isfinite(f_trial) || !w.g_trial.allFinite()) break;
        const double theta_before = theta_corrected;
        theta_corrected = w.trial_rows.lpNorm<1>();
        if (theta_corrected > kCorrectionDecrease * theta_before) break;
        w.corrected_rows = alpha_c * w.corrected_rows + w.trial_rows;
      }
      alpha = accepted ? alpha : alpha_max;
    }
    while (!accepted) {
      alpha *= 0.5;
      if (alpha < alpha_min) {
        return finish(SmoothingSolve::Outcome::kFailed, "the line search found no acceptable step (this solver has no restoration phase)", iteration);
      }
      w.x_trial = w.x + alpha * w.step.dx;
      w.s_trial = w.s + alpha * w.step.ds;
      accepted = acceptable(alpha);
    }
    if (!armijo_step && !tiny_step) w.filter.emplace_back((1.0 - kGammaTheta) * theta, phi - kGammaPhi * theta);

    // The step, and the bound multipliers kept within a factor kappa_Sigma of mu / distance.
    w.x.swap(w.x_trial);
    w.s.swap(w.s_trial);
    w.g.swap(w.g_trial);
    w.f = f_trial;
    w.y += alpha * taken->dy;
    auto safeguard = [&](double multiplier, double distance) {
      return std::clamp(multiplier, mu / (kMultiplierSafeguard * distance), kMultiplierSafeguard * mu / distance);
    };
    for (int i = 0; i < w.n; ++i) {
      if (w.x_has_lower[static_cast<std::size_t>(i)]) w.z_lower[i] = safeguard(w.z_lower[i] + alpha_dual * taken->dz_lower[i], w.x[i] - w.x_lower[i]);
      if (w.x_has_upper[static_cast<std::size_t>(i)]) w.z_upper[i] = safeguard(w.z_upper[i] + alpha_dual * taken->dz_upper[i], w.x_upper[i] - w.x[i]);
    }
    for (int r = 0; r < w.m; ++r) {
      if (w.s_has_lower[static_cast<std::size_t>(r)]) w.v_lower[r] = safeguard(w.v_lower[r] + alpha_dual * taken->dv_lower[r], w.s[r] - w.g_lower[r]);
      if (w.s_has_upper[static_cast<std::size_t>(r)]) w.v_upper[r] = safeguard(w.v_upper[r] + alpha_dual * taken->dv_upper[r], w.g_upper[r] - w.s[r]);
    }
    w.evaluate_derivatives(problem);
  }
}

}  // namespace apple::nav::detail
