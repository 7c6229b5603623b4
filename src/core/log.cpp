#include "apple/core/log.hpp"

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

namespace apple {
namespace {

spdlog::level::level_enum to_spdlog(LogLevel level) {
  switch (level) {
    case LogLevel::kDebug: return spdlog::level::debug;
    case LogLevel::kInfo: return spdlog::level::info;
    case LogLevel::kWarn: return spdlog::level::warn;
    case LogLevel::kError: return spdlog::level::err;
  }
  return spdlog::level::info;
}

class ConsoleLog final : public Log {
 public:
  explicit ConsoleLog(LogLevel min_level)
      : logger_("apple", std::make_shared<spdlog::sinks::stderr_color_sink_mt>()) {
    logger_.set_level(to_spdlog(min_level));
    logger_.set_pattern("[%H:%M:%S.%e] [%^%l%$] %v");
  }
  void write(LogLevel level, std::string_view message) override {
    logger_.log(to_spdlog(level), message);
  }

 private:
  spdlog::logger logger_;  // owned, not registered globally
};

class NullLog final : public Log {
 public:
  void write(LogLevel, std::string_view) override {}
};

}  // namespace

std::unique_ptr<Log> make_console_log(LogLevel min_level) {
  return std::make_unique<ConsoleLog>(min_level);
}

std::unique_ptr<Log> make_null_log() { return std::make_unique<NullLog>(); }

}  // namespace apple
