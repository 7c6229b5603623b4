#pragma once
// Curvature spirals: planar paths whose curvature is a polynomial in arc length that vanishes at
// both ends, so that paths joined end to end keep a continuous curvature (a continuous steering
// angle for the tricycle) and every lattice state is driven through with the wheel straight.
//
//   kappa(s) = t (1 - t) (a + b t),  t = s / L,  s in [0, L]
//
// Three parameters (a, b, L) meet the three conditions of a relative end pose (x, y, theta): the
// motion primitives of the lattice planner (lattice.hpp) are such spirals, found by Newton's
// method on the end pose (Kelly and Nagy, "Reactive nonholonomic trajectory generation via
// parametric optimal control", IJRR 2003, use cubic spirals the same way).

#include <cstdint>
#include <vector>

#include "apple/core/pose2.hpp"

namespace apple::nav {

struct CurvatureSpiral {
  double a = 0.0;         // 1/m
  double b = 0.0;         // 1/m
  double length_m = 0.0;  // L > 0

  /// Curvature at arc length s (1/m), and its derivative along s (1/m²).
  [[nodiscard]] double curvature(double s_m) const;
  [[nodiscard]] double curvature_rate(double s_m) const;
};

/// The pose reached after arc length s along `spiral` from the origin, heading 0. The heading is
/// exact (a polynomial); the position is integrated by 8-point Gauss-Legendre rules on pieces of at
/// most 0.25 m, exact to round-off for the curvatures a truck drives (tested against a fine
/// Simpson rule).
[[nodiscard]] Pose2 spiral_pose(const CurvatureSpiral& spiral, double s_m);

/// The poses at arc lengths s_k = L k / count, k = 0..count (from the origin, heading 0), integrated
/// piece by piece as spiral_pose does.
[[nodiscard]] std::vector<Pose2> spiral_poses(const CurvatureSpiral& spiral, int count);

enum class [[nodiscard]] SpiralStatus : std::uint8_t {
  kSolved,         ///< the end pose is met to the tolerance
  kNotConverged,   ///< Newton's method stalled or left the valid region (L <= 0, a loop)
};

struct SpiralSolve {
  SpiralStatus status = SpiralStatus::kNotConverged;
  CurvatureSpiral spiral;
  double position_error_m = 0.0;  // at the last iterate
  double heading_error_rad = 0.0;
  int iterations = 0;
};

/// The spiral from the origin (heading 0) to `goal` (its heading the total turn, not wrapped: a
/// goal heading of pi/2 turns left a quarter). Newton's method with a backtracking step from the
/// straight-line guess; converged when the end pose is within 1e-9 m and 1e-9 rad. A goal behind the
/// start or one needing more than half a turn is out of the method's reach (kNotConverged).
[[nodiscard]] SpiralSolve solve_spiral(const Pose2& goal);

}  // namespace apple::nav
