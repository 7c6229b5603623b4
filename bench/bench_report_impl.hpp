#pragma once
// Template part of bench_report.hpp; include that header instead.

#include <benchmark/benchmark.h>

namespace apple::bench {

template <typename Function>
void add_case(const std::string& case_name, const std::string& impl, Function function) {
  benchmark::RegisterBenchmark((case_name + "/" + impl).c_str(), std::move(function))
      ->Unit(benchmark::kNanosecond);
}

}  // namespace apple::bench
