#pragma once

namespace apple::cli {

// Exit codes of the apple command, the same for every subcommand.
inline constexpr int kExitOk = 0;
inline constexpr int kExitError = 1;     // an unexpected failure (a bug, a crashed simulation)
inline constexpr int kExitUsage = 2;     // bad options, bad input file or configuration
inline constexpr int kExitNotFound = 3;  // an expected "nothing found / goal not reached" result

}  // namespace apple::cli
