// The peers of hqp_peers.hpp. qpmad and LexLS are header-only on Eigen; this is the only file that
// includes them.

#include "hqp_peers.hpp"

#include <Eigen/Cholesky>
#include <lexls/lexlsi.h>
#include <qpmad/solver.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <tuple>
#include <utility>
#include <vector>

#include "apple/hqp/solver.hpp"

namespace apple::bench {
namespace {

using hqp::kInf;

bool is_equality(double lb, double ub) { return lb == ub; }

/// Valid, and within the sizes the adapter was built for.
bool fits(const hqp::Stack& stack, int max_n, int max_rows, int max_levels) {
  return hqp::validate(stack, max_n, max_rows, max_levels).reason == hqp::BadInputReason::kNone;
}

// ---------------------------------------------------------------------------------------------
// qpmad: the cascade of docs/hqp.md, one QP per level.

// The values below were chosen against hqp::solve on 4,808 stacks: 4,000 random ones (4 to 30
// variables, 1 to 4 levels, every row type, infeasible and rank-deficient levels) and the 808 of
// apple/testing/random_stacks.hpp (its four families at n = 8, 14, 20, 30, 50 each, and 8 MPC).
//
// qpmad needs a positive definite Hessian, and a level's objective is only semidefinite in x
// (eliminating the equalities' slacks does not change that): the slack levels add eps |x|^2. The
// regularised level meets its rows only to about eps |x| / sigma^2 (sigma the smallest singular
// value of its equalities), a bias the frozen intervals carry down; and the Hessian's condition
// grows like |A|^2 / eps, which is where qpmad breaks down ("Non-negative step lengths expected",
// the ill-conditioning its README's FAQ points to, or a falsely infeasible QP). Failed / differing
// by more than 1e-6 in x, of 4,808: eps = 1e-9: 7 / 75; 1e-10: 16 / 43; 1e-11: 48 / 29;
// 1e-12: 121 / 23. The differences scale with eps: they are the bias, not a wrong active set.
constexpr double kSlackRegularisation = 1e-10;
// A frozen row's interval is widened to the value the row reached plus a margin: this times the
// rounding scale of the value (sum |a_ij x_j|, at least 1). A QP's solution may violate each of
// its constraints by qpmad's feasibility tolerance (1e-12, absolute) and by rounding, so the frozen
// rows must leave a lower level that much room, or their many nearly dependent active rows make
// its QP falsely infeasible. Failed / differing: a scaled 1e-12: 121 / 18; an absolute 1e-10:
// 61 / 19; a scaled 1e-10: 16 / 43; a scaled 1e-9: 15 / 127.
constexpr double kFreezeMargin = 1e-10;
constexpr int kMaxQpIterations = 1000;  // per QP; the QPs here take tens

int count_inequalities(const hqp::Level& level) {
  int count = 0;
  for (int i = 0; i < level.general_rows(); ++i) count += is_equality(level.lb[i], level.ub[i]) ? 0 : 1;
  for (int k = 0; k < level.bound_rows(); ++k) count += is_equality(level.bound_lb[k], level.bound_ub[k]) ? 0 : 1;
  return count;
}

/// [lb, ub] widened to include `value`, the row's value at the optimum of its level, whose
/// rounding is of the order of `scale`: the row's slack is frozen (docs/hqp.md: the optimal slacks
/// are unique, so a lower level cannot move it).
std::pair<double, double> widened(double lb, double ub, double value, double scale) {
  const double margin = kFreezeMargin * std::max(1.0, scale);
  return {value < lb ? value - margin : lb, value > ub ? value + margin : ub};
}

/// The rows of the finished levels with their widened intervals.
struct FrozenRows {
  Eigen::MatrixXd A;        // general rows, (max_levels * max_rows) x max_n
  Eigen::VectorXd lb, ub;
  int rows = 0;
  Eigen::VectorXd x_lb, x_ub;  // bound rows: per variable, the intersection of their intervals
  bool has_bounds = false;     // x_lb, x_ub hold at least one bound row

  FrozenRows(int max_n, int max_rows, int max_levels)
      : A(max_levels * max_rows, max_n), lb(max_levels * max_rows), ub(max_levels * max_rows),
        x_lb(max_n), x_ub(max_n) {}

  void clear() {
    rows = 0;
    x_lb.setConstant(-kInf);
    x_ub.setConstant(kInf);
    has_bounds = false;
  }

  void freeze(const hqp::Level& level, const Eigen::Ref<const Eigen::VectorXd>& x) {
    const Eigen::Index n = x.size();
    for (int i = 0; i < level.general_rows(); ++i, ++rows) {
      A.row(rows).head(n) = level.A.row(i);
      std::tie(lb[rows], ub[rows]) = widened(level.lb[i], level.ub[i], level.A.row(i).dot(x),
                                             level.A.row(i).cwiseAbs().dot(x.cwiseAbs()));
    }
    // Several bound rows on one variable must all hold: intersecting them is exact, and the
    // intersection is not empty (it holds x).
    for (int k = 0; k < level.bound_rows(); ++k) {
      const int j = level.bound_variable[k];
      const auto [lower, upper] = widened(level.bound_lb[k], level.bound_ub[k], x[j], std::abs(x[j]));
      x_lb[j] = std::max(x_lb[j], lower);
      x_ub[j] = std::min(x_ub[j], upper);
      has_bounds = true;
    }
  }
};

/// One QP of the cascade over y, and everything it reads and writes, sized for the largest. The
/// solver keeps its own buffers at the sizes of the last problem it solved, so one LevelQp per
/// level depth allocates only when that level's shape changes: never in steady state.
/// (qpmad's reserve() would not help: solve() resizes its buffers to the problem at hand.)
struct LevelQp {
  qpmad::Solver solver;
  Eigen::MatrixXd factor;  // (N x N) inverse Cholesky factor of the Hessian, upper triangle
  Eigen::MatrixXd normal;  // (n x n) scratch: the x block of the Hessian, then its Cholesky factor
  Eigen::VectorXd h;       // (N) linear term of the objective 1/2 y'Hy + h'y
  Eigen::VectorXd lb, ub;  // (N) simple bounds on y
  Eigen::MatrixXd A;       // (rows x N) general constraints A_lb <= A y <= A_ub
  Eigen::VectorXd A_lb, A_ub;
  Eigen::VectorXd y;       // (N) the solution
  int variables = 0;       // the sizes of the current problem
  int constraints = 0;
  bool bounded = false;    // whether to pass the simple bounds

  LevelQp(int max_variables, int max_n, int max_constraints)
      : factor(max_variables, max_variables), normal(max_n, max_n), h(max_variables), lb(max_variables),
        ub(max_variables), A(max_constraints, max_variables), A_lb(max_constraints), A_ub(max_constraints),
        y(max_variables) {}

  bool run(const qpmad::SolverParameters& parameters) {
    const Eigen::Index simple = bounded ? variables : 0;
    Eigen::Ref<Eigen::VectorXd> primal = y.head(variables);
    Eigen::Ref<Eigen::MatrixXd> hessian = factor.topLeftCorner(variables, variables);
    try {
      return solver.solve(primal, hessian, h.head(variables), lb.head(simple), ub.head(simple),
                          A.topLeftCorner(constraints, variables), A_lb.head(constraints),
                          A_ub.head(constraints), parameters) == qpmad::Solver::OK;
    } catch (const std::exception&) {  // qpmad reports infeasibility and failures by exceptions
      return false;
    }
  }

  /// Appends the frozen rows (zero on the slacks) to the general constraints, and makes the
  /// frozen bound rows simple bounds on x (the slacks are free).
  void add_frozen(const FrozenRows& frozen, Eigen::Index n) {
    const Eigen::Index slacks = variables - n;
    for (int k = 0; k < frozen.rows; ++k, ++constraints) {
      A.row(constraints).head(n) = frozen.A.row(k).head(n);
      A.row(constraints).segment(n, slacks).setZero();
      A_lb[constraints] = frozen.lb[k];
      A_ub[constraints] = frozen.ub[k];
    }
    bounded = frozen.has_bounds;
    if (bounded) {
      lb.head(n) = frozen.x_lb.head(n);
      ub.head(n) = frozen.x_ub.head(n);
      lb.segment(n, slacks).setConstant(-kInf);
      ub.segment(n, slacks).setConstant(kInf);
    }
  }
};

/// Level p's objective over y = (x, w): |E x - e|^2 + eps |x|^2 + |w|^2, E x = e the level's
/// equalities, whose slacks are eliminated (w_i = a_i x - e_i needs neither a variable nor a
/// constraint), w the slacks of its inequalities. The Hessian is blockdiag(E'E + eps I, I); qpmad
/// is given its inverse Cholesky factor blockdiag(L^-T, I) (HESSIAN_INVERTED_CHOLESKY_FACTOR), so
/// it neither factors nor inverts the (identity) slack block. The 1/2 of qpmad's objective scales
/// both terms alike.
bool set_slack_objective(const hqp::Level& level, Eigen::Index n, LevelQp& qp) {
  auto normal = qp.normal.topLeftCorner(n, n);
  normal.setZero();
  normal.diagonal().setConstant(kSlackRegularisation);
  qp.h.head(qp.variables).setZero();
  for (int i = 0; i < level.general_rows(); ++i) {
    if (!is_equality(level.lb[i], level.ub[i])) continue;
    normal.selfadjointView<Eigen::Lower>().rankUpdate(level.A.row(i).transpose());
    qp.h.head(n) -= level.lb[i] * level.A.row(i).transpose();
  }
  for (int k = 0; k < level.bound_rows(); ++k) {
    if (!is_equality(level.bound_lb[k], level.bound_ub[k])) continue;
    const int j = level.bound_variable[k];
    normal(j, j) += 1.0;
    qp.h[j] -= level.bound_lb[k];
  }
  Eigen::Ref<Eigen::MatrixXd> in_place = normal;
  const Eigen::LLT<Eigen::Ref<Eigen::MatrixXd>, Eigen::Lower> llt(in_place);
  if (llt.info() != Eigen::Success) return false;
  auto factor = qp.factor.topLeftCorner(qp.variables, qp.variables);
  factor.setIdentity();
  llt.matrixU().solveInPlace(factor.topLeftCorner(n, n));  // L^T U = I: U = L^-T
  return true;
}

/// Level p's constraints: lb_i <= a_i x - w_i <= ub_i for each of its inequalities (bound rows
/// too, as the general rows x_j - w_i), then the frozen rows of the levels above.
void set_slack_constraints(const hqp::Level& level, Eigen::Index n, const FrozenRows& frozen, LevelQp& qp) {
  qp.constraints = 0;
  Eigen::Index slack = n;
  auto add_row = [&](double lower, double upper) -> auto {
    auto row = qp.A.row(qp.constraints).head(qp.variables);
    row.setZero();
    row[slack++] = -1.0;
    qp.A_lb[qp.constraints] = lower;
    qp.A_ub[qp.constraints++] = upper;
    return row;
  };
  for (int i = 0; i < level.general_rows(); ++i) {
    if (!is_equality(level.lb[i], level.ub[i])) add_row(level.lb[i], level.ub[i]).head(n) = level.A.row(i);
  }
  for (int k = 0; k < level.bound_rows(); ++k) {
    if (!is_equality(level.bound_lb[k], level.bound_ub[k])) {
      add_row(level.bound_lb[k], level.bound_ub[k])[level.bound_variable[k]] = 1.0;
    }
  }
  qp.add_frozen(frozen, n);
}

/// The last QP: min |x - x_ref|^2 (Hessian I, its own inverse factor) over the frozen rows.
void set_last_level(const hqp::Stack& stack, const FrozenRows& frozen, LevelQp& qp) {
  const Eigen::Index n = stack.n;
  qp.variables = stack.n;
  qp.factor.topLeftCorner(n, n).setIdentity();
  if (stack.x_ref.size() == n) {
    qp.h.head(n) = -stack.x_ref;
  } else {
    qp.h.head(n).setZero();
  }
  qp.constraints = 0;
  qp.add_frozen(frozen, n);
}

// ---------------------------------------------------------------------------------------------
// LexLS: one LexLSI problem.

// LexLSI counts factorizations, one per active-set step (every step refactors from scratch); its
// default limit, 200, is too few for the larger stacks (30 variables, 5 levels of up to 90 rows).
constexpr LexLS::Index kMaxFactorizations = 2000;
// LexLSI's defaults are 1e-13 and 1e-12; both are raised to hqp::solve's own tolerance, with
// which LexLSI matches hqp::solve to 5e-10 on all 4,808 stacks (see the qpmad values above).
//  * tol_feasibility: a step component below it does not make a row block. At 1e-13, rounding in
//    the steps of degenerate stacks (rows whose bound holds exactly at the optimum) makes
//    zero-length blocking steps, and LexLSI cycles until its factorization limit (20 of the 808
//    generated stacks; its cycling handling, which relaxes the bound that re-enters, leaves 5).
//  * tol_correct_sign_lambda: a multiplier above it at one level holds its row for every lower
//    level. At 1e-12, a rounding-level multiplier holds a row that should be free, and a lower
//    level ends above its optimum (1 of 4,808, by 0.07 in x).
constexpr double kLexlsTolerance = 1e-10;

/// The objectives of one stack for LexLSI: its non-empty levels, then x = x_ref. A first level of
/// bound rows only, on distinct variables, is LexLS's SIMPLE_BOUNDS_OBJECTIVE (LexLS fixes active
/// bounds as variables instead of adding rows); it is always feasible, so nothing is lost by
/// LexLS treating those bounds as hard. Other bound rows are unit rows of a general objective.
struct LexlsShape {
  int n = 0;
  std::vector<LexLS::Index> rows;
  std::vector<LexLS::ObjectiveType> types;
  std::vector<int> level;  // the stack level of each objective, -1 for x = x_ref

  bool operator==(const LexlsShape&) const = default;
};

/// Quadratic, but allocation-free and over a handful of rows.
bool bounds_only_on_distinct_variables(const hqp::Level& level) {
  if (level.general_rows() > 0 || level.bound_rows() == 0) return false;
  const Eigen::VectorXi& j = level.bound_variable;
  for (int k = 1; k < level.bound_rows(); ++k) {
    if ((j.head(k).array() == j[k]).any()) return false;
  }
  return true;
}

/// Fills `shape` (reusing its storage).
void lexls_shape(const hqp::Stack& stack, LexlsShape& shape) {
  shape.n = stack.n;
  shape.rows.clear();
  shape.types.clear();
  shape.level.clear();
  for (std::size_t p = 0; p < stack.levels.size(); ++p) {
    const hqp::Level& level = stack.levels[p];
    if (level.rows() == 0) continue;
    const bool simple = shape.rows.empty() && bounds_only_on_distinct_variables(level);
    shape.rows.push_back(static_cast<LexLS::Index>(level.rows()));
    shape.types.push_back(simple ? LexLS::SIMPLE_BOUNDS_OBJECTIVE : LexLS::GENERAL_OBJECTIVE);
    shape.level.push_back(static_cast<int>(p));
  }
  shape.rows.push_back(static_cast<LexLS::Index>(stack.n));
  shape.types.push_back(LexLS::GENERAL_OBJECTIVE);
  shape.level.push_back(-1);
}

/// A level as LexLSI's general objective data [A, lb, ub], bound rows as unit rows.
void general_data(const hqp::Level& level, Eigen::Index n, Eigen::Ref<Eigen::MatrixXd> data) {
  const int m = level.general_rows();
  data.topLeftCorner(m, n) = level.A;
  data.col(n).head(m) = level.lb;
  data.col(n + 1).head(m) = level.ub;
  for (int k = 0; k < level.bound_rows(); ++k) {
    data.row(m + k).head(n).setZero();
    data(m + k, level.bound_variable[k]) = 1.0;
    data(m + k, n) = level.bound_lb[k];
    data(m + k, n + 1) = level.bound_ub[k];
  }
}

}  // namespace

// ---------------------------------------------------------------------------------------------

struct QpmadCascade::Impl {
  int max_n, max_rows, max_levels;
  qpmad::SolverParameters parameters;
  FrozenRows frozen;
  std::vector<LevelQp> levels;  // one QP per level depth
  LevelQp last;                 // min |x - x_ref|^2

  Impl(int max_n_, int max_rows_, int max_levels_)
      : max_n(max_n_), max_rows(max_rows_), max_levels(max_levels_), frozen(max_n, max_rows, max_levels),
        last(max_n, max_n, max_levels * max_rows) {
    parameters.hessian_type_ = qpmad::SolverParameters::HESSIAN_INVERTED_CHOLESKY_FACTOR;
    parameters.max_iter_ = kMaxQpIterations;
    // A level's QP has its own rows and all the frozen rows above it: at most max_levels levels'.
    levels.reserve(static_cast<std::size_t>(max_levels));
    for (int p = 0; p < max_levels; ++p) levels.emplace_back(max_n + max_rows, max_n, max_levels * max_rows);
  }

  bool solve(const hqp::Stack& stack, Eigen::VectorXd& x) {
    if (!fits(stack, max_n, max_rows, max_levels)) return false;
    const Eigen::Index n = stack.n;
    frozen.clear();
    for (std::size_t p = 0; p < stack.levels.size(); ++p) {
      const hqp::Level& level = stack.levels[p];
      if (level.rows() == 0) continue;
      LevelQp& qp = levels[p];
      qp.variables = stack.n + count_inequalities(level);
      if (!set_slack_objective(level, n, qp)) return false;
      set_slack_constraints(level, n, frozen, qp);
      if (!qp.run(parameters)) return false;
      frozen.freeze(level, qp.y.head(n));
    }
    set_last_level(stack, frozen, last);
    if (!last.run(parameters)) return false;
    x = last.y.head(n);
    return true;
  }
};

QpmadCascade::QpmadCascade(int max_n, int max_rows_per_level, int max_levels)
    : impl_(std::make_unique<Impl>(max_n, max_rows_per_level, max_levels)) {}
QpmadCascade::~QpmadCascade() = default;
QpmadCascade::QpmadCascade(QpmadCascade&&) noexcept = default;
QpmadCascade& QpmadCascade::operator=(QpmadCascade&&) noexcept = default;
bool QpmadCascade::solve(const hqp::Stack& stack, Eigen::VectorXd& x) { return impl_->solve(stack, x); }

// ---------------------------------------------------------------------------------------------

struct LexlsSolver::Impl {
  int max_n, max_rows, max_levels;
  LexLS::internal::LexLSI lexlsi;
  LexlsShape shape, solver_shape;        // of this stack, and the one lexlsi is sized for
  std::vector<Eigen::MatrixXd> data;     // per objective [A, lb, ub] (or [lb, ub] for bounds)
  std::vector<LexLS::Index> bound_variables;

  Impl(int max_n_, int max_rows_, int max_levels_)
      : max_n(max_n_), max_rows(max_rows_), max_levels(max_levels_),
        data(static_cast<std::size_t>(max_levels + 1), Eigen::MatrixXd(std::max(max_rows, max_n), max_n + 2)),
        bound_variables(static_cast<std::size_t>(max_rows)) {
    // Defaults otherwise: no regularisation (it would perturb every level; the last level makes
    // x unique); no cycling handling (not needed with the tolerances above, and it moves bounds by
    // 1e-8); the largest wrong-sign multiplier leaves first (deactivate_first_wrong_sign, the
    // alternative, corrupts memory on some of the generated stacks).
    LexLS::ParametersLexLSI parameters;
    parameters.max_number_of_factorizations = kMaxFactorizations;
    parameters.tol_feasibility = kLexlsTolerance;
    parameters.tol_correct_sign_lambda = kLexlsTolerance;
    lexlsi.setParameters(parameters);
    shape.rows.reserve(static_cast<std::size_t>(max_levels + 1));
    shape.types.reserve(static_cast<std::size_t>(max_levels + 1));
    shape.level.reserve(static_cast<std::size_t>(max_levels + 1));
  }

  /// Sizes lexlsi for `shape` (which allocates) only when it changed, then resets it: a cold
  /// solve, as LexLSI starts from the least-squares solution of its equalities.
  void prepare() {
    if (!(shape == solver_shape)) {
      solver_shape = shape;
      lexlsi.resize(static_cast<LexLS::Index>(shape.n), static_cast<LexLS::Index>(shape.rows.size()),
                    solver_shape.rows.data(), solver_shape.types.data());
    }
    lexlsi.reset();
  }

  void set_objective(const hqp::Stack& stack, std::size_t k) {
    const Eigen::Index n = stack.n;
    const auto obj = static_cast<LexLS::Index>(k);
    Eigen::MatrixXd& d = data[k];
    if (shape.level[k] < 0) {  // x = x_ref
      d.topLeftCorner(n, n).setIdentity();
      if (stack.x_ref.size() == n) {
        d.col(n).head(n) = stack.x_ref;
      } else {
        d.col(n).head(n).setZero();
      }
      d.col(n + 1).head(n) = d.col(n).head(n);
      lexlsi.setData(obj, d.topLeftCorner(n, n + 2));
      return;
    }
    const hqp::Level& level = stack.levels[static_cast<std::size_t>(shape.level[k])];
    if (shape.types[k] == LexLS::SIMPLE_BOUNDS_OBJECTIVE) {
      const int m = level.bound_rows();
      for (int r = 0; r < m; ++r) bound_variables[static_cast<std::size_t>(r)] = static_cast<LexLS::Index>(level.bound_variable[r]);
      d.col(0).head(m) = level.bound_lb;
      d.col(1).head(m) = level.bound_ub;
      lexlsi.setData(obj, bound_variables.data(), d.topLeftCorner(m, 2));
      return;
    }
    general_data(level, n, d.topLeftCorner(level.rows(), n + 2));
    lexlsi.setData(obj, d.topLeftCorner(level.rows(), n + 2));
  }

  bool solve(const hqp::Stack& stack, Eigen::VectorXd& x) {
    if (!fits(stack, max_n, max_rows, max_levels)) return false;
    lexls_shape(stack, shape);
    try {
      prepare();
      for (std::size_t k = 0; k < shape.rows.size(); ++k) set_objective(stack, k);
      if (lexlsi.solve() != LexLS::PROBLEM_SOLVED) return false;  // else the factorization limit
    } catch (const std::exception&) {  // LexLS::Exception: bad data or sizes
      return false;
    }
    x = lexlsi.get_x();
    return true;
  }
};

LexlsSolver::LexlsSolver(int max_n, int max_rows_per_level, int max_levels)
    : impl_(std::make_unique<Impl>(max_n, max_rows_per_level, max_levels)) {}
LexlsSolver::~LexlsSolver() = default;
LexlsSolver::LexlsSolver(LexlsSolver&&) noexcept = default;
LexlsSolver& LexlsSolver::operator=(LexlsSolver&&) noexcept = default;
bool LexlsSolver::solve(const hqp::Stack& stack, Eigen::VectorXd& x) { return impl_->solve(stack, x); }

}  // namespace apple::bench
