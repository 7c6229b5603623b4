#include "apple/sim/scenario.hpp"

#include <fmt/core.h>

#include <cmath>
#include <numbers>

#include "apple/sim/warehouse.hpp"
#include "footprint.hpp"

namespace apple::sim {
namespace {

std::vector<double> read_fixed(const ConfigNode& node, std::size_t count) {
  auto values = node.as<std::vector<double>>();
  if (values.size() != count) node.fail(fmt::format("expected {} numbers, got {}", count, values.size()));
  return values;
}

Pose2 read_pose2(const ConfigNode& node) {
  const auto v = read_fixed(node, 3);
  return {v[0], v[1], v[2]};
}

std::filesystem::path read_file_path(const ConfigNode& node, const std::filesystem::path& root) {
  const std::filesystem::path path = root / node.as<std::string>();
  if (!std::filesystem::is_regular_file(path)) node.fail(fmt::format("file '{}' does not exist", path.string()));
  return path;
}

/// A catalogue entry named by `node`; the error names the key and the catalogue's types.
template <class T>
const T& read_type(const ConfigNode& node, const std::vector<T>& known, std::string_view what) {
  const auto name = node.as<std::string>();
  std::string names;
  for (const T& entry : known) {
    if (entry.name == name) return entry;
    names += (names.empty() ? "" : ", ") + entry.name;
  }
  node.fail(fmt::format("unknown {} '{}' (the catalogue has: {})", what, name, names));
}

// Axis-aligned (in the pallet frame) test: is the point p (world, x y) inside the pallet footprint?
bool inside_footprint(const PalletSpec& pallet, const Eigen::Vector2d& p_world, double margin_m) {
  const double c = std::cos(pallet.pose.theta_rad), s = std::sin(pallet.pose.theta_rad);
  const Eigen::Vector2d d = p_world - Eigen::Vector2d(pallet.pose.x_m, pallet.pose.y_m);
  const Eigen::Vector2d p_pallet(c * d.x() + s * d.y(), -s * d.x() + c * d.y());
  return std::abs(p_pallet.x()) < 0.5 * pallet.geometry.length_m + margin_m && std::abs(p_pallet.y()) < 0.5 * pallet.geometry.width_m + margin_m;
}

void check_no_overlap(const Scenario& scenario) {
  // Goods against goods: upright cylinders.
  for (std::size_t i = 0; i < scenario.goods.size(); ++i) {
    const GoodsSpec& a = scenario.goods[i];
    const catalog::GoodsGeometry& sa = a.shape;
    for (std::size_t j = 0; j < i; ++j) {
      const GoodsSpec& b = scenario.goods[j];
      const catalog::GoodsGeometry& sb = b.shape;
      const double horizontal = (a.p_world_bottom - b.p_world_bottom).head<2>().norm();
      const bool vertical = a.p_world_bottom.z() < b.p_world_bottom.z() + sb.height_m &&
                            b.p_world_bottom.z() < a.p_world_bottom.z() + sa.height_m;
      if (vertical && horizontal < sa.radius_m + sb.radius_m - 1e-6) {
        throw ConfigError(fmt::format("{}: {} '{}' is inside {} '{}' ({}): axes {:.3f} m apart, need {:.3f} m",
                                      a.where, a.shape.name, a.name, b.shape.name, b.name, b.where,
                                      horizontal, sa.radius_m + sb.radius_m));
      }
    }
    // Goods against pallets: a bottom below a pallet's top inside its footprint.
    for (const PalletSpec& pallet : scenario.pallets) {
      const double top = pallet.geometry.height_m;
      if (a.p_world_bottom.z() < top - 1e-6 && inside_footprint(pallet, a.p_world_bottom.head<2>(), sa.radius_m)) {
        throw ConfigError(fmt::format("{}: {} '{}' at z {:.3f} m is inside pallet '{}' ({}), whose top is at {:.3f} m",
                                      a.where, a.shape.name, a.name, a.p_world_bottom.z(), pallet.name,
                                      pallet.where, top));
      }
    }
  }
  for (std::size_t i = 0; i < scenario.pallets.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      const PalletSpec& a = scenario.pallets[i];
      const PalletSpec& b = scenario.pallets[j];
      if (overlap(footprint_of(a), footprint_of(b), 0.0)) {
        throw ConfigError(fmt::format("{}: pallet '{}' at ({:.3f}, {:.3f}) overlaps pallet '{}' ({}) at ({:.3f}, {:.3f})", a.where,
                                      a.name, a.pose.x_m, a.pose.y_m, b.name, b.where, b.pose.x_m, b.pose.y_m));
      }
    }
  }
}

}  // namespace

Scenario load_scenario(const ConfigNode& node, const std::filesystem::path& root) {
  node.expect_only({"name", "seed", "physics", "robot", "truck", "hall", "warehouse", "pallets", "objects", "people", "palm_camera",
                    "half_pallet"});
  Scenario scenario;
  scenario.name = node.get<std::string>("name");
  scenario.seed = node.get<std::uint64_t>("seed");

  if (auto physics = node.find("physics")) {
    physics->expect_only({"timestep", "sleep"});
    scenario.timestep_s = physics->get_or<double>("timestep", scenario.timestep_s);
    scenario.sleep = physics->get_or<bool>("sleep", scenario.sleep);
    if (scenario.timestep_s < 1e-4 || scenario.timestep_s > 0.005) {
      (*physics)["timestep"].fail(fmt::format("expected 0.0001 to 0.005 s, got {}", scenario.timestep_s));
    }
  }

  const ConfigNode robot_node = node["robot"];
  robot_node.expect_only({"urdf", "mjcf", "mjcf_actuation", "catalog", "initial_joint_positions", "initial_opening"});
  scenario.urdf = read_file_path(robot_node["urdf"], root);
  scenario.catalog_file = robot_node.has("catalog") ? read_file_path(robot_node["catalog"], root) : root / "models/apple/catalog.yaml";
  scenario.catalog = catalog::load_catalog(scenario.catalog_file);
  scenario.mjcf_body = read_file_path(robot_node["mjcf"], root);
  scenario.mjcf_actuation = read_file_path(robot_node["mjcf_actuation"], root);
  const ConfigNode q_node = robot_node["initial_joint_positions"];
  const auto q0 = read_fixed(q_node, kArmDof);
  scenario.initial_q.resize(kArmDof);
  for (int j = 0; j < kArmDof; ++j) scenario.initial_q[j] = q0[static_cast<std::size_t>(j)];
  scenario.initial_opening_rad = robot_node.get_or<double>("initial_opening", 0.0);

  bool truck_pose_given = false;
  if (auto truck = node.find("truck")) {
    truck->expect_only({"pose", "half_pallet"});
    truck_pose_given = truck->has("pose");
    if (truck_pose_given) scenario.truck = read_pose2((*truck)["pose"]);
    scenario.half_pallet_on_forks = truck->get_or<bool>("half_pallet", true);
  }

  if (auto hall = node.find("hall")) {
    hall->expect_only({"size", "wall_height", "pillars", "racks"});
    if (hall->has("size")) {
      const auto size = read_fixed((*hall)["size"], 2);
      scenario.hall_size_m = {size[0], size[1]};
      if (size[0] < 4.0 || size[1] < 4.0) (*hall)["size"].fail("expected at least 4 x 4 m");
    }
    scenario.wall_height_m = hall->get_or<double>("wall_height", scenario.wall_height_m);
    if (auto pillars = hall->find("pillars")) {
      for (std::size_t i = 0; i < pillars->size(); ++i) {
        const auto p = read_fixed(pillars->at(i), 2);
        scenario.pillars.emplace_back(p[0], p[1]);
      }
    }
    if (auto racks = hall->find("racks")) {
      for (std::size_t i = 0; i < racks->size(); ++i) {
        RackSpec rack;
        rack.pose = read_pose2(racks->at(i));
        scenario.racks.push_back(rack);
      }
    }
  }

  if (auto pallets = node.find("pallets")) {
    for (std::size_t i = 0; i < pallets->size(); ++i) {
      const ConfigNode p = pallets->at(i);
      p.expect_only({"name", "type", "pose", "load_height", "goods"});
      PalletSpec pallet{.name = p.get<std::string>("name"), .geometry = read_type(p["type"], scenario.catalog.pallets, "pallet type"),
                        .pose = read_pose2(p["pose"]), .load_height_m = p.get_or<double>("load_height", 0.0), .where = p.where()};
      if (!(pallet.load_height_m >= 0.0 && pallet.load_height_m <= 2.0)) {
        p["load_height"].fail(fmt::format("expected 0 to 2 m, got {}", pallet.load_height_m));
      }
      if (pallet.load_height_m > 0.0 && p.has("goods")) p["goods"].fail("a pallet has a wrapped load or goods, not both");
      scenario.pallets.push_back(pallet);
      if (auto goods = p.find("goods")) {
        goods->expect_only({"type", "rows", "columns", "pitch"});
        const catalog::GoodsGeometry& type = read_type((*goods)["type"], scenario.catalog.goods, "goods type");
        const int rows = goods->get<int>("rows");
        const int columns = goods->get<int>("columns");
        // pitch: one value for both directions, or [along the columns (x), along the rows (y)].
        const ConfigNode pitch_node = (*goods)["pitch"];
        const std::vector<double> pitch =
            pitch_node.is_sequence() ? read_fixed(pitch_node, 2) : std::vector<double>(2, pitch_node.as<double>());
        const Eigen::Vector3d size(pallet.geometry.length_m, pallet.geometry.width_m, pallet.geometry.height_m);
        const double r = type.radius_m;
        if (rows < 1 || columns < 1) goods->fail("expected rows and columns >= 1");
        if (std::min(pitch[0], pitch[1]) < 2.0 * r) {
          pitch_node.fail(fmt::format("{} m is less than the diameter {} m: goods inside each other", std::min(pitch[0], pitch[1]), 2.0 * r));
        }
        if ((columns - 1) * pitch[0] + 2.0 * r > size.x() || (rows - 1) * pitch[1] + 2.0 * r > size.y()) {
          goods->fail(fmt::format("{} x {} goods at pitch {} x {} m do not fit on a {} x {} m pallet", rows, columns, pitch[0], pitch[1],
                                  size.x(), size.y()));
        }
        const double c = std::cos(pallet.pose.theta_rad), s = std::sin(pallet.pose.theta_rad);
        for (int row = 0; row < rows; ++row) {
          for (int col = 0; col < columns; ++col) {
            const double px = (col - 0.5 * (columns - 1)) * pitch[0];
            const double py = (row - 0.5 * (rows - 1)) * pitch[1];
            GoodsSpec spec{.name = fmt::format("{}_{}_{:02d}", pallet.name, type.name, row * columns + col),
                           .shape = type,
                           .p_world_bottom = {pallet.pose.x_m + c * px - s * py, pallet.pose.y_m + s * px + c * py, size.z()},
                           .where = goods->where()};
            scenario.goods.push_back(spec);
          }
        }
      }
    }
  }

  if (auto objects = node.find("objects")) {
    for (std::size_t i = 0; i < objects->size(); ++i) {
      const ConfigNode o = objects->at(i);
      o.expect_only({"name", "type", "position", "radius"});
      const auto p = read_fixed(o["position"], 3);
      catalog::GoodsGeometry shape = read_type(o["type"], scenario.catalog.goods, "goods type");
      if (auto radius = o.find("radius")) {
        shape.radius_m = radius->as<double>();
        if (!(shape.radius_m >= 0.01 && shape.radius_m <= 0.1)) radius->fail(fmt::format("expected 0.01 to 0.1 m, got {}", shape.radius_m));
      }
      scenario.goods.push_back({.name = o.get_or<std::string>("name", fmt::format("object_{}", i)),
                                .shape = shape,
                                .p_world_bottom = {p[0], p[1], p[2]},
                                .where = o.where()});
    }
  }

  if (auto people = node.find("people")) {
    for (std::size_t i = 0; i < people->size(); ++i) {
      const ConfigNode p = people->at(i);
      p.expect_only({"name", "path", "speed", "pause", "start", "loop", "vest"});
      PersonSpec person{.name = p.get_or<std::string>("name", fmt::format("person_{:02d}", i)),
                        .path = {},
                        .speed_m_s = p.get_or<double>("speed", 1.2),
                        .pause_s = p.get_or<double>("pause", 0.0),
                        .start_s = p.get_or<double>("start", 0.0),
                        .loop = p.get_or<bool>("loop", true),
                        .vest = p.get_or<bool>("vest", true),
                        .where = p.where()};
      const ConfigNode path = p["path"];
      for (std::size_t k = 0; k < path.size(); ++k) {
        const auto w = read_fixed(path.at(k), 2);
        person.path.emplace_back(w[0], w[1]);
      }
      double length_m = 0.0;
      for (std::size_t k = 1; k < person.path.size(); ++k) length_m += (person.path[k] - person.path[k - 1]).norm();
      if (person.path.size() < 2 || !(length_m > 0.1)) path.fail("expected at least two waypoints, at least 0.1 m of walk");
      if (!(person.speed_m_s >= 0.1 && person.speed_m_s <= 3.0)) p["speed"].fail(fmt::format("expected 0.1 to 3 m/s, got {}", person.speed_m_s));
      if (!(person.pause_s >= 0.0 && person.pause_s <= 600.0)) p["pause"].fail(fmt::format("expected 0 to 600 s, got {}", person.pause_s));
      if (!std::isfinite(person.start_s)) p["start"].fail("expected a finite time");
      scenario.people.push_back(std::move(person));
    }
  }

  if (auto warehouse = node.find("warehouse")) {
    warehouse->expect_only({"seed", "size", "aisle_width", "shelf_fill", "floor_pallets", "people"});
    if (auto hall = node.find("hall"); hall && (hall->has("pillars") || hall->has("racks") || hall->has("size"))) {
      (*warehouse).fail("a generated warehouse replaces the hall's size, pillars and racks: give them in one place");
    }
    WarehouseSpec spec;
    spec.seed = warehouse->get_or<std::uint64_t>("seed", scenario.seed);
    if (warehouse->has("size")) {
      const auto size = read_fixed((*warehouse)["size"], 2);
      spec.size_m = {size[0], size[1]};
    }
    spec.aisle_width_m = warehouse->get_or<double>("aisle_width", spec.aisle_width_m);
    spec.shelf_fill = warehouse->get_or<double>("shelf_fill", spec.shelf_fill);
    spec.floor_pallets = warehouse->get_or<int>("floor_pallets", spec.floor_pallets);
    spec.people = warehouse->get_or<int>("people", spec.people);
    const Pose2 truck = scenario.truck;
    try {
      generate_warehouse(spec, scenario);
    } catch (const std::invalid_argument& e) {
      warehouse->fail(e.what());
    }
    if (truck_pose_given) scenario.truck = truck;
  }

  if (auto camera = node.find("palm_camera")) {
    camera->expect_only({"noise", "sigma_at_1m", "quantization_at_1m", "edge_dropout", "random_dropout"});
    DepthNoiseSpec& noise = scenario.palm_camera_noise;
    noise.enabled = camera->get_or<bool>("noise", noise.enabled);
    noise.sigma_at_1m_m = camera->get_or<double>("sigma_at_1m", noise.sigma_at_1m_m);
    noise.quantization_at_1m_m = camera->get_or<double>("quantization_at_1m", noise.quantization_at_1m_m);
    noise.edge_dropout = camera->get_or<double>("edge_dropout", noise.edge_dropout);
    noise.random_dropout = camera->get_or<double>("random_dropout", noise.random_dropout);
  }

  if (auto half = node.find("half_pallet")) {
    half->expect_only({"pose"});
    if (scenario.half_pallet_on_forks) half->fail("the half pallet is on the forks (truck.half_pallet): set that false to stand it on the floor");
    scenario.half_pallet_on_floor = read_pose2((*half)["pose"]);
    const PalletSpec standing{.name = "half_pallet", .geometry = scenario.catalog.pallet("eur_half"), .pose = *scenario.half_pallet_on_floor,
                              .where = half->where()};
    for (const PalletSpec& pallet : scenario.pallets) {
      if (overlap(footprint_of(standing), footprint_of(pallet), 0.0)) {
        half->fail(fmt::format("the half pallet overlaps pallet '{}' ({})", pallet.name, pallet.where));
      }
    }
  }

  check_no_overlap(scenario);
  return scenario;
}

Scenario load_scenario_file(const std::filesystem::path& file, const std::filesystem::path& root) {
  return load_scenario(ConfigNode::load_file(file), root);
}

}  // namespace apple::sim
