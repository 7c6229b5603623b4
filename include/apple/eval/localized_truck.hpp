#pragma once
// The simulated truck with its localization, as the drive and dock evaluations run it: the world
// stepped, the wheel odometry updated every physics step, NDT-MCL at every lidar scan (on a map of
// the hall), and the estimate between scans carried forward by the odometry. The truth is the
// simulator's, for measuring only.

#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "apple/core/pose2.hpp"
#include "apple/interfaces/lidar.hpp"
#include "apple/interfaces/truck_driver.hpp"
#include "apple/nav/ndt_map.hpp"
#include "apple/nav/ndt_mcl.hpp"
#include "apple/nav/scan_points.hpp"
#include "apple/nav/tricycle.hpp"

namespace apple::sim {
class World;
}

namespace apple::eval {

struct LocalizationConfig {
  nav::NdtMclConfig mcl;
  nav::ScanPointsConfig points;
  double initial_sigma_m = 0.05;    // the particles start around the truth with this spread
  double initial_sigma_rad = 0.01;
};

class LocalizedTruck {
 public:
  /// The localization starts around the world's truth (LocalizationConfig's spread), seeded.
  LocalizedTruck(sim::World& world, const nav::NdtMap& map, const LocalizationConfig& config, std::uint64_t seed);

  /// One physics step, the odometry, and a localization update when a scan is due.
  void step();
  void step_for(double seconds);

  /// The last scan's estimate moved on by the odometry since (map frame).
  [[nodiscard]] Pose2 estimate() const;
  /// The wheel odometry alone: smooth, drifting, in its own frame (the truck's start).
  [[nodiscard]] const Pose2& odometry() const { return odometry_->pose(); }
  [[nodiscard]] Pose2 truth() const;
  [[nodiscard]] const interfaces::TruckState& state() const { return state_; }
  [[nodiscard]] double time_s() const;
  [[nodiscard]] sim::World& world() { return world_; }

 private:
  sim::World& world_;
  interfaces::TruckDriver& truck_;
  interfaces::Lidar& lidar_;
  LocalizationConfig config_;
  nav::NdtMcl mcl_;
  interfaces::TruckState state_;
  std::optional<nav::WheelOdometry> odometry_;
  Pose2 estimate_at_scan_;
  Pose2 odometry_at_scan_;
  interfaces::LidarScan scan_;
  std::vector<Eigen::Vector3d> points_;
  double scan_period_s_ = 0.1;
  double next_scan_s_ = 0.0;
};

}  // namespace apple::eval
