#pragma once
// Random smoothing problems for the tests of the problem and of its solvers: segments near a
// wandering path with every node perturbed, two covering circles, every circle constrained.

#include <cmath>
#include <random>
#include <utility>
#include <vector>

#include "../smoothing_problem.hpp"

namespace apple::nav::detail {

inline CollisionGrid empty_grid(int width, int height) {
  return {.cell_m = 0.1, .origin_m = {-2.0, -3.0}, .width = width, .height = height,
          .blocked = std::vector<std::uint8_t>(static_cast<std::size_t>(width * height), 0)};
}

// An 8 x 8 m map with 12 random blocks of up to 0.8 x 0.8 m: a clearance field with corners
// and several obstacles.
inline CollisionGrid random_blocks_grid(std::mt19937_64& rng) {
  CollisionGrid grid = empty_grid(80, 80);
  for (int k = 0; k < 12; ++k) {
    const int x0 = static_cast<int>(rng() % 70);
    const int y0 = static_cast<int>(rng() % 70);
    for (int y = y0; y < y0 + 1 + static_cast<int>(rng() % 8); ++y) {
      for (int x = x0; x < x0 + 1 + static_cast<int>(rng() % 8); ++x) grid.blocked[static_cast<std::size_t>(x + 80 * y)] = 1;
    }
  }
  return grid;
}

// Segments of random lengths and directions near a wandering path from (x0, y0), every node
// perturbed: a point where no constraint holds, so every derivative term is exercised.
inline std::vector<SmoothingSegment> random_segments(std::mt19937_64& rng, int count, const Eigen::Vector2d& from) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::vector<SmoothingSegment> segments;
  Eigen::Vector4d state(from.x(), from.y(), unit(rng), 0.0);
  for (int j = 0; j < count; ++j) {
    SmoothingSegment s{.reverse = j % 2 == 1, .nodes = {}, .step_m = 0.2 + 0.1 * unit(rng)};
    const int nodes = 3 + static_cast<int>(rng() % 4);
    for (int i = 0; i < nodes; ++i) {
      s.nodes.push_back(state + Eigen::Vector4d(0.03 * unit(rng), 0.03 * unit(rng), 0.2 * unit(rng), 0.5 * unit(rng)));
      const double d = s.reverse ? -1.0 : 1.0;
      state += Eigen::Vector4d(d * s.step_m * std::cos(state.z()), d * s.step_m * std::sin(state.z()), d * s.step_m * state.w(), 0.3 * unit(rng));
    }
    segments.push_back(std::move(s));
  }
  return segments;
}

inline SmoothingProblem random_problem(std::mt19937_64& rng, const ClearanceField& field, const Eigen::Vector2d& from) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::vector<SmoothingSegment> segments = random_segments(rng, 1 + static_cast<int>(rng() % 3), from);
  const Eigen::Vector4d first = segments.front().nodes.front();
  const Eigen::Vector4d last = segments.back().nodes.back();
  const std::vector<FootprintCircle> circles{{.x_m = -0.1, .y_m = 0.0, .radius_m = 0.3}, {.x_m = 0.8, .y_m = 0.1, .radius_m = 0.35}};
  return SmoothingProblem(std::move(segments), {first.x() + 0.05, first.y(), first.z()}, 0.2 * unit(rng),
                          {last.x(), last.y() - 0.05, last.z() + 0.1}, rng() % 2 == 0, circles, field,
                          {.length = 1.0, .reverse_factor = 2.0, .curvature = 0.7, .curvature_rate = 1.3},
                          // Every circle constrained: a horizon larger than the map.
                          {.max_curvature_per_m = 2.0, .wheelbase_m = 1.19, .max_steering_change_rad_per_m = 1.5, .clearance_horizon_m = 100.0});
}

}  // namespace apple::nav::detail
