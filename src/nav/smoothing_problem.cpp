#include "smoothing_problem.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <numbers>
#include <unordered_map>
#include <utility>

namespace apple::nav::detail {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

// Gauss-Legendre nodes and weights on [0, 1], 3 points: the position integral below is exact far
// beyond the optimiser's tolerance for the turns of one step.
constexpr double kGaussT[3] = {0.5 - 0.3872983346207417, 0.5, 0.5 + 0.3872983346207417};
constexpr double kGaussW[3] = {5.0 / 18.0, 8.0 / 18.0, 5.0 / 18.0};

// One step's displacement D = d h sum_k w_k (cos, sin)(phi_k), phi_k = theta0 + d h (alpha_k c0 +
// beta_k c1): the integral of the heading direction when the curvature goes linearly from c0 to
// c1 over the step h, the heading being theta0 + d h (c0 t + (c1 - c0) t^2 / 2) at fraction t.
// Derivatives in z = (h, theta0, c0, c1).
struct Step {
  Eigen::Vector2d value = Eigen::Vector2d::Zero();
  Eigen::Matrix<double, 2, 4> d_z = Eigen::Matrix<double, 2, 4>::Zero();
  Eigen::Matrix4d hessian[2] = {Eigen::Matrix4d::Zero(), Eigen::Matrix4d::Zero()};  // of x and of y
};
Step step(double d, double h, double theta0, double c0, double c1) {
  Step out;
  Eigen::Vector2d g = Eigen::Vector2d::Zero();           // sum w E
  Eigen::Matrix<double, 2, 4> dg = Eigen::Matrix<double, 2, 4>::Zero();  // sum w E' phi_z
  for (int k = 0; k < 3; ++k) {
    const double t = kGaussT[k];
    const double alpha = t - 0.5 * t * t;
    const double beta = 0.5 * t * t;
    const double phi = theta0 + d * h * (alpha * c0 + beta * c1);
    const Eigen::Vector2d e(std::cos(phi), std::sin(phi));
    const Eigen::Vector2d de(-e.y(), e.x());
    const Eigen::Vector4d phi_z(d * (alpha * c0 + beta * c1), 1.0, d * h * alpha, d * h * beta);
    Eigen::Matrix4d phi_zz = Eigen::Matrix4d::Zero();
    phi_zz(0, 2) = phi_zz(2, 0) = d * alpha;
    phi_zz(0, 3) = phi_zz(3, 0) = d * beta;
    g += kGaussW[k] * e;
    dg += kGaussW[k] * de * phi_z.transpose();
    for (int r = 0; r < 2; ++r) out.hessian[r] += d * h * kGaussW[k] * (-e[r] * phi_z * phi_z.transpose() + de[r] * phi_zz);
  }
  out.value = d * h * g;
  out.d_z = d * h * dg;
  out.d_z.col(0) += d * g;
  for (int r = 0; r < 2; ++r) {
    // The product rule's terms in h: d (dG/dz_a delta_bh + dG/dz_b delta_ah).
    out.hessian[r].row(0) += d * dg.row(r);
    out.hessian[r].col(0) += d * dg.row(r).transpose();
  }
  return out;
}

// The steering angle phi = atan(L c) of a curvature c, with its first two derivatives in c.
struct Steering {
  double f = 0.0;
  double d1 = 0.0;
  double d2 = 0.0;
};
Steering steering(double wheelbase_m, double c) {
  const double q = 1.0 + wheelbase_m * wheelbase_m * c * c;
  return {std::atan(wheelbase_m * c), wheelbase_m / q, -2.0 * wheelbase_m * wheelbase_m * wheelbase_m * c / (q * q)};
}

}  // namespace

Eigen::Vector2d displacement(double direction, double step_m, double theta0, double c0, double c1) {
  return step(direction, step_m, theta0, c0, c1).value;
}

Eigen::Vector2d SmoothingProblem::checked_point(std::span<const double> x, const CollisionRow& row) const {
  const Eigen::Vector2d at_node = circle_centre(x, row.segment, row.node, row.circle);
  return row.midpoint ? Eigen::Vector2d(0.5 * (at_node + circle_centre(x, row.segment, row.node + 1, row.circle))) : at_node;
}

Eigen::Vector2d SmoothingProblem::circle_centre(std::span<const double> x, int j, int i, int k) const {
  const Eigen::Vector2d p(x[static_cast<std::size_t>(node_index(j, i, 0))], x[static_cast<std::size_t>(node_index(j, i, 1))]);
  return p + Eigen::Rotation2Dd(x[static_cast<std::size_t>(node_index(j, i, 2))]) * offset(k);
}

template <typename Emit>
void SmoothingProblem::visit_jacobian(std::span<const double> x, Emit&& emit) const {
  auto at = [&](int index) { return x[static_cast<std::size_t>(index)]; };
  int row = 0;
  const double k_rate = limits_.max_steering_change_rad_per_m;
  for (int j = 0; j < segment_count(); ++j) {
    const double d = reverse(j) ? -1.0 : 1.0;
    const int hi = step_index(j);
    const double h = at(hi);
    for (int i = 0; i + 1 < node_count(j); ++i, row += 5) {
      const double c0 = at(node_index(j, i, 3));
      const double c1 = at(node_index(j, i + 1, 3));
      const Step move = step(d, h, at(node_index(j, i, 2)), c0, c1);
      const int z[4] = {hi, node_index(j, i, 2), node_index(j, i, 3), node_index(j, i + 1, 3)};
      emit(row, node_index(j, i, 2), -1.0);
      emit(row, node_index(j, i + 1, 2), 1.0);
      emit(row, hi, -d * 0.5 * (c0 + c1));
      emit(row, node_index(j, i, 3), -d * 0.5 * h);
      emit(row, node_index(j, i + 1, 3), -d * 0.5 * h);
      for (int k = 0; k < 2; ++k) {
        emit(row + 1 + k, node_index(j, i, k), -1.0);
        emit(row + 1 + k, node_index(j, i + 1, k), 1.0);
        for (int a = 0; a < 4; ++a) emit(row + 1 + k, z[a], -move.d_z(k, a));
      }
      for (int k = 0; k < 2; ++k) {
        emit(row + 3 + k, node_index(j, i, 3), -steering(limits_.wheelbase_m, c0).d1);
        emit(row + 3 + k, node_index(j, i + 1, 3), steering(limits_.wheelbase_m, c1).d1);
        emit(row + 3 + k, hi, k == 0 ? -k_rate : k_rate);
      }
    }
  }
  for (int j = 0; j + 1 < segment_count(); ++j) {
    const int last = node_count(j) - 1;
    for (int k = 0; k < 3; ++k, ++row) {
      emit(row, node_index(j, last, k), 1.0);
      emit(row, node_index(j + 1, 0, k), -1.0);
    }
  }
  for (const CollisionRow& c : collision_rows_) {
    const Clearance clearance = field_->at(checked_point(x, c));
    for (int q = 0; q < (c.midpoint ? 2 : 1); ++q) {
      const int node = c.node + q;
      const double weight = c.midpoint ? 0.5 : 1.0;
      // d centre / d theta: the circle's offset turned a further quarter turn.
      const Eigen::Vector2d d_centre = Eigen::Rotation2Dd(at(node_index(c.segment, node, 2)) + 0.5 * std::numbers::pi) * offset(c.circle);
      emit(row, node_index(c.segment, node, 0), weight * clearance.gradient.x());
      emit(row, node_index(c.segment, node, 1), weight * clearance.gradient.y());
      emit(row, node_index(c.segment, node, 2), weight * clearance.gradient.dot(d_centre));
    }
    ++row;
  }
}

template <typename Add>
void SmoothingProblem::visit_hessian(std::span<const double> x, double objective_factor, std::span<const double> multipliers, Add&& add) const {
  auto at = [&](int index) { return x[static_cast<std::size_t>(index)]; };
  int row = 0;
  const double wr = objective_factor * costs_.curvature_rate;
  const double wc = objective_factor * costs_.curvature;
  for (int j = 0; j < segment_count(); ++j) {
    const double d = reverse(j) ? -1.0 : 1.0;
    const int hi = step_index(j);
    const double h = at(hi);
    for (int i = 0; i + 1 < node_count(j); ++i, row += 5) {
      const int ic0 = node_index(j, i, 3);
      const int ic1 = node_index(j, i + 1, 3);
      const int it0 = node_index(j, i, 2);
      const double c0 = at(ic0);
      const double c1 = at(ic1);
      const double u = c1 - c0;
      // The objective's curvature rate and curvature terms.
      add(ic0, ic0, 2.0 * wr / h + wc * h);
      add(ic1, ic1, 2.0 * wr / h + wc * h);
      add(ic1, ic0, -2.0 * wr / h);
      add(hi, hi, 2.0 * wr * u * u / (h * h * h));
      // The steering rate rows: phi(c_{i+1}) - phi(c_i).
      const double l_rate = multipliers[static_cast<std::size_t>(row + 3)] + multipliers[static_cast<std::size_t>(row + 4)];
      add(ic0, ic0, -l_rate * steering(limits_.wheelbase_m, c0).d2);
      add(ic1, ic1, l_rate * steering(limits_.wheelbase_m, c1).d2);
      // The heading row, bilinear in h and the curvatures.
      const double lt = multipliers[static_cast<std::size_t>(row)];
      add(ic0, hi, 2.0 * wr * u / (h * h) + wc * c0 - lt * d * 0.5);
      add(ic1, hi, -2.0 * wr * u / (h * h) + wc * c1 - lt * d * 0.5);
      // The position rows: minus the step's second derivatives.
      const Step move = step(d, h, at(it0), c0, c1);
      const Eigen::Matrix4d weighted =
          -(multipliers[static_cast<std::size_t>(row + 1)] * move.hessian[0] + multipliers[static_cast<std::size_t>(row + 2)] * move.hessian[1]);
      const int z[4] = {hi, it0, ic0, ic1};
      for (int a = 0; a < 4; ++a) {
        for (int b = 0; b <= a; ++b) add(z[a], z[b], weighted(a, b));
      }
    }
  }
  row += link_rows_;
  for (const CollisionRow& c : collision_rows_) {
    const Clearance clearance = field_->at(checked_point(x, c));
    for (int q = 0; q < (c.midpoint ? 2 : 1); ++q) {
      const int it = node_index(c.segment, c.node + q, 2);
      const double weight = c.midpoint ? 0.5 : 1.0;
      // d^2 centre / d theta^2 = -(the circle's offset turned by theta).
      const Eigen::Vector2d dd_centre = -(Eigen::Rotation2Dd(at(it)) * offset(c.circle));
      add(it, it, weight * multipliers[static_cast<std::size_t>(row)] * clearance.gradient.dot(dd_centre));
    }
    ++row;
  }
}

SmoothingProblem::SmoothingProblem(std::vector<SmoothingSegment> segments, const Pose2& start, double start_curvature, const Pose2& goal,
                                   bool end_straight, std::vector<FootprintCircle> circles, const ClearanceField& field,
                                   const SmoothingCosts& costs, const SmoothingLimits& limits)
    : segments_(std::move(segments)),
      start_(start),
      start_curvature_(start_curvature),
      goal_(goal),
      end_straight_(end_straight),
      circles_(std::move(circles)),
      field_(&field),
      costs_(costs),
      limits_(limits) {
  assert(!segments_.empty());
  for (const SmoothingSegment& s : segments_) {
    assert(s.nodes.size() >= 2 && s.step_m > 0.0);
    offsets_.push_back(variable_count_);
    variable_count_ += 1 + 4 * static_cast<int>(s.nodes.size());
    motion_rows_ += 5 * (static_cast<int>(s.nodes.size()) - 1);
  }
  link_rows_ = 3 * (segment_count() - 1);
  // Clearance constraints at the nodes and between them where an obstacle is near at the start;
  // never at the fixed ends.
  std::vector<double> x(static_cast<std::size_t>(variable_count_));
  initial_point(x);
  for (int j = 0; j < segment_count(); ++j) {
    for (int i = 0; i < node_count(j); ++i) {
      for (const bool midpoint : {false, true}) {
        if (midpoint && i + 1 == node_count(j)) continue;
        if (!midpoint && ((j == 0 && i == 0) || (j + 1 == segment_count() && i + 1 == node_count(j)))) continue;
        for (int k = 0; k < static_cast<int>(circles_.size()); ++k) {
          CollisionRow row{.segment = j, .node = i, .circle = k, .midpoint = midpoint};
          const double clearance = field_->at(checked_point(x, row)).distance_m;
          const double wanted = circles_[static_cast<std::size_t>(k)].radius_m + limits_.clearance_margin_m;
          if (clearance > wanted + limits_.clearance_horizon_m) continue;
          row.lower_m = std::min(wanted, clearance);
          collision_rows_.push_back(row);
        }
      }
    }
  }
  constraint_count_ = motion_rows_ + link_rows_ + static_cast<int>(collision_rows_.size());
  visit_jacobian(x, [&](int r, int c, double) {
    jacobian_rows_.push_back(r);
    jacobian_columns_.push_back(c);
  });
  // The Hessian's terms, merged into one entry per (row, column).
  std::unordered_map<long long, int> slot_of_entry;
  const std::vector<double> multipliers(static_cast<std::size_t>(constraint_count_), 1.0);
  visit_hessian(x, 1.0, multipliers, [&](int r, int c, double) {
    if (r < c) std::swap(r, c);
    const long long key = static_cast<long long>(r) * variable_count_ + c;
    auto [it, inserted] = slot_of_entry.try_emplace(key, static_cast<int>(hessian_rows_.size()));
    if (inserted) {
      hessian_rows_.push_back(r);
      hessian_columns_.push_back(c);
    }
    hessian_slot_of_term_.push_back(it->second);
  });
}

void SmoothingProblem::variable_bounds(std::span<double> lower, std::span<double> upper) const {
  for (int j = 0; j < segment_count(); ++j) {
    lower[static_cast<std::size_t>(step_index(j))] = limits_.min_step_m;
    upper[static_cast<std::size_t>(step_index(j))] = kInfinity;
    for (int i = 0; i < node_count(j); ++i) {
      for (int k = 0; k < 3; ++k) {
        lower[static_cast<std::size_t>(node_index(j, i, k))] = -kInfinity;
        upper[static_cast<std::size_t>(node_index(j, i, k))] = kInfinity;
      }
      lower[static_cast<std::size_t>(node_index(j, i, 3))] = -limits_.max_curvature_per_m;
      upper[static_cast<std::size_t>(node_index(j, i, 3))] = limits_.max_curvature_per_m;
    }
  }
  auto fix = [&](int index, double value) {
    lower[static_cast<std::size_t>(index)] = value;
    upper[static_cast<std::size_t>(index)] = value;
  };
  fix(node_index(0, 0, 0), start_.x_m);
  fix(node_index(0, 0, 1), start_.y_m);
  fix(node_index(0, 0, 2), start_.theta_rad);
  fix(node_index(0, 0, 3), start_curvature_);
  const int last = segment_count() - 1;
  const int end = node_count(last) - 1;
  fix(node_index(last, end, 0), goal_.x_m);
  fix(node_index(last, end, 1), goal_.y_m);
  fix(node_index(last, end, 2), goal_.theta_rad);
  if (end_straight_) fix(node_index(last, end, 3), 0.0);
}

void SmoothingProblem::constraint_bounds(std::span<double> lower, std::span<double> upper) const {
  int row = 0;
  for (int j = 0; j < segment_count(); ++j) {
    for (int i = 0; i + 1 < node_count(j); ++i, row += 5) {
      for (int k = 0; k < 3; ++k) lower[static_cast<std::size_t>(row + k)] = upper[static_cast<std::size_t>(row + k)] = 0.0;
      lower[static_cast<std::size_t>(row + 3)] = -kInfinity;  // phi(c_{i+1}) - phi(c_i) - k h <= 0
      upper[static_cast<std::size_t>(row + 3)] = 0.0;
      lower[static_cast<std::size_t>(row + 4)] = 0.0;  // phi(c_{i+1}) - phi(c_i) + k h >= 0
      upper[static_cast<std::size_t>(row + 4)] = kInfinity;
    }
  }
  for (int k = 0; k < link_rows_; ++k, ++row) lower[static_cast<std::size_t>(row)] = upper[static_cast<std::size_t>(row)] = 0.0;
  for (const CollisionRow& c : collision_rows_) {
    lower[static_cast<std::size_t>(row)] = c.lower_m;
    upper[static_cast<std::size_t>(row)] = kInfinity;
    ++row;
  }
}

void SmoothingProblem::initial_point(std::span<double> x) const {
  for (int j = 0; j < segment_count(); ++j) {
    const SmoothingSegment& s = segments_[static_cast<std::size_t>(j)];
    x[static_cast<std::size_t>(step_index(j))] = s.step_m;
    for (int i = 0; i < node_count(j); ++i) {
      for (int k = 0; k < 4; ++k) x[static_cast<std::size_t>(node_index(j, i, k))] = s.nodes[static_cast<std::size_t>(i)][k];
    }
  }
}

double SmoothingProblem::objective(std::span<const double> x) const {
  double f = 0.0;
  for (int j = 0; j < segment_count(); ++j) {
    const double h = x[static_cast<std::size_t>(step_index(j))];
    f += costs_.length * (reverse(j) ? costs_.reverse_factor : 1.0) * (node_count(j) - 1) * h;
    for (int i = 0; i + 1 < node_count(j); ++i) {
      const double c0 = x[static_cast<std::size_t>(node_index(j, i, 3))];
      const double c1 = x[static_cast<std::size_t>(node_index(j, i + 1, 3))];
      f += costs_.curvature_rate * (c1 - c0) * (c1 - c0) / h + costs_.curvature * h * 0.5 * (c0 * c0 + c1 * c1);
    }
  }
  return f;
}

void SmoothingProblem::objective_gradient(std::span<const double> x, std::span<double> gradient) const {
  std::fill(gradient.begin(), gradient.end(), 0.0);
  for (int j = 0; j < segment_count(); ++j) {
    const auto hi = static_cast<std::size_t>(step_index(j));
    const double h = x[hi];
    gradient[hi] += costs_.length * (reverse(j) ? costs_.reverse_factor : 1.0) * (node_count(j) - 1);
    for (int i = 0; i + 1 < node_count(j); ++i) {
      const auto i0 = static_cast<std::size_t>(node_index(j, i, 3));
      const auto i1 = static_cast<std::size_t>(node_index(j, i + 1, 3));
      const double c0 = x[i0];
      const double c1 = x[i1];
      const double u = c1 - c0;
      gradient[i0] += -2.0 * costs_.curvature_rate * u / h + costs_.curvature * h * c0;
      gradient[i1] += 2.0 * costs_.curvature_rate * u / h + costs_.curvature * h * c1;
      gradient[hi] += -costs_.curvature_rate * u * u / (h * h) + costs_.curvature * 0.5 * (c0 * c0 + c1 * c1);
    }
  }
}

void SmoothingProblem::constraints(std::span<const double> x, std::span<double> g) const {
  auto at = [&](int index) { return x[static_cast<std::size_t>(index)]; };
  int row = 0;
  for (int j = 0; j < segment_count(); ++j) {
    const double d = reverse(j) ? -1.0 : 1.0;
    const double h = at(step_index(j));
    for (int i = 0; i + 1 < node_count(j); ++i, row += 5) {
      const double t0 = at(node_index(j, i, 2));
      const double t1 = at(node_index(j, i + 1, 2));
      const double c0 = at(node_index(j, i, 3));
      const double c1 = at(node_index(j, i + 1, 3));
      const Eigen::Vector2d move = step(d, h, t0, c0, c1).value;
      g[static_cast<std::size_t>(row)] = t1 - t0 - d * h * 0.5 * (c0 + c1);
      g[static_cast<std::size_t>(row + 1)] = at(node_index(j, i + 1, 0)) - at(node_index(j, i, 0)) - move.x();
      g[static_cast<std::size_t>(row + 2)] = at(node_index(j, i + 1, 1)) - at(node_index(j, i, 1)) - move.y();
      const double turned = steering(limits_.wheelbase_m, c1).f - steering(limits_.wheelbase_m, c0).f;
      g[static_cast<std::size_t>(row + 3)] = turned - limits_.max_steering_change_rad_per_m * h;
      g[static_cast<std::size_t>(row + 4)] = turned + limits_.max_steering_change_rad_per_m * h;
    }
  }
  for (int j = 0; j + 1 < segment_count(); ++j) {
    const int last = node_count(j) - 1;
    for (int k = 0; k < 3; ++k, ++row) g[static_cast<std::size_t>(row)] = at(node_index(j, last, k)) - at(node_index(j + 1, 0, k));
  }
  for (const CollisionRow& c : collision_rows_) {
    g[static_cast<std::size_t>(row++)] = field_->at(checked_point(x, c)).distance_m;
  }
}

void SmoothingProblem::jacobian_structure(std::span<int> rows, std::span<int> columns) const {
  std::copy(jacobian_rows_.begin(), jacobian_rows_.end(), rows.begin());
  std::copy(jacobian_columns_.begin(), jacobian_columns_.end(), columns.begin());
}

void SmoothingProblem::jacobian_values(std::span<const double> x, std::span<double> values) const {
  std::size_t n = 0;
  visit_jacobian(x, [&](int, int, double value) { values[n++] = value; });
}

void SmoothingProblem::hessian_structure(std::span<int> rows, std::span<int> columns) const {
  std::copy(hessian_rows_.begin(), hessian_rows_.end(), rows.begin());
  std::copy(hessian_columns_.begin(), hessian_columns_.end(), columns.begin());
}

void SmoothingProblem::hessian_values(std::span<const double> x, double objective_factor, std::span<const double> multipliers,
                                      std::span<double> values) const {
  std::fill(values.begin(), values.end(), 0.0);
  std::size_t term = 0;
  visit_hessian(x, objective_factor, multipliers,
                [&](int, int, double value) { values[static_cast<std::size_t>(hessian_slot_of_term_[term++])] += value; });
}

}  // namespace apple::nav::detail
