#pragma once
// The path smoother's nonlinear program (docs/nav.md, "Path smoother"), apart from the solver that
// runs it, so that its derivatives can be tested against finite differences.
//
// The path is cut at its cusps into segments of one direction of travel. Segment j has nodes
// 0..N_j, a step h_j of arc length between them, and per node the state (x, y, theta, c): the
// reference point, the heading and the steering curvature c = tan(phi) / L. Travelling a distance
// s in direction d (+1 forwards, -1 backwards), the heading turns by d c s. Between two nodes the
// curvature is linear in s (the steering turns steadily), so the heading is quadratic:
//   theta(t)    = theta_i + d h (c_i t + (c_{i+1} - c_i) t^2 / 2),  t in [0, 1]
//   theta_{i+1} = theta_i + d h (c_i + c_{i+1}) / 2
//   p_{i+1}     = p_i + d h integral_0^1 (cos, sin)(theta(t)) dt   (3-point Gauss-Legendre)
// The cusps join the segments in pose;
// the curvature may jump there (the truck stands while it steers). The start and the goal are
// fixed through the variables' bounds.
//
// Objective: w_len sum_j rho_j N_j h_j + sum_j sum_i [ w_rate (c_{i+1} - c_i)^2 / h_j
//            + w_curv h_j (c_i^2 + c_{i+1}^2) / 2 ], rho_j the reverse factor of backward segments:
// the path length, the integral of the squared curvature rate and of the squared curvature.
// Constraints: the motion above, |c| <= c_max (bounds), |phi(c_{i+1}) - phi(c_i)| <= k h_j with
// phi(c) = atan(L c) the steering angle and k the steering rate limit over the design speed (the
// steering wheel turns at most that fast while the truck drives the path at that speed) and, for each node, each midpoint between nodes and each
// circle covering the footprint, clearance(centre) >= radius + margin (the clearance field),
// relaxed where the initial path is closer already so that it never gets closer than that.

#include <Eigen/Core>

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "apple/core/pose2.hpp"
#include "apple/nav/clearance_field.hpp"
#include "apple/nav/footprint.hpp"

namespace apple::nav::detail {

struct SmoothingSegment {
  bool reverse = false;
  std::vector<Eigen::Vector4d> nodes;  // the initial guess: (x, y, theta, c) per node, >= 2 nodes
  double step_m = 0.0;                 // its arc length between nodes, > 0
};

struct SmoothingCosts {
  double length = 1.0;           // per metre driven
  double reverse_factor = 2.0;   // on the length of backward segments
  double curvature = 0.5;        // per (1/m)^2 m
  double curvature_rate = 1.0;   // per (1/m^2)^2 m
};

struct SmoothingLimits {
  double max_curvature_per_m = 2.0;
  double wheelbase_m = 1.19;                    // phi = atan(wheelbase c)
  double max_steering_change_rad_per_m = 2.0;  // the steering rate limit over the design speed
  double min_step_m = 0.01;            // a node step never shrinks below this
  double clearance_margin_m = 0.02;    // beyond each covering circle's radius
  double clearance_horizon_m = 1.5;    // a circle farther than this from obstacles at the start gets no constraint
};

/// What a solver of a SmoothingProblem returns.
struct SmoothingSolve {
  enum class Outcome : std::uint8_t { kSolved, kBudgetSpent, kFailed };
  Outcome outcome = Outcome::kFailed;
  std::vector<double> x;   // the last iterate (the solution when kSolved)
  int iterations = 0;
  std::string message;     // the solver's final status, in words
};

/// The reference point's displacement over a step of `step_m` in direction `direction` (+1 or -1)
/// from heading `theta0`, the curvature going linearly from c0 to c1: the model's position update.
/// A part u of a step is the step of u step_m from c0 to c0 + u (c1 - c0).
[[nodiscard]] Eigen::Vector2d displacement(double direction, double step_m, double theta0, double c0, double c1);

class SmoothingProblem {
 public:
  /// The start and goal poses fix the first and last nodes; `start_curvature` the first
  /// curvature, and `end_straight` the last one to 0. The segments' initial nodes need not meet
  /// them: the solver moves the path there. Held by reference: `field`.
  SmoothingProblem(std::vector<SmoothingSegment> segments, const Pose2& start, double start_curvature, const Pose2& goal, bool end_straight,
                   std::vector<FootprintCircle> circles, const ClearanceField& field, const SmoothingCosts& costs,
                   const SmoothingLimits& limits);

  [[nodiscard]] int variable_count() const { return variable_count_; }
  [[nodiscard]] int constraint_count() const { return constraint_count_; }
  [[nodiscard]] int jacobian_nonzeros() const { return static_cast<int>(jacobian_rows_.size()); }
  [[nodiscard]] int hessian_nonzeros() const { return static_cast<int>(hessian_rows_.size()); }
  [[nodiscard]] int segment_count() const { return static_cast<int>(segments_.size()); }
  [[nodiscard]] int collision_constraint_count() const { return static_cast<int>(collision_rows_.size()); }

  /// Bounds (x_lower == x_upper for the fixed start and goal) and the initial point.
  void variable_bounds(std::span<double> lower, std::span<double> upper) const;
  void constraint_bounds(std::span<double> lower, std::span<double> upper) const;
  void initial_point(std::span<double> x) const;

  [[nodiscard]] double objective(std::span<const double> x) const;
  void objective_gradient(std::span<const double> x, std::span<double> gradient) const;
  void constraints(std::span<const double> x, std::span<double> g) const;
  /// Triplets (row, column) of the constraints' Jacobian; values in the same order.
  void jacobian_structure(std::span<int> rows, std::span<int> columns) const;
  void jacobian_values(std::span<const double> x, std::span<double> values) const;
  /// The lower triangle (row >= column) of the Lagrangian's Hessian, each entry once:
  /// objective_factor * Hessian(f) + sum_k multipliers_k Hessian(g_k). The clearance field's own
  /// second derivatives are left out (it is piecewise bilinear), the rest is exact.
  void hessian_structure(std::span<int> rows, std::span<int> columns) const;
  void hessian_values(std::span<const double> x, double objective_factor, std::span<const double> multipliers,
                      std::span<double> values) const;

  /// Index of segment j's step and of node i's state component k (0 x, 1 y, 2 theta, 3 c).
  [[nodiscard]] int step_index(int j) const { return offsets_[static_cast<std::size_t>(j)]; }
  [[nodiscard]] int node_index(int j, int i, int k) const { return offsets_[static_cast<std::size_t>(j)] + 1 + 4 * i + k; }
  [[nodiscard]] int node_count(int j) const { return static_cast<int>(segments_[static_cast<std::size_t>(j)].nodes.size()); }
  [[nodiscard]] bool reverse(int j) const { return segments_[static_cast<std::size_t>(j)].reverse; }

 private:
  // A circle's clearance at a node, or midway between the node and the next (the mean of the
  // circle's centres there: off the true midpoint by the sagitta of the centre's path, mm).
  struct CollisionRow {
    int segment = 0;
    int node = 0;
    int circle = 0;
    bool midpoint = false;
    double lower_m = 0.0;
  };
  // Calls emit(row, column, value) for every Jacobian entry, always in the same order.
  template <typename Emit>
  void visit_jacobian(std::span<const double> x, Emit&& emit) const;
  // Calls add(row, column, value) for every second-derivative term, always in the same order.
  template <typename Add>
  void visit_hessian(std::span<const double> x, double objective_factor, std::span<const double> multipliers, Add&& add) const;
  [[nodiscard]] Eigen::Vector2d offset(int circle) const {
    const FootprintCircle& c = circles_[static_cast<std::size_t>(circle)];
    return {c.x_m, c.y_m};
  }
  [[nodiscard]] Eigen::Vector2d circle_centre(std::span<const double> x, int j, int i, int k) const;
  [[nodiscard]] Eigen::Vector2d checked_point(std::span<const double> x, const CollisionRow& row) const;

  std::vector<SmoothingSegment> segments_;
  Pose2 start_;
  double start_curvature_ = 0.0;
  Pose2 goal_;
  bool end_straight_ = true;
  std::vector<FootprintCircle> circles_;
  const ClearanceField* field_ = nullptr;
  SmoothingCosts costs_;
  SmoothingLimits limits_;
  std::vector<int> offsets_;            // per segment: index of its step
  int variable_count_ = 0;
  int motion_rows_ = 0;                 // 5 per interval: theta, x, y, rate up, rate down
  int link_rows_ = 0;                   // 3 per cusp
  int constraint_count_ = 0;
  std::vector<CollisionRow> collision_rows_;
  std::vector<int> jacobian_rows_;
  std::vector<int> jacobian_columns_;
  std::vector<int> hessian_rows_;
  std::vector<int> hessian_columns_;
  std::vector<int> hessian_slot_of_term_;  // visit_hessian's k-th term goes to this entry
};

}  // namespace apple::nav::detail
