#include "apple/core/data_root.hpp"

#include <cstdlib>
#include <string>
#include <system_error>
#include <vector>

#include "apple/core/config.hpp"

namespace apple {
namespace {

bool holds_data(const std::filesystem::path& root) {
  std::error_code error;
  return std::filesystem::is_regular_file(root / "models/apple/catalog.yaml", error);
}

}  // namespace

std::filesystem::path data_root() {
  std::vector<std::filesystem::path> candidates;
  if (const char* env = std::getenv("APPLE_DATA_DIR"); env != nullptr && *env != '\0') candidates.emplace_back(env);
  std::error_code error;
  const std::filesystem::path program = std::filesystem::read_symlink("/proc/self/exe", error);
  if (!error) candidates.push_back(program.parent_path().parent_path() / APPLE_INSTALL_DATADIR);
  candidates.emplace_back(APPLE_SOURCE_ROOT);
  std::string looked;
  for (const std::filesystem::path& candidate : candidates) {
    if (holds_data(candidate)) return candidate;
    looked += (looked.empty() ? "" : ", ") + candidate.string();
  }
  throw ConfigError("apple's data (models/apple/catalog.yaml) is in none of: " + looked +
                    "; set APPLE_DATA_DIR to the folder that holds models/ and scenarios/");
}

}  // namespace apple
