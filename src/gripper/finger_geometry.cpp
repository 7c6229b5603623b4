#include "apple/gripper/finger_geometry.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace apple::gripper {
namespace {

/// Distance from `p` to the segment from `a` along `u` (unit) for `length`.
double segment_distance(const Eigen::Vector2d& a, const Eigen::Vector2d& u, double length, const Eigen::Vector2d& p) {
  const double t = std::clamp((p - a).dot(u), 0.0, length);
  return (p - (a + t * u)).norm();
}

/// Clearance of both fingers standing straight at the opening whose sine and cosine are given (the
/// trigonometry is the costly part, so callers that vary only the disc compute it once).
double standing_clearance(const catalog::FingerGeometry& finger, double sin_theta, double cos_theta, const Eigen::Vector2d& p_palm,
                          double radius_m) {
  double clearance = std::numeric_limits<double>::infinity();
  for (const double side : {1.0, -1.0}) {
    const FingerLine line = finger_line(finger, sin_theta, cos_theta, side);
    const double thickness = (p_palm - line.pivot).dot(line.pad_normal) >= 0.0 ? finger.pad_offset_m : finger.back_offset_m;
    clearance = std::min(clearance, segment_distance(line.pivot, line.along, finger.finger_length_m, p_palm) - thickness - radius_m);
  }
  return clearance;
}

/// The pad contact angle at `axis_x_m` while the contact lies on the distal phalanx; NaN once it has
/// reached the proximal one (where the distal phalanges start to wrap) or there is none.
double distal_contact_angle(const catalog::FingerGeometry& finger, double radius_m, double axis_x_m) {
  const double theta = pad_contact_angle(finger, radius_m, axis_x_m);
  if (std::isnan(theta) || contact_along_finger(finger, axis_x_m, theta) < finger.phalanx_length_m) {
    return std::numeric_limits<double>::quiet_NaN();
  }
  return theta;
}

}  // namespace

FingerLine finger_line(const catalog::FingerGeometry& finger, double sin_theta, double cos_theta, double side) {
  return {.pivot = {finger.pivot_x_m, side * finger.pivot_y_m},
          .along = {sin_theta, side * cos_theta},
          .pad_normal = {cos_theta, -side * sin_theta}};
}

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
  if (contact_along_finger(finger, axis_x_m, theta) > finger.finger_length_m) return std::numeric_limits<double>::quiet_NaN();
  return theta;
}

double contact_along_finger(const catalog::FingerGeometry& finger, double axis_x_m, double theta_rad) {
  // The foot of the axis on the finger line of the +y finger, from its pivot.
  return Eigen::Vector2d(axis_x_m - finger.pivot_x_m, -finger.pivot_y_m).dot(Eigen::Vector2d(std::sin(theta_rad), std::cos(theta_rad)));
}

double held_axis_x(const catalog::FingerGeometry& finger, double radius_m, double theta_rad, double compression_m) {
  const double front = finger.palm_front_m + radius_m;
  const double c = std::cos(theta_rad);
  if (c < 1e-3) return front;
  return std::max(front, finger.pivot_x_m + (radius_m + finger.pad_offset_m - compression_m - finger.pivot_y_m * std::sin(theta_rad)) / c);
}

double sweep_clearance(const catalog::FingerGeometry& finger, double from_rad, double to_rad, const Eigen::Vector2d& p_palm, double radius_m) {
  // Both ends and every multiple of 0.01 rad between (at the 0.15 m fingertip the sweep moves
  // 1.5 mm between samples), their sines and cosines from a table: the target choice sweeps
  // thousands of times per detection.
  constexpr double kStep = 0.01;
  constexpr int kTable = 160;  // covers 0 to 1.59 rad, past fully closed
  static const std::array<Eigen::Vector2d, kTable> sin_cos = [] {
    std::array<Eigen::Vector2d, kTable> table;
    for (int k = 0; k < kTable; ++k) table[static_cast<std::size_t>(k)] = {std::sin(k * kStep), std::cos(k * kStep)};
    return table;
  }();
  const double low = std::min(from_rad, to_rad), high = std::max(from_rad, to_rad);
  double clearance = std::min(standing_clearance(finger, std::sin(low), std::cos(low), p_palm, radius_m),
                              standing_clearance(finger, std::sin(high), std::cos(high), p_palm, radius_m));
  for (int k = static_cast<int>(std::floor(low / kStep)) + 1; k * kStep < high; ++k) {
    const Eigen::Vector2d sc = k >= 0 && k < kTable ? sin_cos[static_cast<std::size_t>(k)] : Eigen::Vector2d(std::sin(k * kStep), std::cos(k * kStep));
    clearance = std::min(clearance, standing_clearance(finger, sc.x(), sc.y(), p_palm, radius_m));
  }
  return clearance;
}

double closing_sweep_clearance(const catalog::FingerGeometry& finger, double closed_rad, const Eigen::Vector2d& p_palm, double radius_m) {
  return sweep_clearance(finger, 0.0, std::max(closed_rad, 0.0), p_palm, radius_m);
}

double approach_clearance(const catalog::FingerGeometry& finger, double opening_rad, const Eigen::Vector2d& p_palm, double radius_m,
                          double travel_m) {
  constexpr double kStep = 0.005;
  const double sin_theta = std::sin(opening_rad), cos_theta = std::cos(opening_rad);
  // The palm `back` behind its grasp pose sees the disc `back` farther along its x axis.
  double clearance = standing_clearance(finger, sin_theta, cos_theta, p_palm + Eigen::Vector2d(travel_m, 0.0), radius_m);
  for (double back = 0.0; back < travel_m; back += kStep) {
    clearance = std::min(clearance, standing_clearance(finger, sin_theta, cos_theta, p_palm + Eigen::Vector2d(back, 0.0), radius_m));
  }
  return clearance;
}

double pull_in_clearance(const catalog::FingerGeometry& finger, double radius_m, double axis_x_m, const Eigen::Vector2d& p_palm,
                         double disc_radius_m) {
  constexpr double kStep = 0.002;  // of the object's travel: the fingertips move about as far
  double clearance = std::numeric_limits<double>::infinity();
  for (double x = axis_x_m; x > finger.palm_front_m + radius_m; x -= kStep) {
    const double theta = distal_contact_angle(finger, radius_m, x);
    if (std::isnan(theta)) break;
    clearance = std::min(clearance, standing_clearance(finger, std::sin(theta), std::cos(theta), p_palm, disc_radius_m));
  }
  return clearance;
}

double wrap_start_x(const catalog::FingerGeometry& finger, double radius_m, double axis_x_m) {
  constexpr double kStep = 0.001;
  double x = axis_x_m;
  while (x > finger.palm_front_m + radius_m && !std::isnan(distal_contact_angle(finger, radius_m, x))) x -= kStep;
  return x;
}

double wrap_clearance(const catalog::FingerGeometry& finger, double radius_m, const Eigen::Vector2d& p_object, double disc_radius_m,
                      double palm_side_rad) {
  // Angle of the disc round the object from the palm's direction (-x): π is the far side.
  const double from_palm = std::abs(std::atan2(p_object.y(), -p_object.x()));
  if (from_palm < palm_side_rad) return std::numeric_limits<double>::infinity();
  const double tip_reach = std::hypot(radius_m + finger.pad_offset_m, finger.finger_length_m - finger.phalanx_length_m) + finger.back_offset_m;
  return p_object.norm() - disc_radius_m - tip_reach;
}

}  // namespace apple::gripper
