#pragma once

#include <string_view>

namespace apple::cli {

/// scenarios/default.yaml as it was at build time, so `apple run` works from any directory.
[[nodiscard]] std::string_view default_scenario_yaml();

}  // namespace apple::cli
