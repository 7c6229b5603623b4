#pragma once
// The stack file: a JSON description of one Stack, for replaying a controller tick offline with
// `apple hqp solve FILE`. The format is documented in docs/hqp.md:
//   {"format": "apple.hqp.stack/1",
//    "variables": ["a1", "a2"],              or "n": 2
//    "x_ref": [0, 0],                        optional regularisation target
//    "levels": [
//      {"name": "safety",
//       "bounds": [{"variable": "a1", "lb": -1, "ub": 1}],       variable by name or index
//       "rows":   [{"name": "d1", "a": [1, 2], "lb": -0.3}]},    no "ub": unbounded above
//      {"rows": [{"a": [0, 1], "eq": 0.5}]}]}                    "eq": lb = ub
// A bound is a number, "inf" or "-inf"; a missing lb or ub is unbounded.

#include <stdexcept>
#include <string>
#include <vector>

#include "apple/hqp/stack.hpp"

namespace apple::hqp {

/// A stack with the names a file may give its variables, levels and rows ("" when none).
struct StackFile {
  Stack stack;
  std::vector<std::string> variable_names;          // (n)
  std::vector<std::string> level_names;             // (P)
  std::vector<std::vector<std::string>> row_names;  // (P) x (rows of the level, stack.hpp order)
};

/// A malformed stack file; what() starts with the JSON path of the offending value, e.g.
/// "levels[2].rows[5].lb: expected a number, \"inf\" or \"-inf\", got true".
/// Most variables a stack file may declare: larger is refused before anything is allocated.
inline constexpr int kMaxStackVariables = 100000;

class StackFormatError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// Parses a stack from JSON text. Throws StackFormatError. Only the format is checked here;
/// numerical validity (lb <= ub, finite coefficients) is hqp::validate's and solve's job.
[[nodiscard]] StackFile parse_stack_json(const std::string& text);
/// Reads a stack file. Throws StackFormatError (message prefixed with the path) or, if the file
/// cannot be opened, std::invalid_argument.
[[nodiscard]] StackFile read_stack_file(const std::string& path);

/// The stack as JSON text (names included when given). parse_stack_json(to_stack_json(s)) == s.
[[nodiscard]] std::string to_stack_json(const StackFile& file);
[[nodiscard]] std::string to_stack_json(const Stack& stack);
/// Writes to_stack_json(file) to `path`. Throws std::runtime_error if it cannot be written.
void write_stack_file(const std::string& path, const StackFile& file);

}  // namespace apple::hqp
