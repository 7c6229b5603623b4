#pragma once
// Seeded families of hqp::Stack larger than the arm's (n = 4 and up), for tests and benchmarks of
// the solver against its oracle, and a condensed-MPC stack shaped like the truck's tracking problem.
// Every number is drawn from a std::mt19937 seeded by the caller: the same seed gives the same stack.
//
// Common shape of make_random_stack(family, n, seed):
//   * 1 to 5 levels; each has 1 to 2n general rows, level 0 also up to n variable bound rows
//     (lower levels of the infeasible and mixed families may hold up to 3 bound rows);
//   * a general row is a random direction in [-1, 1]^n times a scale 10^U(-1, 1); combinations
//     of rows (dependent and conflicting rows) are scaled back to such a random scale. So the
//     largest coefficient of a row is of order 0.1 to 10 (always within 1e-3 and 1e2);
//   * the rows are drawn around a point x* in [-1, 1]^n. A "consistent" row contains a_i x* in its
//     interval: an equality, a one- or two-sided inequality (margins up to the row's scale), a
//     narrow two-sided one, or one with a bound exactly at a_i x* (active at x*). Level 0's bound
//     rows also contain x*;
//   * x_ref is random in [-1, 1]^n for half the stacks, empty (zero) for the others;
//   * each level's rows are shuffled, so that the conflicting or dependent rows are not always last.
//
// The families (how their levels are built):
//   * kFeasible: every row consistent, so x* meets every level: the oracle's violations are all zero.
//     Equalities are added only while the equalities so far leave more than one free dimension,
//     so the stack's equality rank stays below n.
//   * kInfeasible: each level is feasible or, with probability 1/2 (at least one level), conflicting:
//     besides consistent rows it holds one group that cannot be met given the levels above, of one
//     of three kinds: (a) more equalities, at targets off x*, than the free dimensions the
//     equalities above leave; (b) rows placed outside the interval that a combination of bounded
//     rows above (at level 0: of the level's own bound rows) implies for them, e.g. x_j >= ub_j + g
//     under a bound row x_j <= ub_j; (c) a Farkas set: lower bounds on a_1..a_k x and on
//     -(sum l_i a_i) x that cannot all hold. The first conflicting level has only feasible levels above it, so its
//     violation is positive ((a) for generic targets, (b) and (c) always).
//   * kRankDeficient: every level holds consistent rows and at least one row depending on others:
//     a copy (exact or scaled), a combination of 2 or 3 of the level's rows, or a combination of
//     rows of higher levels. Half of the dependent rows are consistent (a_i x* inside), half lie
//     outside the interval their sources imply (inconsistent, where the sources' intervals are
//     not unbounded on both sides). The first dependent row of a level depends on the level's own
//     rows, so every level's general rows have rank below their count.
//   * kMixed: every level is, at random, feasible, conflicting or rank-deficient as above.

#include <cstdint>
#include <vector>

#include "apple/hqp/stack.hpp"

namespace apple::testing {

enum class StackFamily : std::uint8_t { kFeasible, kInfeasible, kRankDeficient, kMixed };

/// "feasible", "infeasible", "rank_deficient", "mixed".
[[nodiscard]] const char* to_string(StackFamily family);

/// Size of a stack, as an hqp::HqpWorkspace needs it: HqpWorkspace(n, rows_per_level, levels).
struct StackShape {
  int n = 0;               // variables
  int levels = 0;          // number of levels
  int rows_per_level = 0;  // the largest level's general plus bound rows
};

/// The shape of `stack`.
[[nodiscard]] StackShape shape_of(const hqp::Stack& stack);

/// The largest shape make_random_stack(family, n, seed) can have, for any family and seed:
/// {n, 5, 3n}. Build one workspace from it for a whole family.
[[nodiscard]] StackShape max_random_shape(int n);

/// A random stack of `family` over n >= 4 variables (see above). Throws std::invalid_argument
/// for n < 4.
[[nodiscard]] hqp::Stack make_random_stack(StackFamily family, int n, std::uint32_t seed);

/// `count` stacks of `family` over n variables: stack i is make_random_stack(family, n, seed + i),
/// so a failing member can be rebuilt on its own.
[[nodiscard]] std::vector<hqp::Stack> make_stack_family(StackFamily family, int n, int count,
                                                        std::uint32_t seed);

/// A condensed linear MPC of the truck following a path (n = 60, 3 levels; shape {60, 3, 160}).
///
/// Model: a unicycle linearised about a path point moving at v_ref = 1.2 m/s along a path of
/// curvature kappa (|kappa| <= 0.05 1/m), state (e_s, e_v, e_y, e_psi) = progress error [m], speed
/// error [m/s], lateral deviation [m], heading error [rad]; inputs u = (a [m/s^2], omega [rad/s]):
///   e_s' = e_v,  e_v' = a,  e_y' = v_ref e_psi,  e_psi' = omega - kappa v_ref,
/// discretised exactly for piecewise-constant inputs with dt = 0.1 s, horizon N = 30 (3 s). The
/// variables are the inputs (a_0, omega_0, a_1, omega_1, ..., a_29, omega_29); each predicted state
/// is an affine function of them (the condensed prediction x_k = Phi_k x_0 + Gamma_k u + g_k).
///   Level 0 (hard): 60 two-sided input bounds (|a| <= 1 m/s^2, the truck's tangential limit;
///     |omega| <= 0.4 rad/s, its centripetal limit 0.5 m/s^2 at about v_ref) and 100 inequality
///     rows: lateral corridor |e_y| <= 0.4 m at every step, narrowed to one side (e_y >= 0 or
///     e_y <= 0) for 8 steps past an obstacle; heading |e_psi| <= 0.3 rad (where the linearisation
///     holds); speed 0 <= v <= 1.4 m/s, dropping to a slow-zone speed (0.4 to 0.8 m/s) from a step
///     between 12 and 20 (a person's speed field); and, every third step, the distance travelled
///     below a stop distance of 2.8 to 3.6 m.
///   Level 1: tracking equalities, predicted state = reference (zero error), weights
///     (1 /m, 1 s/m, 3 /m, 2 /rad) for (e_s, e_v, e_y, e_psi), at the coincidence points
///     k = 3, 6, ..., 30 (40 rows): tracking at every step would leave no freedom for level 2.
///     The initial error and the slow zone make them typically not all satisfiable.
///   Level 2: input-rate smoothness, 1 (a_k - a_{k-1}) = 0 and 2 (omega_k - omega_{k-1}) = 0 for
///     k = 0..29 (u_{-1} is the input applied at the last tick): 60 rows.
/// x_ref is the feed-forward input (a, omega) = (0, kappa v_ref) at every step. The seed draws the
/// initial error, kappa, the last input, the obstacle's side and steps, the slow zone and the stop
/// distance, within ranges for which the hard level stays feasible (tested for seeds 1 to 200).
[[nodiscard]] hqp::Stack make_mpc_stack(std::uint32_t seed = 1);

}  // namespace apple::testing
