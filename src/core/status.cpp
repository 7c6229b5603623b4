#include "apple/core/status.hpp"

namespace apple {

std::string_view to_string(StatusCode code) {
  switch (code) {
    case StatusCode::kOk: return "ok";
    case StatusCode::kNotFound: return "not_found";
    case StatusCode::kInfeasible: return "infeasible";
    case StatusCode::kTimeout: return "timeout";
    case StatusCode::kInvalidInput: return "invalid_input";
    case StatusCode::kFailed: return "failed";
  }
  return "unknown";
}

std::string Status::to_string() const {
  std::string text{apple::to_string(code_)};
  if (!message_.empty()) text += ": " + message_;
  return text;
}

}  // namespace apple
