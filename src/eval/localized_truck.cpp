#include "apple/eval/localized_truck.hpp"

#include "apple/core/se3.hpp"
#include "apple/sim/world.hpp"

namespace apple::eval {

LocalizedTruck::LocalizedTruck(sim::World& world, const nav::NdtMap& map, const LocalizationConfig& config, std::uint64_t seed)
    : world_(world), truck_(world.truck()), lidar_(world.lidar()), config_(config), mcl_(map, config.mcl, seed) {
  (void)truck_.read(state_);
  odometry_.emplace(truck_.info().geometry, Pose2{}, state_.drive_wheel_angle_rad, state_.steering_rad);
  const Pose2 start = truth();
  mcl_.initialize(start, config.initial_sigma_m, config.initial_sigma_rad);
  estimate_at_scan_ = start;
  scan_period_s_ = 1.0 / lidar_.info().rate_hz;
  next_scan_s_ = world_.time_s() + scan_period_s_;
}

void LocalizedTruck::step() {
  world_.step();
  if (truck_.read(state_) == interfaces::TruckStatus::kOk) (void)odometry_->update(state_.drive_wheel_angle_rad, state_.steering_rad);
  if (world_.time_s() + 1e-9 < next_scan_s_) return;
  next_scan_s_ += scan_period_s_;
  if (lidar_.capture(scan_) == interfaces::LidarStatus::kOk) {
    const Pose2 odometry = odometry_->pose();
    (void)nav::scan_points(scan_, lidar_.info(), relative_pose(odometry, odometry_at_scan_), config_.points, points_);
    const nav::MclUpdate update = mcl_.update(points_, scan_.T_base_lidar.translation(), odometry);
    estimate_at_scan_ = update.estimate.mean;
    odometry_at_scan_ = odometry;
  }
}

void LocalizedTruck::step_for(double seconds) {
  const double until = world_.time_s() + seconds;
  while (world_.time_s() < until) step();
}

Pose2 LocalizedTruck::estimate() const { return compose(estimate_at_scan_, relative_pose(odometry_at_scan_, odometry_->pose())); }
Pose2 LocalizedTruck::truth() const { return planar_pose(world_.T_world_base()); }
double LocalizedTruck::time_s() const { return world_.time_s(); }

}  // namespace apple::eval
