#include "apple/nav/tricycle.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace apple::nav {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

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

DriveCommand limit_command(const DriveCommand& current, const DriveCommand& wanted, double dt_s,
                           const TricycleGeometry& geometry, const TricycleLimits& limits) {
  if (!std::isfinite(current.speed_m_s) || !std::isfinite(current.steering_rad) || !std::isfinite(wanted.speed_m_s) ||
      !std::isfinite(wanted.steering_rad) || !(dt_s > 0.0) || !std::isfinite(dt_s)) {
    throw std::invalid_argument(fmt::format(
        "limit_command: current (speed {} m/s, steering {} rad), wanted (speed {} m/s, steering {} rad) must be "
        "finite and dt {} s positive",
        current.speed_m_s, current.steering_rad, wanted.speed_m_s, wanted.steering_rad, dt_s));
  }
  const double steering_step = limits.max_steering_rate_rad_s * dt_s;
  const double speed_step = limits.max_acceleration_m_s2 * dt_s;
  const double centripetal_budget = limits.max_centripetal_m_s2 * geometry.wheelbase_m;  // v^2 |tan(phi)|
  double steering = std::clamp(wanted.steering_rad, -limits.max_steering_rad, limits.max_steering_rad);
  steering = std::clamp(steering, current.steering_rad - steering_step, current.steering_rad + steering_step);
  // No sharper than the slowest speed reachable in dt allows.
  const double slowest = std::max(std::abs(current.speed_m_s) - speed_step, 0.0);
  if (slowest > 0.0) {
    const double sharpest = std::atan(centripetal_budget / (slowest * slowest));
    steering = std::clamp(steering, -sharpest, sharpest);
  }
  const double tan_steering = std::abs(std::tan(steering));
  const double cap = tan_steering > 0.0 ? std::sqrt(centripetal_budget / tan_steering) : kInf;
  double speed = std::clamp(wanted.speed_m_s, -limits.max_reverse_speed_m_s, limits.max_forward_speed_m_s);
  speed = std::clamp(speed, -cap, cap);
  speed = std::clamp(speed, current.speed_m_s - speed_step, current.speed_m_s + speed_step);

  // The turn rate's change: where too fast, the largest share of the way from `current` that
  // keeps it within the limit (bisection; the share 0 always does). The box limits above hold
  // for any share; the centripetal one, not convex, is held in the property test.
  const double L = geometry.wheelbase_m;
  const double yaw_step = max_yaw_acceleration_rad_s2(limits, geometry) * dt_s;
  const double rate_now = current.speed_m_s * std::tan(current.steering_rad) / L;
  auto rate_change = [&](double share) {
    const double v = current.speed_m_s + share * (speed - current.speed_m_s);
    const double phi = current.steering_rad + share * (steering - current.steering_rad);
    return std::abs(v * std::tan(phi) / L - rate_now);
  };
  if (rate_change(1.0) <= yaw_step) return {.speed_m_s = speed, .steering_rad = steering};
  double feasible = 0.0;
  double infeasible = 1.0;
  for (int k = 0; k < 40; ++k) {
    const double share = 0.5 * (feasible + infeasible);
    (rate_change(share) <= yaw_step ? feasible : infeasible) = share;
  }
  return {.speed_m_s = current.speed_m_s + feasible * (speed - current.speed_m_s),
          .steering_rad = current.steering_rad + feasible * (steering - current.steering_rad)};
}

double max_yaw_acceleration_rad_s2(const TricycleLimits& limits, const TricycleGeometry& geometry) {
  return limits.max_acceleration_m_s2 / geometry.wheelbase_m;
}

WheelOdometry::WheelOdometry(const TricycleGeometry& geometry, const Pose2& pose, double wheel_angle_rad,
                             double steering_rad)
    : geometry_(geometry), pose_(pose), wheel_angle_rad_(wheel_angle_rad), steering_rad_(steering_rad) {}

OdometryStatus WheelOdometry::update(double wheel_angle_rad, double steering_rad) {
  if (!std::isfinite(wheel_angle_rad) || !std::isfinite(steering_rad)) return OdometryStatus::kNotFinite;
  const double wheel_distance_m = (wheel_angle_rad - wheel_angle_rad_) * geometry_.drive_wheel_radius_m;
  const ArcStep step = arc_step(wheel_distance_m, 0.5 * (steering_rad_ + steering_rad), geometry_);
  pose_ = advance(pose_, step);
  travelled_m_ += std::abs(step.distance_m);
  wheel_angle_rad_ = wheel_angle_rad;
  steering_rad_ = steering_rad;
  return OdometryStatus::kOk;
}

}  // namespace apple::nav
