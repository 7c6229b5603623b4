#include "apple/testing/random_stacks.hpp"

#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace apple::testing {

using hqp::kInf;
using hqp::Level;
using hqp::Stack;

namespace {

constexpr int kMinVariables = 4;
constexpr int kMaxLevels = 5;

enum class LevelKind : std::uint8_t { kFeasible, kConflicting, kDependent };

/// A row while its stack is built: lb <= a x <= ub. A bound row keeps its unit row in `a`, so
/// that later rows can be combinations of it.
struct Row {
  Eigen::RowVectorXd a;  // (n)
  double lb = -kInf;
  double ub = kInf;
  int variable = -1;  // the variable of a bound row, -1 for a general row

  [[nodiscard]] bool bounded() const { return std::isfinite(lb) && std::isfinite(ub); }
  [[nodiscard]] bool equality() const { return lb == ub; }
};

/// A combination sum c_i a_i of rows and the interval sum c_i [lb_i, ub_i] it takes wherever its
/// sources hold.
struct Combination {
  Eigen::RowVectorXd a;  // (n)
  double lb = 0.0;
  double ub = 0.0;
  int variable = -1;  // a single bound source taken with coefficient 1: may stay a bound row
};

double row_scale(const Eigen::RowVectorXd& a) { return a.lpNorm<Eigen::Infinity>(); }

/// Draws one stack's levels around a point x* that every consistent row contains.
class Generator {
 public:
  Generator(int n, std::uint32_t seed) : rng_(seed), n_(n), x_star_(random_vector()) {}

  Stack stack(StackFamily family) {
    Stack stack;
    stack.n = n_;
    const std::vector<LevelKind> kinds = level_kinds(family);
    for (std::size_t p = 0; p < kinds.size(); ++p) stack.levels.push_back(level(p == 0, kinds[p]));
    if (coin()) stack.x_ref = random_vector();
    return stack;
  }

 private:
  double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng_); }
  int integer(int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng_); }
  bool coin() { return integer(0, 1) == 1; }

  Eigen::VectorXd random_vector() {
    Eigen::VectorXd v(n_);
    for (int j = 0; j < n_; ++j) v[j] = uniform(-1.0, 1.0);
    return v;
  }

  /// A direction in [-1, 1]^n times a scale in [0.1, 10].
  Eigen::RowVectorXd random_row() { return random_vector().transpose() * std::pow(10.0, uniform(-1.0, 1.0)); }

  std::vector<LevelKind> level_kinds(StackFamily family) {
    std::vector<LevelKind> kinds(static_cast<std::size_t>(integer(1, kMaxLevels)));
    for (LevelKind& kind : kinds) {
      switch (family) {
        case StackFamily::kFeasible: kind = LevelKind::kFeasible; break;
        case StackFamily::kInfeasible: kind = coin() ? LevelKind::kConflicting : LevelKind::kFeasible; break;
        case StackFamily::kRankDeficient: kind = LevelKind::kDependent; break;
        case StackFamily::kMixed: kind = static_cast<LevelKind>(integer(0, 2)); break;
      }
    }
    if (family == StackFamily::kInfeasible) {
      kinds[static_cast<std::size_t>(integer(0, static_cast<int>(kinds.size()) - 1))] = LevelKind::kConflicting;
    }
    return kinds;
  }

  Level level(bool top, LevelKind kind) {
    free_dimensions_ = n_ - equality_rank();
    if (top) add_bounds();
    const int rows = integer(1, 2 * n_);
    if (kind == LevelKind::kConflicting) add_conflict();  // first, while free_dimensions_ is exact
    if (kind == LevelKind::kDependent) {
      // At least one consistent row for the first dependent row to copy or combine.
      const int consistent = integer(1, std::max(1, rows - 1));
      while (general_rows() < consistent) add_consistent(random_row());
      add_dependent(/*own_level=*/true);
      while (general_rows() < rows) add_dependent(/*own_level=*/coin());
    }
    while (general_rows() < rows) add_consistent(random_row());
    return finish_level();
  }

  /// Rank of the equality rows of the finished levels.
  int equality_rank() const {
    std::vector<const Row*> equalities;
    for (const Row& row : above_) {
      if (row.equality()) equalities.push_back(&row);
    }
    if (equalities.empty()) return 0;
    Eigen::MatrixXd E(static_cast<Eigen::Index>(equalities.size()), n_);
    for (std::size_t i = 0; i < equalities.size(); ++i) E.row(static_cast<Eigen::Index>(i)) = equalities[i]->a;
    return static_cast<int>(Eigen::FullPivLU<Eigen::MatrixXd>(E).rank());
  }

  int general_rows() const {
    return static_cast<int>(std::count_if(current_.begin(), current_.end(), [](const Row& r) { return r.variable < 0; }));
  }

  void push(Row row) {
    if (row.equality()) --free_dimensions_;  // an upper bound on the rank it adds
    current_.push_back(std::move(row));
  }

  /// Level 0's variable bounds, on about half of the variables, all containing x*.
  void add_bounds() {
    for (int j = 0; j < n_; ++j) {
      if (coin()) add_consistent(Eigen::RowVectorXd::Unit(n_, j), j);
    }
  }

  /// A row containing a x* in its interval. An equality only while the equalities so far leave
  /// more than one free dimension (the feasible family's equality rank stays below n).
  void add_consistent(const Eigen::RowVectorXd& a, int variable = -1) {
    const double v = a.dot(x_star_);
    const double s = row_scale(a);
    double lb = -kInf;
    double ub = kInf;
    switch (integer(0, 5)) {
      case 0:
        if (free_dimensions_ > 1) {
          lb = ub = v;
          break;
        }
        [[fallthrough]];
      case 1:
        lb = v - s * uniform(0.0, 1.0);
        ub = v + s * uniform(0.0, 1.0);
        break;
      case 2: lb = v - s * uniform(0.0, 1.0); break;
      case 3: ub = v + s * uniform(0.0, 1.0); break;
      case 4:  // narrow
        lb = v - s * uniform(0.0, 0.05);
        ub = v + s * uniform(0.0, 0.05);
        break;
      default: (coin() ? lb : ub) = v; break;  // active at x*
    }
    push({a, lb, ub, variable});
  }

  /// A row a x kept in an interval disjoint from `c`'s, which its sources force on a x:
  /// an equality, a one-sided or a two-sided row beyond one of its finite ends.
  void add_outside(const Combination& c) {
    const double gap = row_scale(c.a) * uniform(0.1, 1.0);
    const bool above = std::isfinite(c.ub) && (!std::isfinite(c.lb) || coin());
    const double edge = above ? c.ub + gap : c.lb - gap;
    double lb = above ? edge : -kInf;
    double ub = above ? kInf : edge;
    switch (integer(0, 2)) {
      case 0: lb = ub = edge; break;
      case 1: break;
      default: (above ? ub : lb) = edge + (above ? gap : -gap); break;
    }
    push({c.a, lb, ub, c.variable});
  }

  /// count distinct rows of pool (all of them if it has fewer), in random order.
  std::vector<Row> pick(std::vector<Row> pool, int count) {
    const int size = static_cast<int>(pool.size());
    count = std::min(count, size);
    for (int i = 0; i < count; ++i) std::swap(pool[static_cast<std::size_t>(i)], pool[static_cast<std::size_t>(integer(i, size - 1))]);
    pool.resize(static_cast<std::size_t>(count));
    return pool;
  }

  /// sum c_i a_i over `count` rows of `pool`: a copy (c = 1, or c = ±U(0.5, 2)) for count 1,
  /// c_i = ±U(0.5, 1.5) otherwise; then scaled by a positive factor to a random row scale, but
  /// for a bound row copied as it is. Empty if the rows nearly cancel (e.g. two copies of one row).
  std::optional<Combination> combine(const std::vector<Row>& pool, int count) {
    const std::vector<Row> sources = pick(pool, count);
    Combination out{Eigen::RowVectorXd::Zero(n_)};
    double size = 0.0;
    for (const Row& row : sources) {
      const double sign = coin() ? 1.0 : -1.0;
      double c = sign * uniform(0.5, 1.5);
      if (sources.size() == 1) c = coin() ? 1.0 : sign * uniform(0.5, 2.0);
      out.a += c * row.a;
      out.lb += c > 0.0 ? c * row.lb : c * row.ub;
      out.ub += c > 0.0 ? c * row.ub : c * row.lb;
      size += std::abs(c) * row_scale(row.a);
      if (sources.size() == 1 && c == 1.0) out.variable = row.variable;
    }
    if (row_scale(out.a) < 1e-3 * size) return std::nullopt;
    if (out.variable < 0) {
      // Back to a random row scale, so that combinations of combinations do not grow.
      const double factor = std::pow(10.0, uniform(-1.0, 1.0)) / row_scale(out.a);
      out.a *= factor;
      out.lb *= factor;
      out.ub *= factor;
    }
    return out;
  }

  /// Copies (current_ grows while they are in use) of the general or bounded rows of `rows`.
  static std::vector<Row> rows_of(const std::vector<Row>& rows, bool general_only, bool bounded_only) {
    std::vector<Row> out;
    for (const Row& row : rows) {
      if ((!general_only || row.variable < 0) && (!bounded_only || row.bounded())) out.push_back(row);
    }
    return out;
  }

  /// A row depending on the level's own general rows, or on any rows of the levels above;
  /// half of them consistent, half outside the interval their sources imply.
  void add_dependent(bool own_level) {
    own_level = own_level || above_.empty();
    const std::vector<Row> pool = own_level ? rows_of(current_, true, false) : rows_of(above_, false, false);
    std::optional<Combination> c;
    while (!c) c = combine(pool, coin() ? 1 : integer(2, 3));
    c->variable = -1;  // a general row, so that the level's general rows are dependent
    if (coin() && (std::isfinite(c->lb) || std::isfinite(c->ub))) {
      add_outside(*c);
    } else {
      add_consistent(c->a);
    }
  }

  /// One group of rows that cannot be met together with the levels above: see the header.
  void add_conflict() {
    switch (integer(0, 2)) {
      case 0: add_overload(); break;
      case 1:
        if (!add_outside_combinations()) add_overload();
        break;
      default: add_farkas_set(); break;
    }
  }

  /// (a) 1 to 3 equalities more than the free dimensions, at targets off x*.
  void add_overload() {
    const int count = free_dimensions_ + integer(1, 3);
    for (int i = 0; i < count; ++i) {
      const Eigen::RowVectorXd a = random_row();
      const double offset = row_scale(a) * uniform(0.2, 1.0) * (coin() ? 1.0 : -1.0);
      const double target = a.dot(x_star_) + offset;
      push({a, target, target});
    }
  }

  /// (b) 1 to 3 rows outside the interval a combination of bounded rows (above, or the level's
  /// own bound rows at level 0) implies. A single bound row below level 0 stays a bound row.
  bool add_outside_combinations() {
    const std::vector<Row> pool = above_.empty() ? rows_of(current_, false, true) : rows_of(above_, false, true);
    if (pool.empty()) return false;
    const int count = integer(1, 3);
    for (int i = 0; i < count; ++i) {
      std::optional<Combination> c;
      while (!c) c = combine(pool, integer(1, 3));
      if (above_.empty() || !coin()) c->variable = -1;
      add_outside(*c);
    }
    return true;
  }

  /// (c) a_i x >= b_i (i < k) and -(sum l_i a_i) x >= -(sum l_i b_i) + gap: their weighted sum
  /// says 0 >= gap. Each row is stored as such or negated (an upper bound).
  void add_farkas_set() {
    const int k = integer(2, std::min(n_, 6));
    Eigen::RowVectorXd a_last = Eigen::RowVectorXd::Zero(n_);
    double b_last = 0.0;
    for (int i = 0; i < k; ++i) {
      const Eigen::RowVectorXd a = random_row();
      const double b = a.dot(x_star_) - row_scale(a) * uniform(0.0, 1.0);
      const double l = uniform(0.2, 1.0);
      a_last -= l * a;
      b_last -= l * b;
      push_lower(a, b);
    }
    push_lower(a_last, b_last + row_scale(a_last) * uniform(0.1, 1.0));
  }

  void push_lower(const Eigen::RowVectorXd& a, double b) {
    if (coin()) {
      push({a, b, kInf});
    } else {
      push({-a, -kInf, -b});
    }
  }

  /// Moves the level's rows, shuffled, into a Level and into above_.
  Level finish_level() {
    std::shuffle(current_.begin(), current_.end(), rng_);
    Level level;
    for (const Row& row : current_) {
      if (row.variable < 0) {
        level.add_row(row.a, row.lb, row.ub);
      } else {
        level.add_bound(row.variable, row.lb, row.ub);
      }
    }
    above_.insert(above_.end(), current_.begin(), current_.end());
    current_.clear();
    return level;
  }

  std::mt19937 rng_;
  int n_;
  Eigen::VectorXd x_star_;    // (n) the point every consistent row contains
  std::vector<Row> above_;    // rows of the finished levels
  std::vector<Row> current_;  // rows of the level being built
  int free_dimensions_ = 0;   // n minus an upper bound on the rank of the equalities so far
};

// ---- The truck's condensed MPC (header: make_mpc_stack) ----

constexpr int kSteps = 30;  // horizon N
constexpr int kInputs = 2;  // (a, omega)
constexpr int kMpcVariables = kSteps * kInputs;
constexpr double kDt = 0.1;          // s
constexpr double kSpeedRef = 1.2;    // m/s, the path point's speed
constexpr double kAccelMax = 1.0;    // m/s^2
constexpr double kYawRateMax = 0.4;  // rad/s
constexpr double kCorridor = 0.4;    // m, |e_y|
constexpr int kObstacleSteps = 8;
constexpr double kHeadingMax = 0.3;  // rad
constexpr double kSpeedMax = 1.4;    // m/s
constexpr int kPointSpacing = 3;     // steps between coincidence points and stop-distance rows

using State = Eigen::Vector4d;  // (e_s [m], e_v [m/s], e_y [m], e_psi [rad])

/// What the seed draws: the truck's situation at this tick.
struct Scenario {
  State x0;                // initial error
  double kappa;            // 1/m, path curvature
  Eigen::Vector2d u_last;  // (a, omega) applied at the last tick
  int obstacle_step;       // first of kObstacleSteps steps where the corridor is one-sided
  bool obstacle_left;      // there e_y <= 0 (else e_y >= 0)
  int slow_step;           // first step of the slow zone
  double slow_speed;       // m/s
  double stop_distance;    // m, from the current position
};

Scenario draw_scenario(std::uint32_t seed) {
  std::mt19937 rng(seed);
  auto uniform = [&rng](double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); };
  auto integer = [&rng](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); };
  Scenario s;
  s.x0 = State(uniform(-0.5, 0.5), uniform(-0.3, 0.1), uniform(-0.1, 0.1), uniform(-0.05, 0.05));
  s.kappa = uniform(-0.05, 0.05);
  s.u_last = Eigen::Vector2d(uniform(-0.3, 0.3), s.kappa * kSpeedRef + uniform(-0.05, 0.05));
  s.obstacle_step = integer(15, kSteps - kObstacleSteps - 2);
  s.obstacle_left = integer(0, 1) == 1;
  s.slow_step = integer(12, 20);
  s.slow_speed = uniform(0.4, 0.8);
  s.stop_distance = uniform(2.8, 3.6);
  return s;
}

/// The condensed prediction x_k = gamma[k] u + free[k], k = 0..N.
struct Prediction {
  std::vector<Eigen::MatrixXd> gamma;  // (N + 1) of (4 x 2N)
  std::vector<State> free;             // (N + 1) Phi_k x_0 + g_k
};

Prediction predict(const Scenario& s) {
  // Exact for piecewise-constant inputs: two chains of integrators. The path's turn acts as an
  // input offset, omega - kappa v_ref.
  const double dt = kDt;
  const double v = kSpeedRef;
  Eigen::Matrix4d A;
  A << 1, dt, 0, 0,
       0, 1,  0, 0,
       0, 0,  1, v * dt,
       0, 0,  0, 1;
  Eigen::Matrix<double, 4, 2> B;
  B << dt * dt / 2, 0,
       dt,          0,
       0,           v * dt * dt / 2,
       0,           dt;
  const State drift = -s.kappa * v * B.col(1);
  Prediction out;
  out.gamma.push_back(Eigen::MatrixXd::Zero(4, kMpcVariables));
  out.free.push_back(s.x0);
  for (int k = 0; k < kSteps; ++k) {
    Eigen::MatrixXd next = A * out.gamma.back();
    next.middleCols(kInputs * k, kInputs) += B;
    out.gamma.push_back(std::move(next));
    out.free.push_back(A * out.free.back() + drift);
  }
  return out;
}

/// Adds lower <= x_k(i) <= upper as a row over the inputs.
void add_state_row(Level& level, const Prediction& prediction, int k, int i, double lower, double upper) {
  const double f = prediction.free[static_cast<std::size_t>(k)][i];
  level.add_row(prediction.gamma[static_cast<std::size_t>(k)].row(i), lower - f, upper - f);
}

Level hard_level(const Scenario& s, const Prediction& prediction) {
  Level level;
  for (int k = 0; k < kSteps; ++k) {
    level.add_bound(kInputs * k, -kAccelMax, kAccelMax);
    level.add_bound(kInputs * k + 1, -kYawRateMax, kYawRateMax);
  }
  for (int k = 1; k <= kSteps; ++k) {
    const bool past_obstacle = k >= s.obstacle_step && k < s.obstacle_step + kObstacleSteps;
    const double lower = past_obstacle && !s.obstacle_left ? 0.0 : -kCorridor;
    const double upper = past_obstacle && s.obstacle_left ? 0.0 : kCorridor;
    add_state_row(level, prediction, k, 2, lower, upper);
  }
  for (int k = 1; k <= kSteps; ++k) add_state_row(level, prediction, k, 3, -kHeadingMax, kHeadingMax);
  for (int k = 1; k <= kSteps; ++k) {
    const double speed_max = k >= s.slow_step ? s.slow_speed : kSpeedMax;
    add_state_row(level, prediction, k, 1, -kSpeedRef, speed_max - kSpeedRef);  // v = v_ref + e_v
  }
  // Distance travelled v_ref t_k + e_s(k) - e_s(0) <= stop distance.
  for (int k = kPointSpacing; k <= kSteps; k += kPointSpacing) {
    add_state_row(level, prediction, k, 0, -kInf, s.stop_distance + s.x0[0] - kSpeedRef * k * kDt);
  }
  return level;
}

Level tracking_level(const Prediction& prediction) {
  const State weight(1.0, 1.0, 3.0, 2.0);
  Level level;
  for (int k = kPointSpacing; k <= kSteps; k += kPointSpacing) {
    for (int i = 0; i < 4; ++i) {
      const double target = -weight[i] * prediction.free[static_cast<std::size_t>(k)][i];
      level.add_row(weight[i] * prediction.gamma[static_cast<std::size_t>(k)].row(i), target, target);
    }
  }
  return level;
}

Level smoothness_level(const Scenario& s) {
  const Eigen::Vector2d weight(1.0, 2.0);
  Level level;
  for (int k = 0; k < kSteps; ++k) {
    for (int i = 0; i < kInputs; ++i) {
      Eigen::RowVectorXd a = Eigen::RowVectorXd::Zero(kMpcVariables);
      a[kInputs * k + i] = weight[i];
      if (k > 0) a[kInputs * (k - 1) + i] = -weight[i];
      const double target = k == 0 ? weight[i] * s.u_last[i] : 0.0;
      level.add_row(a, target, target);
    }
  }
  return level;
}

}  // namespace

const char* to_string(StackFamily family) {
  switch (family) {
    case StackFamily::kFeasible: return "feasible";
    case StackFamily::kInfeasible: return "infeasible";
    case StackFamily::kRankDeficient: return "rank_deficient";
    case StackFamily::kMixed: return "mixed";
  }
  return "?";
}

StackShape shape_of(const Stack& stack) {
  StackShape shape{stack.n, static_cast<int>(stack.levels.size()), 0};
  for (const Level& level : stack.levels) shape.rows_per_level = std::max(shape.rows_per_level, level.rows());
  return shape;
}

StackShape max_random_shape(int n) { return {n, kMaxLevels, 3 * n}; }

Stack make_random_stack(StackFamily family, int n, std::uint32_t seed) {
  if (n < kMinVariables) {
    throw std::invalid_argument("make_random_stack: n must be at least " + std::to_string(kMinVariables) +
                                ", got " + std::to_string(n));
  }
  return Generator(n, seed).stack(family);
}

std::vector<Stack> make_stack_family(StackFamily family, int n, int count, std::uint32_t seed) {
  std::vector<Stack> stacks;
  for (int i = 0; i < count; ++i) stacks.push_back(make_random_stack(family, n, seed + static_cast<std::uint32_t>(i)));
  return stacks;
}

Stack make_mpc_stack(std::uint32_t seed) {
  const Scenario scenario = draw_scenario(seed);
  const Prediction prediction = predict(scenario);
  Stack stack;
  stack.n = kMpcVariables;
  stack.levels = {hard_level(scenario, prediction), tracking_level(prediction), smoothness_level(scenario)};
  stack.x_ref = Eigen::VectorXd(kMpcVariables);
  for (int k = 0; k < kSteps; ++k) stack.x_ref.segment<kInputs>(kInputs * k) = Eigen::Vector2d(0.0, scenario.kappa * kSpeedRef);
  return stack;
}

}  // namespace apple::testing
