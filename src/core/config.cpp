#include "apple/core/config.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <sstream>

namespace apple {
namespace {

std::string join_path(const std::string& parent, std::string_view key) {
  return parent.empty() ? std::string(key) : parent + "." + std::string(key);
}

}  // namespace

ConfigNode::ConfigNode(std::shared_ptr<const std::string> source, std::string path,
                       std::unique_ptr<YAML::Node> node)
    : source_(std::move(source)), path_(std::move(path)), node_(std::move(node)) {}

ConfigNode::ConfigNode(const ConfigNode& other)
    : source_(other.source_), path_(other.path_), node_(std::make_unique<YAML::Node>(*other.node_)) {}
ConfigNode& ConfigNode::operator=(const ConfigNode& other) {
  if (this != &other) {
    source_ = other.source_;
    path_ = other.path_;
    node_ = std::make_unique<YAML::Node>(*other.node_);
  }
  return *this;
}
ConfigNode::ConfigNode(ConfigNode&&) noexcept = default;
ConfigNode& ConfigNode::operator=(ConfigNode&&) noexcept = default;
ConfigNode::~ConfigNode() = default;

ConfigNode ConfigNode::parse(std::string_view text, std::string source_name) {
  auto source = std::make_shared<const std::string>(std::move(source_name));
  try {
    auto root = std::make_unique<YAML::Node>(YAML::Load(std::string(text)));
    return ConfigNode(source, "", std::move(root));
  } catch (const YAML::Exception& e) {
    throw ConfigError(*source + ":" + std::to_string(e.mark.line + 1) + ":" +
                      std::to_string(e.mark.column + 1) + ": invalid YAML: " + e.msg);
  }
}

ConfigNode ConfigNode::load_file(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path.string() + ": cannot open file");
  std::stringstream text;
  text << in.rdbuf();
  return parse(text.str(), path.string());
}

std::string ConfigNode::where() const {
  std::string text = *source_;
  const YAML::Mark mark = node_->Mark();
  if (mark.line >= 0) text.append(":").append(std::to_string(mark.line + 1));
  if (!path_.empty()) text.append(": key '").append(path_).append("'");
  return text;
}

void ConfigNode::fail(std::string_view what) const {
  throw ConfigError(where() + ": " + std::string(what));
}

bool ConfigNode::is_map() const { return node_->IsMap(); }
bool ConfigNode::is_null() const { return node_->IsNull(); }
bool ConfigNode::is_sequence() const { return node_->IsSequence(); }
std::size_t ConfigNode::size() const { return node_->size(); }

bool ConfigNode::has(std::string_view key) const {
  return node_->IsMap() && static_cast<bool>((*node_)[std::string(key)]);
}

std::optional<ConfigNode> ConfigNode::find(std::string_view key) const {
  if (!node_->IsMap() && !node_->IsNull()) fail("expected a map with key '" + std::string(key) + "'");
  if (!has(key)) return std::nullopt;
  auto child = std::make_unique<YAML::Node>((*node_)[std::string(key)]);
  return ConfigNode(source_, join_path(path_, key), std::move(child));
}

ConfigNode ConfigNode::operator[](std::string_view key) const {
  auto child = find(key);
  if (!child) fail("missing required key '" + join_path(path_, key) + "'");
  return *std::move(child);
}

ConfigNode ConfigNode::at(std::size_t index) const {
  if (!node_->IsSequence()) fail("expected a sequence");
  if (index >= node_->size()) {
    fail("index " + std::to_string(index) + " out of range (size " +
         std::to_string(node_->size()) + ")");
  }
  auto child = std::make_unique<YAML::Node>((*node_)[index]);
  return ConfigNode(source_, path_ + "[" + std::to_string(index) + "]", std::move(child));
}

std::vector<std::string> ConfigNode::keys() const {
  std::vector<std::string> result;
  if (!node_->IsMap()) return result;
  for (const auto& entry : *node_) result.push_back(entry.first.as<std::string>());
  return result;
}

void ConfigNode::expect_only(std::initializer_list<std::string_view> allowed) const {
  if (!node_->IsMap()) fail("expected a map");
  for (const auto& entry : *node_) {
    const auto key = entry.first.as<std::string>();
    bool known = false;
    for (auto name : allowed) known = known || key == name;
    if (known) continue;
    std::string list;
    for (auto name : allowed) list += (list.empty() ? "" : ", ") + std::string(name);
    ConfigNode(source_, join_path(path_, key), std::make_unique<YAML::Node>(entry.first))
        .fail("unknown key (known keys: " + list + ")");
  }
}

template <typename T>
T ConfigNode::as() const {
  if (!node_->IsScalar()) fail("expected a scalar value");
  T value{};
  try {
    value = node_->as<T>();
  } catch (const YAML::Exception&) {
    fail("cannot read '" + node_->Scalar() + "' as the expected type");
  }
  if constexpr (std::is_floating_point_v<T>) {
    if (!std::isfinite(value)) fail("value is not finite");
  }
  return value;
}

template <>
std::vector<double> ConfigNode::as<std::vector<double>>() const {
  if (!node_->IsSequence()) fail("expected a sequence of numbers");
  std::vector<double> values;
  for (std::size_t i = 0; i < node_->size(); ++i) values.push_back(at(i).as<double>());
  return values;
}

template double ConfigNode::as<double>() const;
template int ConfigNode::as<int>() const;
template bool ConfigNode::as<bool>() const;
template std::string ConfigNode::as<std::string>() const;
template std::uint64_t ConfigNode::as<std::uint64_t>() const;

}  // namespace apple
