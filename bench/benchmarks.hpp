#pragma once
// The table of apple's benchmarks, shared by `apple bench NAME` and bench/apple_benchmarks.

#include <string>
#include <vector>

#include "bench_report.hpp"

namespace apple::bench {

struct BenchmarkEntry {
  std::string name;                               // `apple bench <name>`
  std::string description;                        // one line for --help
  void (*add_cases)() = nullptr;                  // registers Google Benchmark cases (bench_report.hpp), or
  Report (*measure)(const RunOptions&) = nullptr; // measures directly what one call per iteration cannot
};                                                // (a replayed sequence of control ticks)

[[nodiscard]] std::vector<BenchmarkEntry> benchmark_table();

}  // namespace apple::bench
