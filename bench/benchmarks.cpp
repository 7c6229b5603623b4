#include "benchmarks.hpp"

namespace apple::bench {

void add_kinematics_cases();

std::vector<BenchmarkEntry> benchmark_table() {
  return {
      {"kinematics", "iiwa 14 link poses + tool Jacobian: apple vs orocos-kdl", &add_kinematics_cases},
  };
}

}  // namespace apple::bench
