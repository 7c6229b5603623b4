#pragma once
// Log: the sink every component writes to. It is passed in, never global, so a test can capture
// what a component said and a real robot can route it anywhere. spdlog stays behind the .cpp.

#include <fmt/core.h>

#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace apple {

enum class LogLevel { kDebug, kInfo, kWarn, kError };

class Log {
 public:
  virtual ~Log() = default;
  virtual void write(LogLevel level, std::string_view message) = 0;

  template <typename... Args>
  void debug(fmt::format_string<Args...> format, Args&&... args) {
    write(LogLevel::kDebug, fmt::format(format, std::forward<Args>(args)...));
  }
  template <typename... Args>
  void info(fmt::format_string<Args...> format, Args&&... args) {
    write(LogLevel::kInfo, fmt::format(format, std::forward<Args>(args)...));
  }
  template <typename... Args>
  void warn(fmt::format_string<Args...> format, Args&&... args) {
    write(LogLevel::kWarn, fmt::format(format, std::forward<Args>(args)...));
  }
  template <typename... Args>
  void error(fmt::format_string<Args...> format, Args&&... args) {
    write(LogLevel::kError, fmt::format(format, std::forward<Args>(args)...));
  }
};

/// Colored console output on stderr through spdlog, at `min_level` and above.
[[nodiscard]] std::unique_ptr<Log> make_console_log(LogLevel min_level = LogLevel::kInfo);

/// Discards everything.
[[nodiscard]] std::unique_ptr<Log> make_null_log();

/// Keeps every line in memory; for tests that check what a component reported.
class MemoryLog final : public Log {
 public:
  struct Line {
    LogLevel level;
    std::string message;
  };
  void write(LogLevel level, std::string_view message) override {
    lines.push_back({level, std::string(message)});
  }
  std::vector<Line> lines;
};

}  // namespace apple
