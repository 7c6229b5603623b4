#include "apple/nav/curvature_spiral.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace apple::nav {
namespace {

constexpr double kTolerance = 1e-9;  // m and rad
constexpr int kMaxIterations = 40;
constexpr int kMaxHalvings = 16;
constexpr double kPiece_m = 0.25;  // longest piece of one Gauss-Legendre rule

/// Heading after arc length s: the integral of kappa, in closed form.
double heading_at(const CurvatureSpiral& spiral, double s_m) {
  const double t = s_m / spiral.length_m;
  const double t2 = t * t;
  const double t3 = t2 * t;
  return spiral.length_m * (spiral.a * (t2 / 2.0 - t3 / 3.0) + spiral.b * (t3 / 3.0 - t2 * t2 / 4.0));
}

/// The displacement from arc length s0 to s1: 8-point Gauss-Legendre on cos and sin of the
/// heading, a polynomial of degree four, exact to round-off for pieces up to kPiece_m at the
/// curvatures a truck drives.
Eigen::Vector2d piece_displacement(const CurvatureSpiral& spiral, double s0, double s1) {
  // Nodes on [-1, 1] (symmetric pairs) and their weights.
  static constexpr double kNode[] = {0.1834346424956498, 0.5255324099163290, 0.7966664774136267, 0.9602898564975363};
  static constexpr double kWeight[] = {0.3626837833783620, 0.3137066458778873, 0.2223810344533745, 0.1012285362903763};
  const double mid = 0.5 * (s0 + s1);
  const double half = 0.5 * (s1 - s0);
  double x = 0.0;
  double y = 0.0;
  for (int i = 0; i < 4; ++i) {
    for (const double sign : {-1.0, 1.0}) {
      const double theta = heading_at(spiral, mid + sign * half * kNode[i]);
      x += kWeight[i] * std::cos(theta);
      y += kWeight[i] * std::sin(theta);
    }
  }
  return {x * half, y * half};
}

Eigen::Vector3d end_residual(const CurvatureSpiral& spiral, const Pose2& goal) {
  const Pose2 end = spiral_pose(spiral, spiral.length_m);
  return {end.x_m - goal.x_m, end.y_m - goal.y_m, end.theta_rad - goal.theta_rad};
}

CurvatureSpiral from_parameters(const Eigen::Vector3d& p) { return {.a = p[0], .b = p[1], .length_m = p[2]}; }

/// Whether the heading stays within a quarter turn beyond the range between start and goal, so
/// the spiral does not loop.
bool turns_monotonically_enough(const CurvatureSpiral& spiral, double goal_heading_rad) {
  const double low = std::min(0.0, goal_heading_rad) - std::numbers::pi / 2.0;
  const double high = std::max(0.0, goal_heading_rad) + std::numbers::pi / 2.0;
  constexpr int kSamples = 32;
  for (int i = 1; i < kSamples; ++i) {
    const double theta = heading_at(spiral, spiral.length_m * i / kSamples);
    if (theta < low || theta > high) return false;
  }
  return true;
}

/// Newton's method with backtracking on the end pose, from `p`.
/// Returns the residual at the last iterate; counts iterations into `iterations`.
Eigen::Vector3d newton(Eigen::Vector3d& p, const Pose2& goal, double chord, int& iterations) {
  Eigen::Vector3d r = end_residual(from_parameters(p), goal);
  for (int iteration = 0; iteration < kMaxIterations; ++iteration, ++iterations) {
    if (r.head<2>().norm() <= kTolerance && std::abs(r[2]) <= kTolerance) break;
    Eigen::Matrix3d jacobian;
    for (int j = 0; j < 3; ++j) {
      // Central differences; the step is relative for L.
      const double step = j == 2 ? 1e-7 * p[2] : 1e-7 * (1.0 + std::abs(p[j]));
      Eigen::Vector3d plus = p;
      Eigen::Vector3d minus = p;
      plus[j] += step;
      minus[j] -= step;
      jacobian.col(j) = (end_residual(from_parameters(plus), goal) - end_residual(from_parameters(minus), goal)) / (2.0 * step);
    }
    const Eigen::Vector3d step = jacobian.fullPivLu().solve(-r);
    if (!step.allFinite()) break;
    double alpha = 1.0;
    bool accepted = false;
    for (int halving = 0; halving < kMaxHalvings && !accepted; ++halving, alpha *= 0.5) {
      const Eigen::Vector3d trial = p + alpha * step;
      if (trial[2] <= 0.1 * chord) continue;
      const Eigen::Vector3d trial_r = end_residual(from_parameters(trial), goal);
      if (trial_r.norm() < r.norm()) {
        p = trial;
        r = trial_r;
        accepted = true;
      }
    }
    if (!accepted) break;
  }
  return r;
}

}  // namespace

double CurvatureSpiral::curvature(double s_m) const {
  const double t = s_m / length_m;
  return t * (1.0 - t) * (a + b * t);
}

double CurvatureSpiral::curvature_rate(double s_m) const {
  // d/dt [a (t - t^2) + b (t^2 - t^3)] / L
  const double t = s_m / length_m;
  return (a * (1.0 - 2.0 * t) + b * (2.0 * t - 3.0 * t * t)) / length_m;
}

Pose2 spiral_pose(const CurvatureSpiral& spiral, double s_m) {
  const int pieces = std::max(1, static_cast<int>(std::ceil(std::abs(s_m) / kPiece_m)));
  double x = 0.0;
  double y = 0.0;
  for (int k = 0; k < pieces; ++k) {
    const Eigen::Vector2d d = piece_displacement(spiral, s_m * k / pieces, s_m * (k + 1) / pieces);
    x += d.x();
    y += d.y();
  }
  return {.x_m = x, .y_m = y, .theta_rad = heading_at(spiral, s_m)};
}

std::vector<Pose2> spiral_poses(const CurvatureSpiral& spiral, int count) {
  std::vector<Pose2> poses{Pose2{}};
  poses.reserve(static_cast<std::size_t>(count) + 1);
  const double piece = spiral.length_m / count;
  const int splits = std::max(1, static_cast<int>(std::ceil(piece / kPiece_m)));
  double x = 0.0;
  double y = 0.0;
  for (int k = 0; k < count; ++k) {
    for (int j = 0; j < splits; ++j) {
      const Eigen::Vector2d d = piece_displacement(spiral, (k + static_cast<double>(j) / splits) * piece,
                                                   (k + static_cast<double>(j + 1) / splits) * piece);
      x += d.x();
      y += d.y();
    }
    poses.push_back({.x_m = x, .y_m = y, .theta_rad = heading_at(spiral, (k + 1) * piece)});
  }
  return poses;
}

SpiralSolve solve_spiral(const Pose2& goal) {
  SpiralSolve solve;
  const double chord = std::hypot(goal.x_m, goal.y_m);
  if (!(chord > 0.0) || !(goal.x_m > 0.0) || !(std::abs(goal.theta_rad) <= std::numbers::pi / 2.0 + 1e-12)) return solve;
  // The straight line's length, grown with the turn; a total turn theta needs a + b/2 = 6 theta / L.
  const double length0 = chord * (1.0 + goal.theta_rad * goal.theta_rad / 10.0);
  Eigen::Vector3d p(6.0 * goal.theta_rad / length0, 0.0, length0);
  const Eigen::Vector3d r = newton(p, goal, chord, solve.iterations);
  solve.spiral = from_parameters(p);
  solve.position_error_m = r.head<2>().norm();
  solve.heading_error_rad = std::abs(r[2]);
  const bool met = solve.position_error_m <= kTolerance && solve.heading_error_rad <= kTolerance;
  const bool sane = p[2] <= 3.0 * chord && turns_monotonically_enough(solve.spiral, goal.theta_rad);
  solve.status = met && sane ? SpiralStatus::kSolved : SpiralStatus::kNotConverged;
  return solve;
}

}  // namespace apple::nav
