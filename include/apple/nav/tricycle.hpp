#pragma once
// The CitiTruck's kinematics: a tricycle whose one wheel is steered and driven, ahead of a fixed
// axle (the fork wheels). Frames: the truck's reference point is the middle of the fixed axle, x
// towards the steer wheel (the forks point backwards), y to the left; poses are of that point in
// a planar world frame, heading measured from the world's x axis. No slip: the model of the wheel
// odometry, of the lattice's motion primitives and of the tracking MPC (docs/nav.md).

#include <cstdint>

#include "apple/core/pose2.hpp"
#include "apple/interfaces/truck_driver.hpp"

namespace apple::nav {

// The vehicle's vocabulary is the driver interface's (interfaces/truck_driver.hpp).
using interfaces::DriveCommand;
using interfaces::TricycleGeometry;
using interfaces::TricycleLimits;

/// The command nearest to `wanted` that the truck, driving `current` (within the limits), can
/// reach within `dt_s` without leaving them: the steering angle moves towards its goal at most at
/// the steering rate, and not so far that braking at the acceleration limit could no longer keep
/// the centripetal acceleration within its limit; the speed then moves towards its goal, capped by
/// the speed and centripetal limits, at most at the acceleration limit. Last, the turn rate
/// v tan(phi) / L changes at most by max_yaw_acceleration_rad_s2(limits, geometry) dt_s: where it
/// would change faster, both changes are cut by the same share (a truck at a sharp steering angle
/// speeds up, brakes and steers more slowly). Throws std::invalid_argument, naming the values,
/// for a non-finite speed or angle or a dt_s not > 0.
/// The truck's limit on its yaw acceleration (rad/s^2): the tangential acceleration limit
/// (FACTS.md) as the drive wheel's sideways acceleration, which a turn's change in rate asks of
/// the wheel's traction: max_acceleration / wheelbase, 0.84 rad/s^2 for the CitiTruck. Faster
/// changes (steering at 1 rad/s at a sharp angle, or braking there) need more traction than
/// the wheel has: the simulated truck slid off its path.
[[nodiscard]] double max_yaw_acceleration_rad_s2(const TricycleLimits& limits, const TricycleGeometry& geometry);

[[nodiscard]] DriveCommand limit_command(const DriveCommand& current, const DriveCommand& wanted, double dt_s,
                                         const TricycleGeometry& geometry, const TricycleLimits& limits);

/// How far the reference point moves and turns when the steer wheel rolls `wheel_distance_m`
/// (negative: backwards) at a constant steering angle `steering_rad` (positive: to the left):
/// the reference point travels s = d cos(phi) and turns by d sin(phi) / wheelbase.
struct ArcStep {
  double distance_m = 0.0;  // signed path length of the reference point
  double turn_rad = 0.0;    // heading change
};
[[nodiscard]] ArcStep arc_step(double wheel_distance_m, double steering_rad, const TricycleGeometry& geometry);

/// The pose after `step` from `start`, exactly: a circular arc (a straight line when the turn is
/// zero, a turn on the spot when the distance is, at a steering angle of +-pi/2).
[[nodiscard]] Pose2 advance(const Pose2& start, const ArcStep& step);

enum class [[nodiscard]] OdometryStatus : std::uint8_t {
  kOk,
  kNotFinite,  ///< a reading was NaN or infinite: ignored, the pose and the last good readings kept
};

/// Dead reckoning from the two encoders a real truck reports: the drive wheel's accumulated
/// rotation and the steering angle. Each update integrates one arc at the mean of the previous
/// and the current steering angle, so a constant angle is integrated exactly and a changing one to
/// second order in the step. Plain value; copy it to branch a prediction.
class WheelOdometry {
 public:
  /// Starts at `pose` with the encoders reading `wheel_angle_rad` and `steering_rad`.
  WheelOdometry(const TricycleGeometry& geometry, const Pose2& pose, double wheel_angle_rad, double steering_rad);

  /// Advances by the encoder readings (the wheel angle accumulated, never wrapped) to pose().
  OdometryStatus update(double wheel_angle_rad, double steering_rad);

  [[nodiscard]] const Pose2& pose() const { return pose_; }
  /// Path length of the reference point so far, m (forwards and backwards both count).
  [[nodiscard]] double travelled_m() const { return travelled_m_; }

 private:
  TricycleGeometry geometry_;
  Pose2 pose_;
  double wheel_angle_rad_;
  double steering_rad_;
  double travelled_m_ = 0.0;
};

}  // namespace apple::nav
