#include "apple/nav/tricycle.hpp"

#include <cmath>

namespace apple::nav {
namespace {

/// sin(u) / u, with its series near 0 where the quotient loses digits.
double sinc(double u) {
  if (std::abs(u) < 1e-4) return 1.0 - u * u / 6.0;
  return std::sin(u) / u;
}

}  // namespace

ArcStep arc_step(double wheel_distance_m, double steering_rad, const TricycleGeometry& geometry) {
  return {.distance_m = wheel_distance_m * std::cos(steering_rad),
          .turn_rad = wheel_distance_m * std::sin(steering_rad) / geometry.wheelbase_m};
}

Pose2 advance(const Pose2& start, const ArcStep& step) {
  // The chord of an arc of length s turning by dtheta is s sinc(dtheta / 2) long and points at the
  // mean heading.
  const double half_turn = 0.5 * step.turn_rad;
  const double chord = step.distance_m * sinc(half_turn);
  const double heading = start.theta_rad + half_turn;
  return {.x_m = start.x_m + chord * std::cos(heading),
          .y_m = start.y_m + chord * std::sin(heading),
          .theta_rad = start.theta_rad + step.turn_rad};
}

WheelOdometry::WheelOdometry(const TricycleGeometry& geometry, const Pose2& pose, double wheel_angle_rad,
                             double steering_rad)
    : geometry_(geometry), pose_(pose), wheel_angle_rad_(wheel_angle_rad), steering_rad_(steering_rad) {}

const Pose2& WheelOdometry::update(double wheel_angle_rad, double steering_rad) {
  const double wheel_distance_m = (wheel_angle_rad - wheel_angle_rad_) * geometry_.drive_wheel_radius_m;
  const ArcStep step = arc_step(wheel_distance_m, 0.5 * (steering_rad_ + steering_rad), geometry_);
  pose_ = advance(pose_, step);
  travelled_m_ += std::abs(step.distance_m);
  wheel_angle_rad_ = wheel_angle_rad;
  steering_rad_ = steering_rad;
  return pose_;
}

}  // namespace apple::nav
