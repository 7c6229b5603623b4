#include "apple/nav/truck_localizer.hpp"

#include <stdexcept>

namespace apple::nav {

TruckLocalizer::TruckLocalizer(const NdtMap& map, const interfaces::TricycleGeometry& geometry, const TruckLocalizerConfig& config,
                               std::uint64_t seed)
    : geometry_(geometry), config_(config), mcl_(map, config.mcl, seed) {}

void TruckLocalizer::initialize(const Pose2& pose, double sigma_m, double sigma_rad, const interfaces::TruckState& state) {
  odometry_.emplace(geometry_, Pose2{}, state.drive_wheel_angle_rad, state.steering_rad);
  mcl_.initialize(pose, sigma_m, sigma_rad);
  estimate_at_scan_ = pose;
  odometry_at_scan_ = Pose2{};
  update_ = {};
}

void TruckLocalizer::on_truck_state(const interfaces::TruckState& state) {
  if (!odometry_) throw std::logic_error("TruckLocalizer: a truck state before initialize()");
  (void)odometry_->update(state.drive_wheel_angle_rad, state.steering_rad);
}

const MclUpdate& TruckLocalizer::on_scan(const interfaces::LidarScan& scan, const interfaces::LidarInfo& info) {
  if (!odometry_) throw std::logic_error("TruckLocalizer: a scan before initialize()");
  const Pose2 odometry = odometry_->pose();
  (void)scan_points(scan, info, relative_pose(odometry, odometry_at_scan_), config_.points, points_);
  update_ = mcl_.update(points_, scan.T_base_lidar.translation(), odometry);
  estimate_at_scan_ = update_.estimate.mean;
  odometry_at_scan_ = odometry;
  return update_;
}

Pose2 TruckLocalizer::estimate() const { return compose(estimate_at_scan_, relative_pose(odometry_at_scan_, odometry_->pose())); }

}  // namespace apple::nav
