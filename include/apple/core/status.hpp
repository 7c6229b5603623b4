#pragma once
// Status: the outcome of an operation that can fail in an expected way (nothing found, infeasible,
// timed out). Bugs assert; bad input or configuration throws; expected outcomes return a Status.

#include <string>
#include <string_view>
#include <utility>

namespace apple {

enum class StatusCode {
  kOk,
  kNotFound,      ///< nothing matched: no plane, no object, no path
  kInfeasible,    ///< a goal or constraint cannot be met
  kTimeout,       ///< a bounded wait or iteration budget ran out
  kInvalidInput,  ///< the input of this call is malformed (NaN, wrong size, ...)
  kFailed,        ///< any other expected failure; the message says which
};

[[nodiscard]] std::string_view to_string(StatusCode code);

/// A code plus a human-readable message naming what failed and where. Not for control ticks: the
/// message allocates. Hot paths return their own small status enums.
class [[nodiscard]] Status {
 public:
  Status() = default;
  Status(StatusCode code, std::string message) : code_(code), message_(std::move(message)) {}

  [[nodiscard]] static Status ok() { return {}; }
  [[nodiscard]] bool is_ok() const { return code_ == StatusCode::kOk; }
  [[nodiscard]] StatusCode code() const { return code_; }
  [[nodiscard]] const std::string& message() const { return message_; }
  /// "not_found: no plane within 0.05 m of h_pallet" or "ok".
  [[nodiscard]] std::string to_string() const;

 private:
  StatusCode code_ = StatusCode::kOk;
  std::string message_;
};

}  // namespace apple
