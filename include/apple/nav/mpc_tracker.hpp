#pragma once
// Model-predictive path tracking for the tricycle (docs/nav.md, "Tracking"): every control tick,
// the truck's errors against a timed reference path (timed_path.hpp) are predicted over a horizon
// by the tricycle's motion linearised along the reference, and the accelerations and steering
// rates over the horizon are chosen by the hierarchical QP (hqp::solve): first the hard limits
// (steering angle, speed, acceleration, steering rate), then the weighted errors and the
// deviation of the inputs from the reference's, warm-started from the last tick's active set.
// The command is the speed and steering angle the solution reaches one tick ahead. At the start
// and at every cusp the truck first steers standing to the next segment's steering angle.

#include <cstdint>
#include <memory>
#include <span>

#include "apple/core/pose2.hpp"
#include "apple/hqp/stack.hpp"
#include "apple/interfaces/truck_driver.hpp"
#include "apple/nav/lattice_planner.hpp"
#include "apple/nav/timed_path.hpp"

namespace apple::nav {

struct MpcConfig {
  int steps = 25;         // the horizon (the authors' 25 steps)
  double step_s = 0.06;   // 1.5 s of horizon
  // Each error is divided by what is tolerable, so that a tolerable error of each costs 1.
  double lateral_scale_m = 0.01;
  double heading_scale_rad = 0.01;
  double along_scale_m = 0.1;
  double speed_scale_m_s = 0.1;
  double acceleration_scale_m_s2 = 1.0;   // the inputs' deviation from the reference's
  double steering_rate_scale_rad_s = 0.5;
  double max_steering_rad = 1.4;    // hard, in the prediction (the truck's 1.45 less a margin)
  // Hard, in the prediction: no faster than the profile by more than this, and never against the
  // segment's direction (else the tracker turns by speeding up where its steering lags: a reverse
  // start at 0.6 m/s instead of 0.3 left its path by 0.2 m). Never tighter than braking allows.
  double speed_margin_m_s = 0.1;
  double off_path_m = 0.5;          // beyond this lateral error the tracker stops the truck
  double goal_tolerance_m = 0.03;   // arrived within this of the end, stopped
  double cusp_tolerance_m = 0.05;   // a cusp is passed within this, stopped
  double stopped_m_s = 0.03;
  // At a segment's start (the path's, a cusp's) the truck steers standing until its steering
  // angle is this near the segment's first.
  double steer_in_place_tolerance_rad = 0.03;
  SpeedProfileConfig profile{};
  bool warm_start = true;
};

enum class [[nodiscard]] TrackStatus : std::uint8_t {
  kTracking,
  kArrived,       ///< at the path's end and stopped: the command is a stop
  kOffPath,       ///< farther from the path than off_path_m: the command is a stop (replan)
  kEndMissed,     ///< stopped at the path's end, but farther than goal_tolerance_m from it (a path
                  ///< that did not start where the truck stood): the command is a stop (replan)
  kNoPath,        ///< no path set: the command is a stop
  kNotFinite,     ///< a NaN or infinite pose or measurement: the command is a stop
  kSolverFailed,  ///< the QP did not solve (iterations): the command is a stop
};

[[nodiscard]] const char* to_string(TrackStatus status);

struct TrackCommand {
  TrackStatus status = TrackStatus::kNoPath;
  interfaces::DriveCommand drive;   // what to command now
  double lateral_error_m = 0.0;     // of the pose from the reference, left positive
  double heading_error_rad = 0.0;
  double along_error_m = 0.0;       // ahead of the reference point, along the travel
  double progress_m = 0.0;          // arc length of the reference point
  int segment = 0;                  // the direction segment it is on (TimedPath::segments)
  double solve_seconds = 0.0;       // of hqp::solve alone
  int solver_iterations = 0;
  bool steering_in_place = false;   // standing at a segment's start, steering to its first angle
};

class MpcTracker {
 public:
  /// Throws std::invalid_argument for a horizon of fewer than 2 steps or more than 100, a step not
  /// > 0, a scale not > 0, or an invalid profile configuration.
  MpcTracker(const interfaces::TricycleGeometry& geometry, const interfaces::TricycleLimits& limits, const MpcConfig& config = {});
  ~MpcTracker();
  MpcTracker(MpcTracker&&) noexcept;
  MpcTracker& operator=(MpcTracker&&) noexcept;

  /// Replaces the path (map frame) and its profile; progress starts at its first point. Throws as
  /// TimedPath does.
  void set_path(std::span<const PathPoint> path);
  [[nodiscard]] const TimedPath& path() const;

  /// The command for the truck at `pose` (map frame), driving `measured` (its encoders' speed and
  /// steering angle), to be applied for the next `period_s`.
  [[nodiscard]] TrackCommand command(const Pose2& pose, const interfaces::DriveCommand& measured, double period_s);

  /// The QP of the last command that solved one, for tools: benchmarks replay it cold, and
  /// `apple hqp solve` can replay it from a file (hqp/stack_io.hpp).
  [[nodiscard]] const hqp::Stack& stack() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace apple::nav
