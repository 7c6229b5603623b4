#include "bench_report.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <fstream>
#include <map>
#include <thread>

namespace apple::bench {
namespace {

double percentile(std::vector<double> values, double fraction) {
  std::sort(values.begin(), values.end());
  const auto index = static_cast<std::size_t>(fraction * static_cast<double>(values.size() - 1) + 0.5);
  return values[std::min(index, values.size() - 1)];
}

/// Collects the time per call of every repetition, keyed by benchmark name, in run order.
class CollectingReporter final : public benchmark::BenchmarkReporter {
 public:
  bool ReportContext(const Context&) override { return true; }
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const auto& run : runs) {
      if (run.run_type != Run::RT_Iteration || run.error_occurred) continue;
      const std::string name = run.run_name.function_name;
      if (samples_.find(name) == samples_.end()) order_.push_back(name);
      // Adjusted real time is per iteration in the benchmark's unit, nanoseconds here.
      samples_[name].push_back(run.GetAdjustedRealTime());
    }
  }
  std::vector<std::string> order_;
  std::map<std::string, std::vector<double>> samples_;
};

}  // namespace

std::string machine_description() {
  std::ifstream cpuinfo("/proc/cpuinfo");
  std::string line;
  std::string model = "unknown cpu";
  while (std::getline(cpuinfo, line)) {
    if (line.rfind("model name", 0) == 0) {
      model = line.substr(line.find(':') + 2);
      break;
    }
  }
  return fmt::format("{} ({} cores)", model, std::thread::hardware_concurrency());
}

Report run_cases(const std::string& bench_name, const RunOptions& options) {
  int argc = 3;
  std::string repetitions = fmt::format("--benchmark_repetitions={}", options.repetitions);
  std::string min_time = fmt::format("--benchmark_min_time={}", options.min_seconds_per_repetition);
  char program[] = "apple";
  char* argv[] = {program, repetitions.data(), min_time.data(), nullptr};
  benchmark::Initialize(&argc, argv);

  CollectingReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::ClearRegisteredBenchmarks();

  Report report{.bench = bench_name, .machine = machine_description(), .cases = {}};
  for (const auto& name : reporter.order_) {
    const auto& samples = reporter.samples_.at(name);
    const auto slash = name.rfind('/');
    report.cases.push_back({.case_name = name.substr(0, slash),
                            .impl = name.substr(slash + 1),
                            .median_ns = percentile(samples, 0.5),
                            .p90_ns = percentile(samples, 0.9),
                            .n = static_cast<int>(samples.size())});
  }
  return report;
}

nlohmann::ordered_json to_json(const Report& report) {
  nlohmann::ordered_json cases = nlohmann::ordered_json::array();
  for (const auto& c : report.cases) {
    cases.push_back(nlohmann::ordered_json{{"case", c.case_name},
                     {"impl", c.impl},
                     {"median_ns", c.median_ns},
                     {"p90_ns", c.p90_ns},
                     {"n", c.n}});
  }
  return nlohmann::ordered_json{{"bench", report.bench}, {"machine", report.machine}, {"cases", cases}};
}

std::string to_table(const Report& report) {
  std::string text = fmt::format("{} on {}\n{:<28} {:<12} {:>12} {:>12} {:>9}\n", report.bench,
                                 report.machine, "case", "impl", "median ns", "p90 ns", "x first");
  std::map<std::string, double> first_median;
  for (const auto& c : report.cases) {
    const double reference = first_median.emplace(c.case_name, c.median_ns).first->second;
    text += fmt::format("{:<28} {:<12} {:>12.1f} {:>12.1f} {:>9.2f}\n", c.case_name, c.impl,
                        c.median_ns, c.p90_ns, c.median_ns / reference);
  }
  return text;
}

}  // namespace apple::bench
