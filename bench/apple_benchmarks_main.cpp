// All apple benchmarks as a plain Google Benchmark program, for profiling and for the standard
// benchmark flags (--benchmark_filter, --benchmark_format=json, ...). `apple bench NAME --json`
// prints the project's side-by-side report instead.

#include <benchmark/benchmark.h>

#include "benchmarks.hpp"

int main(int argc, char** argv) {
  for (const auto& entry : apple::bench::benchmark_table()) {
    if (entry.add_cases != nullptr) entry.add_cases();  // measured sequences are `apple bench NAME` only
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 2;
  benchmark::RunSpecifiedBenchmarks();
  return 0;
}
