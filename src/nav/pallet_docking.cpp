#include "apple/nav/pallet_docking.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace apple::nav {
namespace {

bool finite(const Pose2& p) { return std::isfinite(p.x_m) && std::isfinite(p.y_m) && std::isfinite(p.theta_rad); }

// Where the fork tips reach the pallet's face: the distance still to go to the docked pose.
double entry_remaining_m(const DockingGeometry& geometry, const DockingConfig& config) {
  return geometry.fork_length_m - config.backrest_gap_m;
}

}  // namespace

const char* to_string(LineStatus status) {
  switch (status) {
    case LineStatus::kFollowing: return "following";
    case LineStatus::kArrived: return "arrived";
    case LineStatus::kNotFinite: return "not_finite";
  }
  return "unknown";
}

const char* to_string(DockStatus status) {
  switch (status) {
    case DockStatus::kInserting: return "inserting";
    case DockStatus::kDocked: return "docked";
    case DockStatus::kMisaligned: return "misaligned";
    case DockStatus::kNoEstimate: return "no_estimate";
    case DockStatus::kNotFinite: return "not_finite";
  }
  return "unknown";
}

LineCommand follow_line(const Pose2& pose, const Pose2& end, bool forwards, const interfaces::TricycleGeometry& geometry,
                        const LineFollowerConfig& config) {
  LineCommand c;
  if (!finite(pose) || !finite(end)) {
    c.status = LineStatus::kNotFinite;
    return c;
  }
  const Pose2 error = relative_pose(end, pose);  // the truck in the end pose's frame
  const double direction = forwards ? 1.0 : -1.0;
  c.lateral_m = error.y_m;
  c.heading_rad = wrap_angle(error.theta_rad);
  c.remaining_m = -direction * error.x_m;
  if (c.remaining_m <= config.stop_tolerance_m) {
    c.status = LineStatus::kArrived;
    c.drive = {0.0, 0.0};
    return c;
  }
  // In the distance driven s: e' = direction tan(heading error), and the curvature k = tan(phi)/L
  // gives e'' = k / cos^3(heading error) either way; so k = cos^3 (-w^2 e - 2 w e').
  const double w = 1.0 / config.settle_length_m;
  const double slope = direction * std::tan(c.heading_rad);
  const double cos_heading = std::cos(c.heading_rad);
  const double curvature = cos_heading * cos_heading * cos_heading * (-w * w * c.lateral_m - 2.0 * w * slope);
  const double steering = std::clamp(std::atan(geometry.wheelbase_m * curvature), -config.max_steering_rad, config.max_steering_rad);
  // The speed of the reference point, brought down to the stop at the end.
  const double speed = std::min(config.speed_m_s, std::sqrt(2.0 * config.deceleration_m_s2 * c.remaining_m));
  c.drive = {direction * speed, steering};
  return c;
}

Pose2 docked_pose(const Pose2& pallet, const DockingGeometry& geometry, const DockingConfig& config) {
  // The truck faces away from the pallet it backs into; the pallet's centre then lies at base x
  // backrest - gap - depth / 2.
  const double centre_x = geometry.backrest_x_m - config.backrest_gap_m - 0.5 * geometry.pallet_depth_m;
  const double heading = pallet.theta_rad + std::numbers::pi;
  return {pallet.x_m - centre_x * std::cos(heading), pallet.y_m - centre_x * std::sin(heading), heading};
}

double fork_tips_past_pallet_m(const DockingGeometry& geometry, const DockingConfig& config) {
  return geometry.fork_length_m - geometry.pallet_depth_m - config.backrest_gap_m;
}

Pose2 approach_pose(const Pose2& pallet, const DockingGeometry& geometry, const DockingConfig& config) {
  const Pose2 docked = docked_pose(pallet, geometry, config);
  const double back_off = entry_remaining_m(geometry, config) + config.approach_gap_m;
  return compose(docked, {back_off, 0.0, 0.0});
}

PalletDocking::PalletDocking(const interfaces::TricycleGeometry& truck, const DockingGeometry& geometry, const DockingConfig& config)
    : truck_(truck), geometry_(geometry), config_(config) {
  const LineFollowerConfig& line = config.line;
  if (!(line.speed_m_s > 0.0 && line.settle_length_m > 0.0 && line.deceleration_m_s2 > 0.0 && line.stop_tolerance_m > 0.0 &&
        line.max_steering_rad > 0.0)) {
    throw std::invalid_argument("PalletDocking: the line follower's speed, settle length, deceleration, stop tolerance and steering must be > 0");
  }
  if (!(geometry.fork_length_m > 0.0 && geometry.pallet_depth_m > 0.0 && geometry.pocket_clearance_m > 0.0)) {
    throw std::invalid_argument("PalletDocking: fork length, pallet depth and pocket clearance must be > 0");
  }
  if (!(config.estimate_gain > 0.0 && config.estimate_gain <= 1.0)) throw std::invalid_argument("PalletDocking: estimate_gain must be in (0, 1]");
  if (!(config.max_jump_m > 0.0 && config.max_jump_rad > 0.0)) throw std::invalid_argument("PalletDocking: the jump limits must be > 0");
}

bool PalletDocking::observe(const Pose2& pallet) {
  if (!finite(pallet)) {
    ++rejected_;
    return false;
  }
  if (!pallet_) {
    pallet_ = pallet;
    ++accepted_;
    return true;
  }
  const double jump_m = std::hypot(pallet.x_m - pallet_->x_m, pallet.y_m - pallet_->y_m);
  const double jump_rad = wrap_angle(pallet.theta_rad - pallet_->theta_rad);
  if (jump_m > config_.max_jump_m || std::abs(jump_rad) > config_.max_jump_rad) {
    ++rejected_;
    return false;
  }
  const double g = config_.estimate_gain;
  pallet_ = Pose2{pallet_->x_m + g * (pallet.x_m - pallet_->x_m), pallet_->y_m + g * (pallet.y_m - pallet_->y_m), pallet_->theta_rad + g * jump_rad};
  ++accepted_;
  return true;
}

void PalletDocking::reset() {
  pallet_.reset();
  accepted_ = rejected_ = 0;
}

DockCommand PalletDocking::command(const Pose2& pose) const {
  DockCommand c;
  if (!finite(pose)) {
    c.status = DockStatus::kNotFinite;
    return c;
  }
  if (!pallet_) return c;  // kNoEstimate, a stop
  const LineCommand line = follow_line(pose, docked_pose(*pallet_, geometry_, config_), false, truck_, config_.line);
  c.drive = line.drive;
  c.lateral_m = line.lateral_m;
  c.heading_rad = line.heading_rad;
  c.remaining_m = line.remaining_m;
  const double tip_x = geometry_.backrest_x_m - geometry_.fork_length_m;
  c.tip_offset_m = line.lateral_m + tip_x * std::sin(line.heading_rad);
  if (line.status == LineStatus::kArrived) {
    c.status = DockStatus::kDocked;
    return c;
  }
  // Just before the tips reach the face (within a tick or two of travel) they must be inside the
  // pockets' clearance; once in, the pockets guide them.
  const double entry = entry_remaining_m(geometry_, config_);
  const bool at_entry = c.remaining_m > entry && c.remaining_m < entry + 0.05;
  if (at_entry && std::abs(c.tip_offset_m) > geometry_.pocket_clearance_m - config_.entry_margin_m) {
    c.status = DockStatus::kMisaligned;
    c.drive = {0.0, line.drive.steering_rad};
    return c;
  }
  c.status = DockStatus::kInserting;
  return c;
}

}  // namespace apple::nav
