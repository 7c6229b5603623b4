#include "apple/gripper/finger_geometry.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace apple::gripper {
namespace {

/// Distance from `p` to the segment from `a` along `u` (unit) for `length`.
double segment_distance(const Eigen::Vector2d& a, const Eigen::Vector2d& u, double length, const Eigen::Vector2d& p) {
  const double t = std::clamp((p - a).dot(u), 0.0, length);
  return (p - (a + t * u)).norm();
}

}  // namespace

double pad_contact_angle(const catalog::FingerGeometry& finger, double radius_m, double axis_x_m) {
  // a cos θ + b sin θ = c with a = axis_x - pivot_x, b = pivot_y: θ = φ + acos(c / R), φ = atan2(b, a).
  const double a = axis_x_m - finger.pivot_x_m;
  const double b = finger.pivot_y_m;
  const double c = radius_m + finger.pad_offset_m;
  const double R = std::hypot(a, b);
  if (R < c) return std::numeric_limits<double>::quiet_NaN();  // the axis is too close: the pads never clear it
  const double theta = std::atan2(b, a) + std::acos(c / R);
  if (!(theta <= 0.5 * M_PI)) return std::numeric_limits<double>::quiet_NaN();
  // Where along the finger the pad touches: the foot of the axis on the finger line.
  const Eigen::Vector2d u(std::sin(theta), std::cos(theta));
  const double along = Eigen::Vector2d(a, -b).dot(u);
  if (along > finger.finger_length_m) return std::numeric_limits<double>::quiet_NaN();
  return theta;
}

double held_axis_x(const catalog::FingerGeometry& finger, double radius_m, double theta_rad, double compression_m) {
  const double front = finger.palm_front_m + radius_m;
  const double c = std::cos(theta_rad);
  if (c < 1e-3) return front;
  return std::max(front, finger.pivot_x_m + (radius_m + finger.pad_offset_m - compression_m - finger.pivot_y_m * std::sin(theta_rad)) / c);
}

double sweep_clearance(const catalog::FingerGeometry& finger, double from_rad, double to_rad, const Eigen::Vector2d& p_palm, double radius_m) {
  // 0.01 rad steps: at the 0.15 m fingertip the sweep moves 1.5 mm between samples.
  constexpr double kStep = 0.01;
  const double low = std::min(from_rad, to_rad), high = std::max(from_rad, to_rad);
  double clearance = std::numeric_limits<double>::infinity();
  const int steps = static_cast<int>(std::ceil((high - low) / kStep));
  for (int i = 0; i <= steps; ++i) {
    const double theta = std::min(low + i * kStep, high);
    for (const double side : {1.0, -1.0}) {
      const Eigen::Vector2d pivot(finger.pivot_x_m, side * finger.pivot_y_m);
      const Eigen::Vector2d u(std::sin(theta), side * std::cos(theta));
      const Eigen::Vector2d pad_normal(std::cos(theta), -side * std::sin(theta));  // towards the other finger
      const double thickness = (p_palm - pivot).dot(pad_normal) >= 0.0 ? finger.pad_offset_m : finger.back_offset_m;
      clearance = std::min(clearance, segment_distance(pivot, u, finger.finger_length_m, p_palm) - thickness - radius_m);
    }
  }
  return clearance;
}

double closing_sweep_clearance(const catalog::FingerGeometry& finger, double closed_rad, const Eigen::Vector2d& p_palm, double radius_m) {
  return sweep_clearance(finger, 0.0, std::max(closed_rad, 0.0), p_palm, radius_m);
}

}  // namespace apple::gripper
