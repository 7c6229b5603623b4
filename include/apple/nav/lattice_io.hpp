#pragma once
// The lattice's primitive file: JSON, written by `apple lattice generate` and read by the planner
// (format field by field in docs/nav.md, "Lattice file"). Written atomically.

#include <filesystem>
#include <stdexcept>
#include <string>

#include "apple/nav/lattice.hpp"

namespace apple::nav {

/// A primitive file that cannot be read or written. For a malformed file the message names the
/// file and the JSON path of the field, and what was expected against what was found, e.g.
/// "set.json: primitives[12].samples[40]: ends at (1.6, 0.4) m, not on its end state (1.6, 0.2) m".
class LatticeFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

inline constexpr int kLatticeFileVersion = 1;

/// The file's text: compact JSON (the default set of 416 primitives is about 2 MB).
[[nodiscard]] std::string encode_primitive_set(const PrimitiveSet& set);

/// Parses and checks a file's text: every field present with its type and range, primitives grouped
/// by start heading, each starting at its state and ending on its end state. `name` labels messages.
[[nodiscard]] PrimitiveSet decode_primitive_set(const std::string& text, const std::string& name);

void write_primitive_set(const std::filesystem::path& path, const PrimitiveSet& set);
[[nodiscard]] PrimitiveSet read_primitive_set(const std::filesystem::path& path);

}  // namespace apple::nav
