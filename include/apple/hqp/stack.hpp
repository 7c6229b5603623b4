#pragma once
// A stack of prioritized linear constraints over n variables: the input of hqp::solve.
//
// Level p (p = 0 is the highest priority) holds rows  lb_i <= a_i x <= ub_i.
//   * an equality is a row with lb == ub;
//   * a one-sided inequality has lb = -kInf or ub = +kInf;
//   * a simple variable bound lb <= x[j] <= ub is a "bound row": it is stored by index, not as a
//     unit row of A, so the solver handles it cheaply.
// Rows of a level are numbered general rows first (0 .. A.rows()-1), then bound rows
// (A.rows() .. rows()-1); results and bad-input reports use this numbering.
//
// The solver's semantics are those of equations (2)-(4) of the paper: see docs/hqp.md.

#include <Eigen/Core>

#include <limits>
#include <vector>

namespace apple::hqp {

inline constexpr double kInf = std::numeric_limits<double>::infinity();

struct Level {
  Eigen::MatrixXd A;               // (m x n) general rows
  Eigen::VectorXd lb;              // (m) lower bounds, -kInf for none
  Eigen::VectorXd ub;              // (m) upper bounds, +kInf for none
  Eigen::VectorXi bound_variable;  // (nb) variable index j of each bound row
  Eigen::VectorXd bound_lb;        // (nb) lower bound of x[j], -kInf for none
  Eigen::VectorXd bound_ub;        // (nb) upper bound of x[j], +kInf for none

  [[nodiscard]] int general_rows() const { return static_cast<int>(A.rows()); }
  [[nodiscard]] int bound_rows() const { return static_cast<int>(bound_variable.size()); }
  [[nodiscard]] int rows() const { return general_rows() + bound_rows(); }

  /// Appends the general row lower <= a x <= upper (allocates: for set-up and tests, not ticks).
  void add_row(const Eigen::Ref<const Eigen::RowVectorXd>& a, double lower, double upper);
  /// Appends the bound row lower <= x[variable] <= upper (allocates).
  void add_bound(int variable, double lower, double upper);
};

struct Stack {
  int n = 0;                  // number of variables
  std::vector<Level> levels;  // highest priority first
  Eigen::VectorXd x_ref;      // (n) regularisation target of the last level; empty means zero
};

}  // namespace apple::hqp
