#pragma once
// The table of apple's benchmarks, shared by `apple bench NAME` and bench/apple_benchmarks.

#include <string>
#include <vector>

namespace apple::bench {

struct BenchmarkEntry {
  std::string name;         // `apple bench <name>`
  std::string description;  // one line for --help
  void (*add_cases)();      // registers the cases (see bench_report.hpp)
};

[[nodiscard]] std::vector<BenchmarkEntry> benchmark_table();

}  // namespace apple::bench
