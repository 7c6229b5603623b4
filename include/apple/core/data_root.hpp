#pragma once
// Where apple's data (models/, scenarios/) is: the same answer for a build tree, an installed apple
// and a user who points elsewhere, whatever the working directory.

#include <filesystem>

namespace apple {

/// The first of: $APPLE_DATA_DIR; share/apple beside the running program's prefix (an installed
/// apple: <prefix>/bin/apple reads <prefix>/share/apple); the source tree the program was built
/// from. A candidate counts when it holds models/apple/catalog.yaml. Throws ConfigError naming every
/// place it looked when none does.
[[nodiscard]] std::filesystem::path data_root();

}  // namespace apple
