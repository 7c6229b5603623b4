#pragma once
// The path smoother (docs/nav.md, "Path smoother"): the lattice planner's path, made of spirals
// between grid states, turned into a drivable path from the exact start to the exact goal by a
// continuous-state optimisation of states and controls: the tricycle's motion along the path, its
// steering and steering-rate limits, clearance from the map for discs covering the footprint, and
// the start and goal poses fixed. It is shorter and steers more smoothly than the chain of
// primitives, and it ends where the goal is, not at the lattice state nearest to it.
//
// The nonlinear program is solved with exact derivatives by an interior-point method: the problem
// is sparse (banded along the path) and has inequality constraints that become active and
// inactive, which an interior-point method handles without the active-set bookkeeping of an SQP
// around the dense HQP solver. Two solvers: apple's own (the default, on Eigen's sparse LDL^T) and
// Ipopt (Debian's coinor-libipopt, MUMPS), the same algorithm; `apple bench smooth` compares them.
//
// When it cannot (no feasible path near the lattice's, the time budget spent, or the result
// overlapping a blocked cell on the exact footprint test), the result keeps the lattice path and
// says why.

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "apple/core/pose2.hpp"
#include "apple/interfaces/truck_driver.hpp"
#include "apple/nav/collision_grid.hpp"
#include "apple/nav/footprint.hpp"
#include "apple/nav/lattice_planner.hpp"

namespace apple::nav {

enum class SmootherSolver : std::uint8_t {
  kInteriorPoint,  ///< apple's primal-dual interior-point method (src/nav/smoothing_interior_point.hpp)
  kIpopt,          ///< Ipopt 3.11 with MUMPS
};

struct SmootherConfig {
  SmootherSolver solver = SmootherSolver::kInteriorPoint;
  double node_spacing_m = 0.25;   // arc length between the optimisation's nodes (before it moves them)
  double design_speed_m_s = 0.5;  // the steering rate limit holds when driving the path at this speed
  double max_steering_rad = 1.2;  // as the lattice's: the rest to the truck's 1.45 is the tracker's
  double clearance_margin_m = 0.04;   // kept beyond each covering disc: covers the clearance field's
                                      // optimism towards corners (up to 0.35 of a 0.1 m cell)
  double clearance_horizon_m = 1.0;   // discs farther than this from obstacles get no constraint
  double max_disc_bulge_m = 0.05;     // how far the covering discs may reach beyond the footprint's sides
  bool end_straight = true;       // the steering wheel straight at the goal (for docking and loading)
  double reverse_cost_factor = 2.0;   // as the lattice's: a metre backwards costs two forwards
  double curvature_weight = 0.5;      // cost of the integral of curvature^2 (1/m), in metres of path
  double curvature_rate_weight = 1.0; // cost of the integral of (d curvature / ds)^2 (1/m^2), in metres
  double time_budget_s = 0.5;
  int max_iterations = 200;
  double output_spacing_m = 0.05;     // of the returned path points
};

enum class [[nodiscard]] SmoothStatus : std::uint8_t {
  kSmoothed,      ///< points: the optimised path, from the exact start to the exact goal
  kNotFinite,     ///< a NaN or infinite start, goal, steering or path point: no points
  kNoPath,        ///< fewer than two path points: no points
  kSolverFailed,  ///< the optimiser found no feasible path near the lattice's: the lattice path's points
  kBudgetSpent,   ///< the time budget or the iteration limit ran out: the lattice path's points
  kCollides,      ///< the optimised path overlaps a blocked cell (exact footprint test): the lattice path's points
};

[[nodiscard]] const char* to_string(SmoothStatus status);

/// Whether `status` returned the lattice path instead of a smoothed one.
[[nodiscard]] inline bool fell_back(SmoothStatus status) {
  return status == SmoothStatus::kSolverFailed || status == SmoothStatus::kBudgetSpent || status == SmoothStatus::kCollides;
}

struct SmoothedPath {
  SmoothStatus status = SmoothStatus::kNoPath;
  std::vector<PathPoint> points;  // map frame, at most output_spacing_m apart; the cusp's pose once
  double length_m = 0.0;
  double end_position_error_m = 0.0;  // of the last point from the goal
  double end_heading_error_rad = 0.0;
  double max_abs_steering_rad = 0.0;
  int iterations = 0;                 // of the optimiser
  double seconds = 0.0;               // wall time of smooth()
  std::string solver_message;         // the optimiser's last status, for a fallback
};

/// Smooths paths on one collision grid. Model / workspace: the grid is held by reference and must
/// outlive the smoother; the clearance field is built from it here (O(cells)).
class PathSmoother {
 public:
  /// The steering rate limit of `limits` bounds the rate of curvature along the path at the
  /// design speed. Throws std::invalid_argument for an invalid footprint, geometry, limit or
  /// configuration.
  PathSmoother(const CollisionGrid& grid, const Footprint& footprint, const interfaces::TricycleGeometry& geometry,
               const interfaces::TricycleLimits& limits, const SmootherConfig& config = {});
  ~PathSmoother();
  PathSmoother(PathSmoother&&) noexcept;
  PathSmoother& operator=(PathSmoother&&) noexcept;

  /// A path from `start` to `goal` near `path` (path_points of a planned path, or any chain of
  /// poses with their steering and direction), starting at the steering angle
  /// `start_steering_rad`. The path's first and last points need not be the start and the goal.
  [[nodiscard]] SmoothedPath smooth(std::span<const PathPoint> path, const Pose2& start, const Pose2& goal, double start_steering_rad = 0.0);

  /// The grid changed in place: the clearance field is rebuilt.
  void grid_changed();

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace apple::nav
