#pragma once
// A path with a speed profile and times (docs/nav.md, "Tracking"): what the tracker follows. The
// speed at every point is the highest the truck's limits allow there and on the way to the next
// stop: the cruise speed of its direction, the centripetal limit v^2 |tan(phi)| / L, the steering
// rate limit (the steering angle changes by |d phi / ds| per metre, so at speed v at |d phi / ds|
// v per second), and the acceleration and braking limits towards the points before and after;
// zero at every cusp and at the end. The times follow from it. At a segment's first point (the
// start, a cusp) the steering may jump: the truck steers there standing, before it moves.

#include <span>
#include <vector>

#include "apple/core/pose2.hpp"
#include "apple/interfaces/truck_driver.hpp"
#include "apple/nav/collision_grid.hpp"
#include "apple/nav/footprint.hpp"
#include "apple/nav/lattice_planner.hpp"

namespace apple::nav {

struct SpeedProfileConfig {
  double cruise_speed_m_s = 1.0;          // forwards on straight stretches
  double reverse_speed_m_s = 0.3;         // backwards
  double acceleration_fraction = 0.5;     // of the truck's acceleration limit, for speeding up and braking
  double steering_rate_fraction = 0.7;    // of the truck's steering rate limit, leaving the tracker room to correct
  double centripetal_fraction = 0.8;      // of the truck's centripetal limit
  double yaw_acceleration_fraction = 0.3; // of the truck's yaw acceleration limit (max_yaw_acceleration_rad_s2), for the
                                          // turn rate's change as the steering changes along the path; speeding up
                                          // and braking take acceleration_fraction of it
  double start_speed_m_s = 0.0;           // |speed| at the first point (0: from standstill)
};

/// Throws std::invalid_argument, naming the field, for speeds not > 0 or fractions not in (0, 1].
void validate(const SpeedProfileConfig& config);

/// One point of the reference: a path point with its signed speed (negative backwards), arc length
/// from the path's start (growing in either direction of travel) and time.
struct TimedPoint {
  PathPoint point;
  double s_m = 0.0;
  double speed_m_s = 0.0;
  double t_s = 0.0;
};

/// The reference at a time between two points: the pose, steering and speed interpolated, with
/// the rates the profile asks for there.
struct ReferenceState {
  Pose2 pose;
  double steering_rad = 0.0;
  double speed_m_s = 0.0;
  double acceleration_m_s2 = 0.0;    // d speed / dt
  double steering_rate_rad_s = 0.0;  // d steering / dt
  bool reverse = false;
};

class TimedPath;

/// How far along `path` from arc length `from_m`, within `lookahead_m`, the first pose is whose
/// `footprint` overlaps a blocked cell of `grid` (the path's points tested one by one, at most
/// 5 cm apart as the smoother writes them); infinity when none is. What a driver checks every
/// tick after the grid changed: a person or a pallet on the path ahead.
[[nodiscard]] double distance_to_blocked(const TimedPath& path, double from_m, double lookahead_m, const CollisionGrid& grid,
                                         const Footprint& footprint);

class TimedPath {
 public:
  TimedPath() = default;
  /// Throws std::invalid_argument for fewer than two points, a non-finite value or an invalid
  /// configuration (speeds not > 0, fractions not in (0, 1]).
  TimedPath(std::span<const PathPoint> path, const interfaces::TricycleGeometry& geometry, const interfaces::TricycleLimits& limits,
            const SpeedProfileConfig& config = {});

  [[nodiscard]] const std::vector<TimedPoint>& points() const { return points_; }
  [[nodiscard]] double duration_s() const { return points_.empty() ? 0.0 : points_.back().t_s; }
  [[nodiscard]] double length_m() const { return points_.empty() ? 0.0 : points_.back().s_m; }
  /// The reference at time t_s, clamped to [0, duration].
  [[nodiscard]] ReferenceState at_time(double t_s) const;
  /// The time at arc length s_m (clamped).
  [[nodiscard]] double time_at(double s_m) const;

  /// Point ranges of one direction of travel: [first, last], the cusp point ending one and
  /// starting the next.
  struct Segment {
    int first = 0;
    int last = 0;
    bool reverse = false;
  };
  [[nodiscard]] const std::vector<Segment>& segments() const { return segments_; }

  /// Where `pose` is against the path: the nearest point of the path between the arc lengths
  /// near_s_m - window_m and near_s_m + window_m, and within `segment` when given (a path that
  /// passes itself, as at a cusp, is measured at the right pass): its arc length, the pose's
  /// distance from it (left of the path's heading positive) and the heading difference (pose minus
  /// path, wrapped). The path's start when nothing is within the window.
  struct Offset {
    double s_m = 0.0;
    double lateral_m = 0.0;
    double heading_rad = 0.0;
  };
  [[nodiscard]] Offset offset_of(const Pose2& pose, double near_s_m, double window_m, const Segment* segment = nullptr) const;

 private:
  std::vector<TimedPoint> points_;
  std::vector<Segment> segments_;
};

}  // namespace apple::nav
