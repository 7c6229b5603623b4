#include "apple/catalog/catalog.hpp"

#include <fmt/core.h>

#include <stdexcept>

namespace apple::catalog {
namespace {

template <class T>
const T& find_named(const std::vector<T>& entries, std::string_view name, std::string_view what) {
  std::string known;
  for (const T& entry : entries) {
    if (entry.name == name) return entry;
    known += (known.empty() ? "" : ", ") + entry.name;
  }
  throw std::invalid_argument(fmt::format("catalog: no {} '{}' (known: {})", what, name, known));
}

// The catalogue is the source of its facts: every key is required, none has a default.

/// A field visitor that fails on the first field `node` lacks, nested structs included.
class RequireEveryField {
 public:
  explicit RequireEveryField(ConfigNode node) : node_(std::move(node)) {}

  template <class T, class... Cs>
  void field(std::string_view key, T& value, std::string_view /*description*/, const Cs&... /*constraints*/) {
    if (!node_.has(key)) node_.fail(fmt::format("missing key '{}' (the catalogue has no defaults)", key));
    if constexpr (FieldStruct<T>) {
      RequireEveryField nested(node_[key]);
      visit_fields(nested, value);
    }
  }
  void check(bool /*ok*/, std::string_view /*rule*/) {}

 private:
  ConfigNode node_;
};

template <class T>
T read_complete(const ConfigNode& node) {
  T value;
  RequireEveryField require(node);
  visit_fields(require, value);
  read_config(node, value);
  return value;
}

/// A map of name -> entry.
template <class T>
std::vector<T> read_named(const ConfigNode& node) {
  if (!node.is_map() || node.size() == 0) node.fail("expected a map of named entries");
  std::vector<T> entries;
  for (const std::string& name : node.keys()) {
    T entry = read_complete<T>(node[name]);
    entry.name = name;
    entries.push_back(std::move(entry));
  }
  return entries;
}

ArmGeometry read_arm(const ConfigNode& node) {
  node.expect_only({"base_link", "shoulder_link", "wrist_link", "capsule_groups"});
  ArmGeometry arm{.base_link = node.get<std::string>("base_link"),
                  .shoulder_link = node.get<std::string>("shoulder_link"),
                  .wrist_link = node.get<std::string>("wrist_link"),
                  .capsule_groups = {}};
  const ConfigNode groups = node["capsule_groups"];
  if (!groups.is_map()) groups.fail("expected a map of group name -> list of link names");
  for (const std::string& name : groups.keys()) {
    const ConfigNode links = groups[name];
    if (!links.is_sequence() || links.size() == 0) links.fail("expected a non-empty list of link names");
    CapsuleGroup group{.name = name, .links = {}};
    for (std::size_t i = 0; i < links.size(); ++i) group.links.push_back(links.at(i).as<std::string>());
    arm.capsule_groups.push_back(std::move(group));
  }
  return arm;
}

}  // namespace

const PalletGeometry& Catalog::pallet(std::string_view name) const { return find_named(pallets, name, "pallet"); }
const GoodsGeometry& Catalog::goods_type(std::string_view name) const { return find_named(goods, name, "goods type"); }
const CapsuleGroup& Catalog::capsule_group(std::string_view name) const { return find_named(arm.capsule_groups, name, "capsule group"); }

double Catalog::deck_top_on_forks(const PalletGeometry& pallet) const {
  // The deck's underside rests on the forks (0.5 mm of play): the pallet hangs round them.
  constexpr double kPlay = 0.0005;
  return truck.fork_top_z_m + kPlay + pallet.board_m;
}

Catalog catalog_from(const ConfigNode& node) {
  node.expect_only({"pallets", "goods", "truck", "gripper", "arm"});
  Catalog catalog;
  catalog.pallets = read_named<PalletGeometry>(node["pallets"]);
  catalog.goods = read_named<GoodsGeometry>(node["goods"]);
  catalog.truck = read_complete<TruckGeometry>(node["truck"]);
  catalog.gripper = read_complete<GripperGeometry>(node["gripper"]);
  catalog.arm = read_arm(node["arm"]);
  return catalog;
}

Catalog load_catalog(const std::filesystem::path& file) { return catalog_from(ConfigNode::load_file(file)); }

}  // namespace apple::catalog
