#include "apple/hqp/reference.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "apple/hqp/solver.hpp"

namespace apple::hqp {
namespace {

constexpr double kRelaxation = 1e-12;  // slack added to a frozen row's interval
constexpr int kMaxSteps = 5000;

enum class Factorization { svd, qr };

/// min 1/2 |F y - f|^2  s.t.  lo <= G y <= hi.
struct DenseQp {
  Eigen::MatrixXd F;
  Eigen::VectorXd f;
  Eigen::MatrixXd G;
  Eigen::VectorXd lo, hi;
};

/// Rank threshold relative to the largest pivot or singular value `largest`, such that values
/// below 1e-10 (data of order one) count as zero whatever the largest is.
double relative_threshold(double largest) { return std::max(1e-10, largest > 0.0 ? 1e-10 / largest : 1.0); }

/// Orthonormal basis of the nullspace of C (rows x N).
Eigen::MatrixXd nullspace(const Eigen::MatrixXd& C, Eigen::Index N, Factorization method) {
  if (C.rows() == 0) return Eigen::MatrixXd::Identity(N, N);
  if (method == Factorization::svd) {
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(C, Eigen::ComputeFullV);
    const auto& sv = svd.singularValues();
    Eigen::Index rank = 0;
    while (rank < sv.size() && sv[rank] > 1e-10 * std::max(1.0, sv[0])) ++rank;
    return svd.matrixV().rightCols(N - rank);
  }
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(C.transpose());
  qr.setThreshold(relative_threshold(qr.maxPivot()));
  const Eigen::MatrixXd Qfull = qr.householderQ() * Eigen::MatrixXd::Identity(N, N);
  return Qfull.rightCols(N - qr.rank());
}

/// A minimiser of |B z - b| (the least-norm one).
Eigen::VectorXd least_squares(const Eigen::MatrixXd& B, const Eigen::VectorXd& b, Factorization method) {
  if (B.cols() == 0 || B.rows() == 0) return Eigen::VectorXd::Zero(B.cols());
  if (method == Factorization::svd) {
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(B, Eigen::ComputeThinU | Eigen::ComputeThinV);
    svd.setThreshold(relative_threshold(svd.singularValues()[0]));
    return svd.solve(b);
  }
  Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod(B);
  cod.setThreshold(relative_threshold(cod.maxPivot()));
  return cod.solve(b);
}

/// Primal active set from the feasible point y; equality rows are always in the working set.
/// Returns the number of steps, or -1 at the step limit.
int solve_dense_qp(const DenseQp& qp, Eigen::VectorXd& y, Factorization method) {
  const Eigen::Index N = y.size();
  const Eigen::Index rows = qp.G.rows();
  // working[i]: 0 not in the working set, 1 at lower bound, 2 at upper bound, 3 equality
  std::vector<int> working(static_cast<std::size_t>(rows), 0);
  for (Eigen::Index i = 0; i < rows; ++i) {
    if (qp.lo[i] == qp.hi[i]) working[static_cast<std::size_t>(i)] = 3;
  }
  for (int step = 1; step <= kMaxSteps; ++step) {
    std::vector<Eigen::Index> in_w;
    for (Eigen::Index i = 0; i < rows; ++i) {
      if (working[static_cast<std::size_t>(i)] != 0) in_w.push_back(i);
    }
    Eigen::MatrixXd C(static_cast<Eigen::Index>(in_w.size()), N);
    for (std::size_t j = 0; j < in_w.size(); ++j) C.row(static_cast<Eigen::Index>(j)) = qp.G.row(in_w[j]);
    const Eigen::MatrixXd Z = nullspace(C, N, method);
    // Equality rows are satisfied at y and stay so along Z.
    const Eigen::VectorXd z = least_squares(qp.F * Z, qp.f - qp.F * y, method);
    const Eigen::VectorXd d = Z * z;

    double alpha = 1.0;
    Eigen::Index blocking = -1;
    int blocking_side = 0;
    if (d.lpNorm<Eigen::Infinity>() > 1e-14) {
      for (Eigen::Index i = 0; i < rows; ++i) {
        if (working[static_cast<std::size_t>(i)] != 0) continue;
        const double s = qp.G.row(i).dot(d);
        const double v = qp.G.row(i).dot(y);
        const double negligible = 1e-12 * qp.G.row(i).norm() * d.norm();
        double a = 1.0;
        int side = 0;
        if (s > negligible && std::isfinite(qp.hi[i])) {
          a = (qp.hi[i] - v) / s;
          side = 2;
        } else if (s < -negligible && std::isfinite(qp.lo[i])) {
          a = (qp.lo[i] - v) / s;
          side = 1;
        } else {
          continue;
        }
        a = std::max(a, 0.0);
        if (a < alpha) {  // strict: the smallest index wins ties (Bland)
          alpha = a;
          blocking = i;
          blocking_side = side;
        }
      }
    }
    y += alpha * d;
    if (blocking >= 0) {
      working[static_cast<std::size_t>(blocking)] = blocking_side;
      continue;
    }
    if (in_w.empty()) return step;
    // grad = C^T lambda; at an upper bound lambda <= 0, at a lower bound lambda >= 0.
    const Eigen::VectorXd grad = qp.F.transpose() * (qp.F * y - qp.f);
    const Eigen::VectorXd lambda = least_squares(C.transpose(), grad, method);
    const double tol = 1e-9 * (1.0 + grad.lpNorm<Eigen::Infinity>());
    Eigen::Index release = -1;
    for (std::size_t j = 0; j < in_w.size() && release < 0; ++j) {
      const int side = working[static_cast<std::size_t>(in_w[j])];
      const double l = lambda[static_cast<Eigen::Index>(j)];
      if ((side == 2 && l > tol) || (side == 1 && l < -tol)) release = in_w[j];
    }
    if (release < 0) return step;
    working[static_cast<std::size_t>(release)] = 0;
  }
  return -1;
}

/// All rows of a stack as dense rows, with their level.
struct DenseRows {
  Eigen::MatrixXd A;
  Eigen::VectorXd lo, hi;
  std::vector<int> level;
};

DenseRows dense_rows(const Stack& stack) {
  const BadInput bad = validate(stack);
  if (bad.reason != BadInputReason::kNone) {
    throw std::invalid_argument("solve_reference: bad stack at level " + std::to_string(bad.level) +
                                ", row " + std::to_string(bad.row));
  }
  int total = 0;
  for (const Level& level : stack.levels) total += level.rows();
  DenseRows out{Eigen::MatrixXd::Zero(total, stack.n), Eigen::VectorXd(total), Eigen::VectorXd(total), {}};
  int r = 0;
  for (int p = 0; p < static_cast<int>(stack.levels.size()); ++p) {
    const Level& level = stack.levels[static_cast<std::size_t>(p)];
    for (int i = 0; i < level.general_rows(); ++i, ++r) {
      out.A.row(r) = level.A.row(i);
      out.lo[r] = level.lb[i];
      out.hi[r] = level.ub[i];
      out.level.push_back(p);
    }
    for (int i = 0; i < level.bound_rows(); ++i, ++r) {
      out.A(r, level.bound_variable[i]) = 1.0;
      out.lo[r] = level.bound_lb[i];
      out.hi[r] = level.bound_ub[i];
      out.level.push_back(p);
    }
  }
  return out;
}

ReferenceResult solve_levels(const Stack& stack, Factorization method) {
  DenseRows rows = dense_rows(stack);
  const Eigen::Index n = stack.n;
  const Eigen::Index total = rows.A.rows();
  const Eigen::VectorXd x_ref = stack.x_ref.size() == 0 ? Eigen::VectorXd::Zero(n) : stack.x_ref;
  ReferenceResult result;
  result.x = x_ref;
  Eigen::VectorXd lo = rows.lo;  // relaxed as levels are finished
  Eigen::VectorXd hi = rows.hi;
  Eigen::Index begin = 0;
  for (int p = 0; p < static_cast<int>(stack.levels.size()); ++p) {
    Eigen::Index end = begin;
    while (end < total && rows.level[static_cast<std::size_t>(end)] == p) ++end;
    const Eigen::Index m = end - begin;
    DenseQp qp;
    qp.F = Eigen::MatrixXd::Zero(m, n + m);
    qp.F.rightCols(m).setIdentity();
    qp.f = Eigen::VectorXd::Zero(m);
    qp.G = Eigen::MatrixXd::Zero(end, n + m);
    qp.G.leftCols(n) = rows.A.topRows(end);
    qp.G.bottomRightCorner(m, m) = -Eigen::MatrixXd::Identity(m, m);
    qp.lo = lo.head(end);
    qp.hi = hi.head(end);
    Eigen::VectorXd y(n + m);
    y.head(n) = result.x;
    for (Eigen::Index i = 0; i < m; ++i) {
      const double v = rows.A.row(begin + i).dot(result.x);
      y[n + i] = v - std::clamp(v, rows.lo[begin + i], rows.hi[begin + i]);
    }
    const int steps = solve_dense_qp(qp, y, method);
    result.converged = result.converged && steps >= 0;
    result.iterations += std::max(steps, 0);
    result.x = y.head(n);
    for (Eigen::Index i = begin; i < end; ++i) {
      const double v = rows.A.row(i).dot(result.x);
      lo[i] = std::min(lo[i], v) - kRelaxation;
      hi[i] = std::max(hi[i], v) + kRelaxation;
    }
    begin = end;
  }
  DenseQp regularisation{Eigen::MatrixXd::Identity(n, n), x_ref, rows.A, lo, hi};
  const int steps = solve_dense_qp(regularisation, result.x, method);
  result.converged = result.converged && steps >= 0;
  result.iterations += std::max(steps, 0);
  result.violation = level_violations(stack, result.x);
  return result;
}

}  // namespace

ReferenceResult solve_reference(const Stack& stack) { return solve_levels(stack, Factorization::svd); }

ReferenceResult solve_plain_cascade(const Stack& stack) { return solve_levels(stack, Factorization::qr); }

}  // namespace apple::hqp
