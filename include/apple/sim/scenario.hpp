#pragma once
// sim::Scenario: the world a simulation starts from, read from a scenario YAML (schema in
// docs/simulation.md). Loading validates everything a user can get wrong (unknown keys and model
// types, missing files, objects inside each other) and throws apple::ConfigError naming the file,
// the line and the key; sim::World then never fails on a loaded Scenario.

#include <Eigen/Core>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "apple/catalog/catalog.hpp"
#include "apple/core/config.hpp"
#include "apple/core/pose2.hpp"
#include "apple/robot/model.hpp"

namespace apple::sim {

/// Joints of the APPLE arm the simulated robot has (models/apple: the iiwa 14's seven).
inline constexpr int kArmDof = 7;

struct GoodsSpec {
  std::string name;           // unique MuJoCo body name, "storage_bottle_07", "object_2"
  catalog::GoodsGeometry shape;  // the catalogue's type (its name), or an object's own radius
  Eigen::Vector3d p_world_bottom = Eigen::Vector3d::Zero();  // m, centre of the bottom face
  std::string where;          // "file:line: key 'pallets.0.goods'", for messages
};

struct PalletSpec {
  std::string name;
  catalog::PalletGeometry geometry;  // the catalogue's type (its name)
  Pose2 pose;                 // centre of the footprint on the floor
  double load_height_m = 0.0; // a wrapped load (one box over the deck), 0 for none
  std::string where;
};

/// A pallet rack: uprights at its four corners, `levels` shelves, `slots` pallet places per level
/// along its length. A stored pallet and its load are part of the static rack.
struct RackSpec {
  Pose2 pose;                         // centre of the footprint
  Eigen::Vector3d size_m{2.7, 1.1, 3.0};  // length along its x, depth, height
  int levels = 3;
  int slots = 3;
  std::vector<double> stored_load_m;  // (levels x slots) row-major by level: the height of the load on
                                      // a stored EUR pallet, 0 for an empty slot; empty: no pallets
};

/// A person walking a path at a constant speed, pausing at each waypoint, back to the first
/// waypoint after the last when `loop` (else back and forth). People are kinematic (mocap bodies):
/// sensors see them, nothing collides with them (the safety supervisor keeps the truck away).
struct PersonSpec {
  std::string name;
  std::vector<Eigen::Vector2d> path;  // m, hall frame, at least two waypoints
  double speed_m_s = 1.2;
  double pause_s = 0.0;               // at each waypoint
  double start_s = 0.0;               // time offset into the walk at t = 0
  bool loop = true;
  bool vest = true;                   // a high-visibility vest
  std::string where;
};

/// A named floor area of the hall (the loading zone, the storage area).
struct ZoneSpec {
  std::string name;
  Eigen::Vector2d min_m = Eigen::Vector2d::Zero();
  Eigen::Vector2d max_m = Eigen::Vector2d::Zero();
};

struct DepthNoiseSpec {
  bool enabled = true;
  double sigma_at_1m_m = 0.0012;   // structured-light depth noise sigma = this * z^2 (z in m)
  double quantization_at_1m_m = 0.001;  // depth step = this * z^2
  double edge_dropout = 0.6;       // probability a pixel on a depth edge (> 5 cm jump) is missing
  double random_dropout = 0.005;   // probability any pixel is missing
};

struct Scenario {
  std::string name;
  std::uint64_t seed = 1;
  double timestep_s = 0.002;
  bool sleep = true;  // goods at rest sleep (frozen, no contacts) until something moves near them

  std::filesystem::path urdf;            // absolute
  std::filesystem::path mjcf_body;       // absolute, models/apple/apple_iiwa14_vf2.xml
  std::filesystem::path mjcf_actuation;  // absolute, models/apple/apple_iiwa14_vf2_actuation.xml
  std::filesystem::path catalog_file;    // absolute, models/apple/catalog.yaml unless robot.catalog names another
  catalog::Catalog catalog;              // the world facts the scene is built from
  JointVector initial_q;                 // (kArmDof) rad
  double initial_opening_rad = 0.0;

  Pose2 truck;
  bool half_pallet_on_forks = true;
  // Or the EUR half pallet stands on the floor here (its x the 0.8 m side, along its stringers:
  // the direction the forks enter), for the truck to pick it up.
  std::optional<Pose2> half_pallet_on_floor;

  Eigen::Vector2d hall_size_m{24.0, 16.0};
  double wall_height_m = 4.0;
  std::vector<Eigen::Vector2d> pillars;  // m, centres; 0.4 x 0.4 m, wall height
  std::vector<RackSpec> racks;

  std::vector<ZoneSpec> zones;

  std::vector<PalletSpec> pallets;
  std::vector<GoodsSpec> goods;
  std::vector<PersonSpec> people;

  DepthNoiseSpec palm_camera_noise;
};

/// Reads a scenario. Relative paths are taken from `root` (the folder with models/ and scenarios/).
/// Throws ConfigError "<file>:<line>: key '<key>': <what>" for any bad value.
[[nodiscard]] Scenario load_scenario(const ConfigNode& node, const std::filesystem::path& root);
[[nodiscard]] Scenario load_scenario_file(const std::filesystem::path& file, const std::filesystem::path& root);

}  // namespace apple::sim
