#include "apple/core/fields.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>

namespace apple {

std::string Range::text() const { return fmt::format("in [{}, {}]", lo, hi); }
std::string AtLeast::text() const { return fmt::format(">= {}", min); }
std::string Size::text() const { return fmt::format("size {}", n); }

namespace detail {

std::vector<double> read_numbers(const ConfigNode& node, std::optional<std::size_t> exact, std::size_t max) {
  auto numbers = node.as<std::vector<double>>();
  if (exact && numbers.size() != *exact) node.fail(fmt::format("expected {} numbers, got {}", *exact, numbers.size()));
  if (numbers.size() > max) node.fail(fmt::format("expected at most {} numbers, got {}", max, numbers.size()));
  return numbers;
}

std::size_t read_name(const ConfigNode& node, const std::vector<std::string_view>& names) {
  const auto name = node.as<std::string>();
  const auto found = std::find(names.begin(), names.end(), name);
  if (found == names.end()) node.fail(fmt::format("unknown name '{}' (known names: {})", name, join(names)));
  return static_cast<std::size_t>(found - names.begin());
}

void fail_constraint(const ConfigNode& node, std::string_view expected, std::string_view got) {
  node.fail(got.empty() ? fmt::format("expected {}", expected) : fmt::format("expected {}, got {}", expected, got));
}

std::string yaml_scalar(double value) { return fmt::format("{}", value); }
std::string yaml_scalar(int value) { return fmt::format("{}", value); }
std::string yaml_scalar(std::uint64_t value) { return fmt::format("{}", value); }
std::string yaml_scalar(bool value) { return value ? "true" : "false"; }

std::string yaml_string(std::string_view value) {
  // Plain only for words that cannot read back as anything else: no number, null or YAML syntax.
  const auto word_char = [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.'; };
  const bool plain = !value.empty() && (std::isalpha(static_cast<unsigned char>(value[0])) || value[0] == '_') &&
                     std::all_of(value.begin(), value.end(), word_char) && value != "null" && value != "Null" &&
                     value != "NULL";
  if (plain) return std::string(value);
  std::string quoted = "\"";
  for (const char c : value) {
    switch (c) {
      case '"': quoted += "\\\""; break;
      case '\\': quoted += "\\\\"; break;
      case '\n': quoted += "\\n"; break;
      case '\t': quoted += "\\t"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
          quoted += fmt::format("\\x{:02x}", static_cast<unsigned char>(c));
        } else {
          quoted += c;
        }
    }
  }
  return quoted + "\"";
}

std::string yaml_sequence(std::span<const double> values) { return fmt::format("[{}]", fmt::join(values, ", ")); }

std::string join(const std::vector<std::string_view>& names) { return fmt::format("{}", fmt::join(names, ", ")); }

std::string join_constraints(const std::vector<std::string>& texts) {
  std::string joined;
  for (const auto& text : texts) {
    if (text.empty()) continue;
    if (!joined.empty()) joined += "; ";
    joined += text;
  }
  return joined;
}

}  // namespace detail

FieldReader::FieldReader(ConfigNode node) : node_(std::move(node)) {
  if (!node_.is_map() && !node_.is_null()) node_.fail("expected a map");
}

void FieldReader::check(bool ok, std::string_view rule) {
  if (!ok && !failed_check_) failed_check_ = std::string(rule);
}

void FieldReader::finish() const {
  for (const auto& key : node_.keys()) {
    if (std::find(known_.begin(), known_.end(), key) != known_.end()) continue;
    node_[key].fail(fmt::format("unknown key (known keys: {})", fmt::join(known_, ", ")));
  }
  if (failed_check_) node_.fail("expected " + *failed_check_);
}

void YamlText::comment(std::string_view text) {
  while (!text.empty()) {
    const auto end = std::min(text.find('\n'), text.size());
    const auto line = text.substr(0, end);
    text_.append(line.empty() ? "#" : "# ").append(line).append("\n");
    text.remove_prefix(std::min(end + 1, text.size()));
  }
}

void YamlText::indent() { text_.append(2 * open_.size(), ' '); }

void YamlText::scalar(std::string_view key, std::string_view value) {
  indent();
  text_.append(key).append(": ").append(value).append("\n");
}

void YamlText::begin_map(std::string_view key) {
  indent();
  text_.append(key).append(":\n");
  open_.push_back(text_.size());
}

void YamlText::end_map() {
  // "key:" alone would read back as null: an empty map must be written as one.
  if (text_.size() == open_.back()) text_.insert(text_.size() - 1, " {}");
  open_.pop_back();
}

void FieldDocumenter::check(bool /*ok*/, std::string_view rule) { checks_.emplace_back(prefix_, rule); }

void FieldDocumenter::add_row(std::string key, std::string type, std::string default_value, std::string constraint,
                              std::string_view description) {
  rows_.push_back({std::move(key), std::move(type), std::move(default_value), std::move(constraint), std::string(description)});
}

namespace {

// A Markdown table cell: '|' would end it.
std::string cell(std::string_view text, bool code = false) {
  std::string escaped;
  for (const char c : text) {
    if (c == '|') escaped += '\\';
    escaped += c;
  }
  return code && !escaped.empty() ? "`" + escaped + "`" : escaped;
}

}  // namespace

std::string FieldDocumenter::markdown() const {
  std::string text = "| key | type | default | constraint | description |\n| --- | --- | --- | --- | --- |\n";
  for (const auto& row : rows_) {
    text += fmt::format("| {} | {} | {} | {} | {} |\n", cell(row.key, true), cell(row.type), cell(row.default_value, true),
                        cell(row.constraint), cell(row.description));
  }
  if (!checks_.empty()) text += "\nChecks:\n\n";
  for (const auto& [path, rule] : checks_) {
    text += fmt::format("- {}: {}\n", path.empty() ? "top level" : cell(path, true), rule);
  }
  return text;
}

}  // namespace apple
