#include "apple/nav/timed_path.hpp"

#include <fmt/core.h>

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "apple/nav/tricycle.hpp"

namespace apple::nav {
namespace {

// Below this the profile's time steps would grow without bound (a point the limits allow no speed
// at, which a drivable path does not have): the time is counted at this creep speed instead.
constexpr double kCreepSpeed_m_s = 0.01;

}  // namespace

void validate(const SpeedProfileConfig& c) {
  auto require = [](bool ok, const char* field, double value, const char* wanted) {
    if (!ok) throw std::invalid_argument(fmt::format("SpeedProfileConfig.{} = {}: must be {}", field, value, wanted));
  };
  require(std::isfinite(c.cruise_speed_m_s) && c.cruise_speed_m_s > 0.0, "cruise_speed_m_s", c.cruise_speed_m_s, "> 0");
  require(std::isfinite(c.reverse_speed_m_s) && c.reverse_speed_m_s > 0.0, "reverse_speed_m_s", c.reverse_speed_m_s, "> 0");
  for (const auto& [name, value] : {std::pair{"acceleration_fraction", c.acceleration_fraction},
                                    {"steering_rate_fraction", c.steering_rate_fraction},
                                    {"centripetal_fraction", c.centripetal_fraction},
                                    {"yaw_acceleration_fraction", c.yaw_acceleration_fraction}}) {
    require(value > 0.0 && value <= 1.0, name, value, "in (0, 1]");
  }
  require(std::isfinite(c.start_speed_m_s) && c.start_speed_m_s >= 0.0, "start_speed_m_s", c.start_speed_m_s, ">= 0");
}

TimedPath::TimedPath(std::span<const PathPoint> path, const interfaces::TricycleGeometry& geometry, const interfaces::TricycleLimits& limits,
                     const SpeedProfileConfig& config) {
  validate(config);
  if (path.size() < 2) throw std::invalid_argument(fmt::format("TimedPath: {} path points, need at least 2", path.size()));
  for (std::size_t i = 0; i < path.size(); ++i) {
    const PathPoint& p = path[i];
    if (!std::isfinite(p.pose.x_m) || !std::isfinite(p.pose.y_m) || !std::isfinite(p.pose.theta_rad) || !std::isfinite(p.steering_rad)) {
      throw std::invalid_argument(fmt::format("TimedPath: path point {} is not finite", i));
    }
  }
  const int n = static_cast<int>(path.size());
  points_.resize(path.size());
  for (int i = 0; i < n; ++i) {
    points_[static_cast<std::size_t>(i)].point = path[static_cast<std::size_t>(i)];
    if (i > 0) {
      const Pose2& a = path[static_cast<std::size_t>(i - 1)].pose;
      const Pose2& b = path[static_cast<std::size_t>(i)].pose;
      points_[static_cast<std::size_t>(i)].s_m = points_[static_cast<std::size_t>(i - 1)].s_m + std::hypot(b.x_m - a.x_m, b.y_m - a.y_m);
    }
  }
  // Segments of one direction: a cusp is a point after which the direction changes.
  int first = 0;
  for (int i = 1; i < n; ++i) {
    if (i + 1 == n || path[static_cast<std::size_t>(i + 1)].reverse != path[static_cast<std::size_t>(i)].reverse) {
      segments_.push_back({.first = first, .last = i, .reverse = path[static_cast<std::size_t>(i)].reverse});
      first = i;
    }
  }
  // The limit at each point, then the acceleration passes.
  auto s = [&](int i) { return points_[static_cast<std::size_t>(i)].s_m; };
  auto phi = [&](int i) { return path[static_cast<std::size_t>(i)].steering_rad; };
  std::vector<double> v(path.size(), 0.0);
  const double yaw_limit = max_yaw_acceleration_rad_s2(limits, geometry);
  for (const Segment& seg : segments_) {
    const double cruise = seg.reverse ? std::min(config.reverse_speed_m_s, limits.max_reverse_speed_m_s)
                                      : std::min(config.cruise_speed_m_s, limits.max_forward_speed_m_s);
    for (int i = seg.first + 1; i < seg.last; ++i) {
      double limit = cruise;
      const double curvature = std::abs(std::tan(phi(i))) / geometry.wheelbase_m;
      if (curvature > 0.0) limit = std::min(limit, std::sqrt(config.centripetal_fraction * limits.max_centripetal_m_s2 / curvature));
      // The steering changes at the segment's first point (a cusp, or the start) while the truck
      // stands there (the tracker steers first): not a rate of the motion.
      const int lo = i - 1 == seg.first ? i : i - 1;
      const int hi = std::min(seg.last, i + 1);
      const double ds = s(hi) - s(lo);
      const double steering_per_m = ds > 0.0 ? std::abs(phi(hi) - phi(lo)) / ds : 0.0;
      if (steering_per_m > 0.0) limit = std::min(limit, config.steering_rate_fraction * limits.max_steering_rate_rad_s / steering_per_m);
      // The turn rate v tan(phi) / L changes by v^2 phi' sec^2(phi) / L as the steering turns:
      // within its share of the yaw acceleration limit (a sharp angle makes it steep), on the
      // steeper of the steps before and after the point.
      double steepest_per_m = 0.0;
      for (const auto& [a, b] : {std::pair{lo, i}, std::pair{i, hi}}) {
        if (s(b) > s(a)) steepest_per_m = std::max(steepest_per_m, std::abs(phi(b) - phi(a)) / (s(b) - s(a)));
      }
      if (steepest_per_m > 0.0) {
        const double sec2 = 1.0 + std::tan(phi(i)) * std::tan(phi(i));
        limit = std::min(limit, std::sqrt(config.yaw_acceleration_fraction * yaw_limit * geometry.wheelbase_m / (steepest_per_m * sec2)));
      }
      v[static_cast<std::size_t>(i)] = limit;
    }
  }
  v.front() = std::min(config.start_speed_m_s, path[1].reverse ? limits.max_reverse_speed_m_s : limits.max_forward_speed_m_s);
  // Speeding up and braking change the turn rate by a tan(phi) / L: at a sharp angle the
  // acceleration is capped so that this stays within the same share of the yaw limit.
  auto acceleration = [&](int i) {
    const double tan_sharpest = std::max(std::abs(std::tan(phi(i))), std::abs(std::tan(phi(i + 1))));
    return config.acceleration_fraction * std::min(limits.max_acceleration_m_s2, yaw_limit * geometry.wheelbase_m / std::max(tan_sharpest, 1e-12));
  };
  for (int i = 1; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    v[k] = std::min(v[k], std::sqrt(v[k - 1] * v[k - 1] + 2.0 * acceleration(i - 1) * (s(i) - s(i - 1))));
  }
  for (int i = n - 2; i >= 0; --i) {
    const auto k = static_cast<std::size_t>(i);
    v[k] = std::min(v[k], std::sqrt(v[k + 1] * v[k + 1] + 2.0 * acceleration(i) * (s(i + 1) - s(i))));
  }
  for (int i = 0; i < n; ++i) {
    TimedPoint& p = points_[static_cast<std::size_t>(i)];
    // The direction of the motion that leaves a point (arrives, for the last).
    const bool reverse = path[static_cast<std::size_t>(std::min(i + 1, n - 1))].reverse;
    p.speed_m_s = reverse ? -v[static_cast<std::size_t>(i)] : v[static_cast<std::size_t>(i)];
    if (i > 0) {
      const double mean = 0.5 * (v[static_cast<std::size_t>(i - 1)] + v[static_cast<std::size_t>(i)]);
      p.t_s = points_[static_cast<std::size_t>(i - 1)].t_s + (s(i) - s(i - 1)) / std::max(mean, kCreepSpeed_m_s);
    }
  }
}

namespace {

// The first of the two neighbouring points whose `member` (arc length or time, both growing
// along the path) brackets `value`, which lies within the path's range.
std::size_t interval_at(const std::vector<TimedPoint>& points, double value, double TimedPoint::*member) {
  const auto after = std::upper_bound(points.begin() + 1, points.end() - 1, value, [&](double v, const TimedPoint& p) { return v < p.*member; });
  return static_cast<std::size_t>(after - points.begin()) - 1;
}

}  // namespace

ReferenceState TimedPath::at_time(double t_s) const {
  const double t = std::clamp(t_s, 0.0, duration_s());
  const std::size_t i = interval_at(points_, t, &TimedPoint::t_s);
  const TimedPoint& a = points_[i];
  const TimedPoint& b = points_[i + 1];
  const double dt = b.t_s - a.t_s;
  const double u = dt > 0.0 ? std::clamp((t - a.t_s) / dt, 0.0, 1.0) : 1.0;
  ReferenceState r;
  const double turn = wrap_angle(b.point.pose.theta_rad - a.point.pose.theta_rad);
  r.pose = {a.point.pose.x_m + u * (b.point.pose.x_m - a.point.pose.x_m), a.point.pose.y_m + u * (b.point.pose.y_m - a.point.pose.y_m),
            a.point.pose.theta_rad + u * turn};
  // Leaving a segment's first point (the start, a cusp) the truck already has the steering of
  // the step it takes: it steered there standing.
  const bool leaves_segment_start = &a == &points_.front() || a.point.reverse != b.point.reverse;
  r.steering_rad = leaves_segment_start ? b.point.steering_rad : a.point.steering_rad + u * (b.point.steering_rad - a.point.steering_rad);
  r.speed_m_s = a.speed_m_s + u * (b.speed_m_s - a.speed_m_s);
  r.acceleration_m_s2 = dt > 0.0 ? (b.speed_m_s - a.speed_m_s) / dt : 0.0;
  r.steering_rate_rad_s = dt > 0.0 && !leaves_segment_start ? (b.point.steering_rad - a.point.steering_rad) / dt : 0.0;
  r.reverse = b.point.reverse;
  if (t >= duration_s()) {
    r.speed_m_s = 0.0;
    r.acceleration_m_s2 = 0.0;
    r.steering_rate_rad_s = 0.0;
  }
  return r;
}

TimedPath::Offset TimedPath::offset_of(const Pose2& pose, double near_s_m, double window_m, const Segment* segment) const {
  Offset best{.s_m = near_s_m};
  double best_distance = std::numeric_limits<double>::infinity();
  const Eigen::Vector2d p(pose.x_m, pose.y_m);
  const std::size_t first = segment ? static_cast<std::size_t>(segment->first) : 0;
  const std::size_t last = segment ? static_cast<std::size_t>(segment->last) : points_.size() - 1;
  for (std::size_t i = first; i < last; ++i) {
    const TimedPoint& a = points_[i];
    const TimedPoint& b = points_[i + 1];
    if (b.s_m < near_s_m - window_m || a.s_m > near_s_m + window_m) continue;
    const Eigen::Vector2d pa(a.point.pose.x_m, a.point.pose.y_m);
    const Eigen::Vector2d ab = Eigen::Vector2d(b.point.pose.x_m, b.point.pose.y_m) - pa;
    const double length2 = ab.squaredNorm();
    const double u = length2 > 0.0 ? std::clamp((p - pa).dot(ab) / length2, 0.0, 1.0) : 0.0;
    const Eigen::Vector2d q = pa + u * ab;
    const double distance = (p - q).norm();
    if (distance >= best_distance) continue;
    best_distance = distance;
    const double heading = a.point.pose.theta_rad + u * wrap_angle(b.point.pose.theta_rad - a.point.pose.theta_rad);
    best.s_m = a.s_m + u * (b.s_m - a.s_m);
    best.lateral_m = -std::sin(heading) * (p.x() - q.x()) + std::cos(heading) * (p.y() - q.y());
    best.heading_rad = wrap_angle(pose.theta_rad - heading);
  }
  return best;
}

double distance_to_blocked(const TimedPath& path, double from_m, double lookahead_m, const CollisionGrid& grid, const Footprint& footprint) {
  for (const TimedPoint& p : path.points()) {
    if (p.s_m < from_m) continue;
    if (p.s_m > from_m + lookahead_m) break;
    if (footprint_blocked(grid, footprint, p.point.pose)) return p.s_m - from_m;
  }
  return std::numeric_limits<double>::infinity();
}

double TimedPath::time_at(double s_m) const {
  const double s = std::clamp(s_m, 0.0, length_m());
  const std::size_t i = interval_at(points_, s, &TimedPoint::s_m);
  const TimedPoint& a = points_[i];
  const TimedPoint& b = points_[i + 1];
  const double ds = b.s_m - a.s_m;
  return ds > 0.0 ? a.t_s + (s - a.s_m) / ds * (b.t_s - a.t_s) : b.t_s;
}

}  // namespace apple::nav
