// Building stacks, and measuring a stack's violations at a given x.

#include <cmath>

#include "apple/hqp/solver.hpp"

namespace apple::hqp {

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
