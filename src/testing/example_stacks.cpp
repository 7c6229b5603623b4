#include "apple/testing/example_stacks.hpp"

#include <random>

namespace apple::testing {

using hqp::Level;
using hqp::Stack;
using hqp::kInf;
namespace {

constexpr int kJoints = 7;

Eigen::RowVectorXd random_row(std::mt19937& rng) {
  std::uniform_real_distribution<double> entry(-1.0, 1.0);
  Eigen::RowVectorXd a(kJoints);
  for (int j = 0; j < kJoints; ++j) a[j] = entry(rng);
  return a;
}

void add_joint_bounds(Level& level) {
  // Velocity bounds of a 7-DoF arm, rad/s; joints 5..7 are faster.
  const double limit[kJoints] = {1.0, 1.0, 1.2, 1.2, 1.8, 1.8, 2.0};
  for (int j = 0; j < kJoints; ++j) level.add_bound(j, -limit[j], limit[j]);
}

Level posture(std::mt19937& rng) {
  // q_dot = -k (q - q_nominal): small targets, so posture uses whatever freedom is left.
  std::uniform_real_distribution<double> target(-0.3, 0.3);
  Level level;
  for (int j = 0; j < kJoints; ++j) {
    Eigen::RowVectorXd e = Eigen::RowVectorXd::Zero(kJoints);
    e[j] = 1.0;
    const double t = target(rng);
    level.add_row(e, t, t);
  }
  return level;
}

Level equalities(std::mt19937& rng, int rows, double scale) {
  std::uniform_real_distribution<double> target(-scale, scale);
  Level level;
  for (int i = 0; i < rows; ++i) {
    const double t = target(rng);
    level.add_row(random_row(rng), t, t);
  }
  return level;
}

}  // namespace

hqp::Stack make_stack_a(std::uint32_t seed) {
  std::mt19937 rng(seed);
  Stack stack;
  stack.n = kJoints;
  Level bounds;
  add_joint_bounds(bounds);
  stack.levels.push_back(bounds);
  stack.levels.push_back(equalities(rng, 3, 1.0));  // position, m/s
  stack.levels.push_back(equalities(rng, 3, 1.0));  // orientation, rad/s
  stack.levels.push_back(posture(rng));
  return stack;
}

hqp::Stack make_stack_b(std::uint32_t seed) {
  Stack stack = make_stack_a(seed);
  std::mt19937 rng(seed + 1000U);
  // Two one-sided rows at the position level, e.g. "stay above the table" and "approach slower
  // than 0.2 m/s along an axis"; the second one is active at the solution for the default seed.
  stack.levels[1].add_row(random_row(rng), -0.3, kInf);
  stack.levels[1].add_row(random_row(rng), -kInf, 0.2);
  return stack;
}

hqp::Stack make_grasp_like_stack(std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> distance(-0.6, 0.1);
  Stack stack;
  stack.n = kJoints;
  Level safety;
  add_joint_bounds(safety);
  // d_dot >= -k (d - d_min): capsule distances; negative right sides allow approaching.
  for (int i = 0; i < 10; ++i) safety.add_row(random_row(rng), distance(rng), kInf);
  stack.levels.push_back(safety);

  Level grasp;
  grasp.add_row(random_row(rng), -0.2, 0.4);   // between the two bounding planes
  grasp.add_row(random_row(rng), -0.3, 0.1);
  const double on_axis = 0.3;
  grasp.add_row(random_row(rng), on_axis, on_axis);  // point on the approach axis
  grasp.add_row(random_row(rng), -kInf, -0.5);  // palm axis inside its cone
  grasp.add_row(random_row(rng), 0.4, kInf);    // second cone
  grasp.add_row(random_row(rng), 0.6, 0.9);     // between the cylinder shell's radii
  stack.levels.push_back(grasp);
  stack.levels.push_back(posture(rng));
  return stack;
}

}  // namespace apple::testing
