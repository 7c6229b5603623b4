#include "apple/nav/path_smoother.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <variant>

#include "apple/nav/clearance_field.hpp"
#include "smoothing_interior_point.hpp"
#include "smoothing_ipopt.hpp"
#include "smoothing_problem.hpp"

namespace apple::nav {
namespace {

using Clock = std::chrono::steady_clock;

// Constraint tolerance of the optimiser: metres and radians, far below the 1 cm and 0.3 deg asked of the end.
constexpr double kTolerance = 1e-7;
// The initial guess's ends are moved onto the start and the goal over this distance.
constexpr double kEndBlend_m = 2.0;

void validate(const SmootherConfig& c, const interfaces::TricycleGeometry& geometry, const interfaces::TricycleLimits& limits) {
  auto require = [](bool ok, const char* field, double value, const char* wanted) {
    if (!ok) throw std::invalid_argument(fmt::format("SmootherConfig.{} = {}: must be {}", field, value, wanted));
  };
  require(std::isfinite(c.node_spacing_m) && c.node_spacing_m >= 0.02, "node_spacing_m", c.node_spacing_m, ">= 0.02");
  require(std::isfinite(c.design_speed_m_s) && c.design_speed_m_s > 0.0, "design_speed_m_s", c.design_speed_m_s, "> 0");
  require(c.max_steering_rad > 0.0 && c.max_steering_rad < 1.5, "max_steering_rad", c.max_steering_rad, "in (0, 1.5)");
  require(std::isfinite(c.clearance_margin_m) && c.clearance_margin_m >= 0.0, "clearance_margin_m", c.clearance_margin_m, ">= 0");
  require(std::isfinite(c.clearance_horizon_m) && c.clearance_horizon_m >= 0.0, "clearance_horizon_m", c.clearance_horizon_m, ">= 0");
  require(std::isfinite(c.reverse_cost_factor) && c.reverse_cost_factor >= 1.0, "reverse_cost_factor", c.reverse_cost_factor, ">= 1");
  require(std::isfinite(c.curvature_weight) && c.curvature_weight >= 0.0, "curvature_weight", c.curvature_weight, ">= 0");
  require(std::isfinite(c.curvature_rate_weight) && c.curvature_rate_weight > 0.0, "curvature_rate_weight", c.curvature_rate_weight, "> 0");
  require(std::isfinite(c.time_budget_s) && c.time_budget_s > 0.0, "time_budget_s", c.time_budget_s, "> 0");
  require(c.max_iterations >= 1, "max_iterations", c.max_iterations, ">= 1");
  require(c.solver == SmootherSolver::kInteriorPoint || c.solver == SmootherSolver::kIpopt, "solver", static_cast<int>(c.solver),
          "kInteriorPoint or kIpopt");
  require(std::isfinite(c.output_spacing_m) && c.output_spacing_m > 0.0, "output_spacing_m", c.output_spacing_m, "> 0");
  if (!(std::isfinite(geometry.wheelbase_m) && geometry.wheelbase_m > 0.0)) {
    throw std::invalid_argument(fmt::format("PathSmoother: wheelbase {} m is not > 0", geometry.wheelbase_m));
  }
  if (!(std::isfinite(limits.max_steering_rate_rad_s) && limits.max_steering_rate_rad_s > 0.0)) {
    throw std::invalid_argument(fmt::format("PathSmoother: steering rate limit {} rad/s is not > 0", limits.max_steering_rate_rad_s));
  }
}

bool finite(const Pose2& p) { return std::isfinite(p.x_m) && std::isfinite(p.y_m) && std::isfinite(p.theta_rad); }

// The angle equal to `angle` modulo a full turn that is nearest to `reference`.
double unwrap_near(double angle, double reference) { return reference + wrap_angle(angle - reference); }

// The path cut at its changes of direction, each run resampled at equal arc length: the
// optimiser's initial guess. The cusp's point starts the next run too.
std::vector<detail::SmoothingSegment> initial_segments(std::span<const PathPoint> path, double wheelbase_m, double spacing_m) {
  std::vector<detail::SmoothingSegment> segments;
  std::size_t begin = 0;
  double theta = path.front().pose.theta_rad;
  while (begin + 1 < path.size()) {
    const bool reverse = path[begin + 1].reverse;
    std::size_t end = begin + 1;
    while (end + 1 < path.size() && path[end + 1].reverse == reverse) ++end;
    // Arc lengths and continuous headings of the run's points.
    std::vector<double> s{0.0};
    std::vector<Eigen::Vector4d> points;
    for (std::size_t k = begin; k <= end; ++k) {
      const PathPoint& p = path[k];
      theta = unwrap_near(p.pose.theta_rad, theta);
      if (k > begin) s.push_back(s.back() + std::hypot(p.pose.x_m - path[k - 1].pose.x_m, p.pose.y_m - path[k - 1].pose.y_m));
      points.emplace_back(p.pose.x_m, p.pose.y_m, theta, std::tan(p.steering_rad) / wheelbase_m);
    }
    const double length = s.back();
    const int intervals = std::max(2, static_cast<int>(std::lround(length / spacing_m)));
    detail::SmoothingSegment segment{.reverse = reverse, .nodes = {}, .step_m = std::max(length / intervals, 1e-3)};
    std::size_t k = 0;
    for (int i = 0; i <= intervals; ++i) {
      const double at = length * i / intervals;
      while (k + 2 < s.size() && s[k + 1] < at) ++k;
      const double span = s[k + 1] - s[k];
      const double t = span > 0.0 ? std::clamp((at - s[k]) / span, 0.0, 1.0) : 0.0;
      segment.nodes.push_back((1.0 - t) * points[k] + t * points[k + 1]);
    }
    segments.push_back(std::move(segment));
    begin = end;
  }
  return segments;
}

// The lattice path starts and ends at the lattice states nearest to the start and the goal. The
// initial guess is moved onto them by their offsets, fading linearly to nothing over `blend_m`
// from each end (within the first and the last segment), so that it starts nearly consistent
// with the model instead of leaving the solver a jump to absorb in one step.
void blend_in_ends(std::vector<detail::SmoothingSegment>& segments, const Eigen::Vector3d& start, const Eigen::Vector3d& goal, double blend_m) {
  auto blend = [&](detail::SmoothingSegment& segment, const Eigen::Vector3d& offset, bool from_end) {
    const int n = static_cast<int>(segment.nodes.size());
    for (int i = 0; i < n; ++i) {
      const double s = segment.step_m * (from_end ? n - 1 - i : i);
      if (s >= blend_m) continue;
      segment.nodes[static_cast<std::size_t>(i)].head<3>() += (1.0 - s / blend_m) * offset;
    }
  };
  const Eigen::Vector3d start_offset = start - segments.front().nodes.front().head<3>();
  const Eigen::Vector3d goal_offset = goal - segments.back().nodes.back().head<3>();
  blend(segments.front(), start_offset, false);
  blend(segments.back(), goal_offset, true);
}

}  // namespace

const char* to_string(SmoothStatus status) {
  switch (status) {
    case SmoothStatus::kSmoothed: return "smoothed";
    case SmoothStatus::kNotFinite: return "not finite";
    case SmoothStatus::kNoPath: return "no path";
    case SmoothStatus::kSolverFailed: return "solver failed";
    case SmoothStatus::kBudgetSpent: return "budget spent";
    case SmoothStatus::kCollides: return "collides";
  }
  return "unknown";
}

struct PathSmoother::Impl {
  Impl(const CollisionGrid& g, const Footprint& f, const interfaces::TricycleGeometry& geo, const interfaces::TricycleLimits& lim,
       const SmootherConfig& c)
      : grid(&g), footprint(f), geometry(geo), limits(lim), config(c), circles(covering_circles(f, c.max_disc_bulge_m)), field(g),
        solver(make_solver(c)) {}

  using Solver = std::variant<detail::InteriorPointSmoothingSolver, detail::IpoptSmoothingSolver>;
  static Solver make_solver(const SmootherConfig& c) {
    if (c.solver == SmootherSolver::kIpopt) return Solver(std::in_place_type<detail::IpoptSmoothingSolver>, c.max_iterations, kTolerance);
    return Solver(std::in_place_type<detail::InteriorPointSmoothingSolver>, c.max_iterations, kTolerance);
  }

  const CollisionGrid* grid;
  Footprint footprint;
  interfaces::TricycleGeometry geometry;
  interfaces::TricycleLimits limits;
  SmootherConfig config;
  std::vector<FootprintCircle> circles;
  ClearanceField field;
  Solver solver;

  // The optimised nodes as points along the arcs between them, at most output_spacing_m apart.
  [[nodiscard]] std::vector<PathPoint> points_of(const detail::SmoothingProblem& problem, const std::vector<double>& x) const {
    std::vector<PathPoint> points;
    const double L = geometry.wheelbase_m;
    for (int j = 0; j < problem.segment_count(); ++j) {
      const double d = problem.reverse(j) ? -1.0 : 1.0;
      const double h = x[static_cast<std::size_t>(problem.step_index(j))];
      const int pieces = std::max(1, static_cast<int>(std::ceil(h / config.output_spacing_m)));
      auto node = [&](int i, int k) { return x[static_cast<std::size_t>(problem.node_index(j, i, k))]; };
      if (j == 0) {
        points.push_back({.pose = {node(0, 0), node(0, 1), node(0, 2)}, .steering_rad = std::atan(L * node(0, 3)), .reverse = problem.reverse(j)});
      }
      for (int i = 0; i + 1 < problem.node_count(j); ++i) {
        for (int q = 1; q <= pieces; ++q) {
          const double u = static_cast<double>(q) / pieces;
          const double c = (1.0 - u) * node(i, 3) + u * node(i + 1, 3);
          const Eigen::Vector2d moved = detail::displacement(d, u * h, node(i, 2), node(i, 3), c);
          points.push_back({.pose = {node(i, 0) + moved.x(), node(i, 1) + moved.y(), node(i, 2) + d * u * h * 0.5 * (node(i, 3) + c)},
                            .steering_rad = std::atan(L * c),
                            .reverse = problem.reverse(j)});
        }
      }
    }
    return points;
  }
};

PathSmoother::PathSmoother(const CollisionGrid& grid, const Footprint& footprint, const interfaces::TricycleGeometry& geometry,
                           const interfaces::TricycleLimits& limits, const SmootherConfig& config) {
  validate(config, geometry, limits);
  validate_footprint(footprint);
  impl_ = std::make_unique<Impl>(grid, footprint, geometry, limits, config);
}

PathSmoother::~PathSmoother() = default;
PathSmoother::PathSmoother(PathSmoother&&) noexcept = default;
PathSmoother& PathSmoother::operator=(PathSmoother&&) noexcept = default;

void PathSmoother::grid_changed() { impl_->field = ClearanceField(*impl_->grid); }

SmoothedPath PathSmoother::smooth(std::span<const PathPoint> path, const Pose2& start, const Pose2& goal, double start_steering_rad) {
  const Clock::time_point began = Clock::now();
  const SmootherConfig& config = impl_->config;
  SmoothedPath result;
  auto finish = [&](SmoothStatus status) {
    result.status = status;
    for (std::size_t k = 0; k < result.points.size(); ++k) {
      if (k > 0) result.length_m += std::hypot(result.points[k].pose.x_m - result.points[k - 1].pose.x_m, result.points[k].pose.y_m - result.points[k - 1].pose.y_m);
      result.max_abs_steering_rad = std::max(result.max_abs_steering_rad, std::abs(result.points[k].steering_rad));
    }
    if (!result.points.empty()) {
      const Pose2& end = result.points.back().pose;
      result.end_position_error_m = std::hypot(end.x_m - goal.x_m, end.y_m - goal.y_m);
      result.end_heading_error_rad = std::abs(wrap_angle(end.theta_rad - goal.theta_rad));
    }
    result.seconds = std::chrono::duration<double>(Clock::now() - began).count();
    return result;
  };
  const bool points_finite = std::all_of(path.begin(), path.end(), [](const PathPoint& p) { return finite(p.pose) && std::isfinite(p.steering_rad); });
  if (!finite(start) || !finite(goal) || !std::isfinite(start_steering_rad) || !points_finite) return finish(SmoothStatus::kNotFinite);
  if (path.size() < 2) return finish(SmoothStatus::kNoPath);

  const double L = impl_->geometry.wheelbase_m;
  std::vector<detail::SmoothingSegment> segments = initial_segments(path, L, config.node_spacing_m);
  const double start_theta = unwrap_near(start.theta_rad, segments.front().nodes.front().z());
  const double goal_theta = unwrap_near(goal.theta_rad, segments.back().nodes.back().z());
  blend_in_ends(segments, {start.x_m, start.y_m, start_theta}, {goal.x_m, goal.y_m, goal_theta}, kEndBlend_m);
  const double max_curvature = std::tan(config.max_steering_rad) / L;
  const detail::SmoothingProblem problem(
      std::move(segments), {start.x_m, start.y_m, start_theta}, std::tan(start_steering_rad) / L, {goal.x_m, goal.y_m, goal_theta},
      config.end_straight, impl_->circles, impl_->field,
      {.length = 1.0, .reverse_factor = config.reverse_cost_factor, .curvature = config.curvature_weight,
       .curvature_rate = config.curvature_rate_weight},
      {.max_curvature_per_m = max_curvature, .wheelbase_m = L,
       .max_steering_change_rad_per_m = impl_->limits.max_steering_rate_rad_s / config.design_speed_m_s,
       .clearance_margin_m = config.clearance_margin_m, .clearance_horizon_m = config.clearance_horizon_m});
  const Clock::time_point deadline = began + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(config.time_budget_s));
  const detail::SmoothingSolve solve = std::visit([&](auto& solver) { return solver.solve(problem, deadline); }, impl_->solver);
  result.iterations = solve.iterations;
  result.solver_message = solve.message;
  auto fall_back = [&](SmoothStatus status) {
    result.points.assign(path.begin(), path.end());
    return finish(status);
  };
  if (solve.outcome == detail::SmoothingSolve::Outcome::kBudgetSpent) return fall_back(SmoothStatus::kBudgetSpent);
  if (solve.outcome == detail::SmoothingSolve::Outcome::kFailed) return fall_back(SmoothStatus::kSolverFailed);
  result.points = impl_->points_of(problem, solve.x);
  for (const PathPoint& p : result.points) {
    if (footprint_blocked(*impl_->grid, impl_->footprint, p.pose)) {
      result.solver_message = fmt::format("the smoothed path's footprint overlaps a blocked cell at ({:.2f}, {:.2f}) m", p.pose.x_m, p.pose.y_m);
      return fall_back(SmoothStatus::kCollides);
    }
  }
  return finish(SmoothStatus::kSmoothed);
}

}  // namespace apple::nav
