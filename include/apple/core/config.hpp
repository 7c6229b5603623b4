#pragma once
// ConfigNode: YAML configuration read at the edge of the program. Every error names the file, the
// line and the dotted key path, and unknown keys are rejected instead of silently ignored.

#include <cstddef>
#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace YAML {
class Node;
}

namespace apple {

/// Bad configuration: a missing or malformed file, a missing key, a value of the wrong type.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class ConfigNode {
 public:
  /// Throws ConfigError naming the file when it is missing or not valid YAML (with line and column).
  [[nodiscard]] static ConfigNode load_file(const std::filesystem::path& path);
  /// `source_name` stands in for the file name in messages (for embedded text).
  [[nodiscard]] static ConfigNode parse(std::string_view text, std::string source_name);

  ConfigNode(const ConfigNode& other);
  ConfigNode& operator=(const ConfigNode& other);
  ConfigNode(ConfigNode&&) noexcept;
  ConfigNode& operator=(ConfigNode&&) noexcept;
  ~ConfigNode();

  [[nodiscard]] bool has(std::string_view key) const;
  /// The child `key` of a map; throws ConfigError naming the key path when it is missing.
  [[nodiscard]] ConfigNode operator[](std::string_view key) const;
  [[nodiscard]] std::optional<ConfigNode> find(std::string_view key) const;

  /// The value converted to T (double, int, bool, std::string, std::vector<double>); throws
  /// ConfigError naming file, line and key when it does not convert or is not finite.
  template <typename T>
  [[nodiscard]] T as() const;
  template <typename T>
  [[nodiscard]] T get(std::string_view key) const {
    return (*this)[key].as<T>();
  }
  template <typename T>
  [[nodiscard]] T get_or(std::string_view key, T fallback) const {
    auto child = find(key);
    return child ? child->as<T>() : fallback;
  }

  [[nodiscard]] bool is_map() const;
  /// A YAML null: `~`, `null`, or a key without a value.
  [[nodiscard]] bool is_null() const;
  [[nodiscard]] bool is_sequence() const;
  [[nodiscard]] std::size_t size() const;
  /// Element `index` of a sequence.
  [[nodiscard]] ConfigNode at(std::size_t index) const;
  /// The keys of a map, in file order.
  [[nodiscard]] std::vector<std::string> keys() const;

  /// Throws ConfigError naming the first key of this map that is not in `allowed`.
  void expect_only(std::initializer_list<std::string_view> allowed) const;

  /// "file.yaml:12: key 'arm.q0'", for messages of callers that check values themselves.
  [[nodiscard]] std::string where() const;
  [[nodiscard]] const std::string& source() const { return *source_; }
  [[nodiscard]] const std::string& path() const { return path_; }

  /// Throws ConfigError "<where>: <what>".
  [[noreturn]] void fail(std::string_view what) const;

 private:
  ConfigNode(std::shared_ptr<const std::string> source, std::string path,
             std::unique_ptr<YAML::Node> node);

  std::shared_ptr<const std::string> source_;
  std::string path_;  // dotted key path from the root, "" for the root
  std::unique_ptr<YAML::Node> node_;
};

}  // namespace apple
