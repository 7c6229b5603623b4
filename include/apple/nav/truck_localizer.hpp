#pragma once
// TruckLocalizer: the truck's pose as its controllers read it, from the encoders and the lidar.
// The wheel odometry integrates every state the truck driver reports (smooth, drifting, in its own
// frame, the truck's start); NDT-MCL corrects the map pose at every lidar scan; between scans the
// last scan's estimate is carried forward by the odometry since, so the pose a controller reads
// moves smoothly at the driver's rate and jumps only by a scan's correction. Pure: the caller feeds
// states and scans as they come (executive::TruckLoop on the drivers).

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

namespace apple::nav {

struct TruckLocalizerConfig {
  NdtMclConfig mcl;
  ScanPointsConfig points;
};

class TruckLocalizer {
 public:
  /// `map` must outlive the localizer.
  TruckLocalizer(const NdtMap& map, const interfaces::TricycleGeometry& geometry, const TruckLocalizerConfig& config, std::uint64_t seed);

  /// Starts the particles around `pose` (map frame) with the given spread, and the odometry at
  /// `state`'s encoder readings.
  void initialize(const Pose2& pose, double sigma_m, double sigma_rad, const interfaces::TruckState& state);
  [[nodiscard]] bool initialized() const { return odometry_.has_value(); }

  /// Every state the driver reports: the odometry moves on.
  void on_truck_state(const interfaces::TruckState& state);
  /// A full lidar revolution: undistorted by the odometry over its sweep, then an MCL update.
  const MclUpdate& on_scan(const interfaces::LidarScan& scan, const interfaces::LidarInfo& info);

  /// The last scan's estimate moved on by the odometry since (map frame).
  [[nodiscard]] Pose2 estimate() const;
  /// The wheel odometry alone (its own frame).
  [[nodiscard]] const Pose2& odometry() const { return odometry_->pose(); }
  /// The last scan's update (default before the first).
  [[nodiscard]] const MclUpdate& last_update() const { return update_; }

 private:
  interfaces::TricycleGeometry geometry_;
  TruckLocalizerConfig config_;
  NdtMcl mcl_;
  std::optional<WheelOdometry> odometry_;
  Pose2 estimate_at_scan_;
  Pose2 odometry_at_scan_;
  MclUpdate update_;
  std::vector<Eigen::Vector3d> points_;
};

}  // namespace apple::nav
