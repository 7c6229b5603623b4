#pragma once
// DriveToSkill: the truck driven to a goal pose through the hall: planned (lattice, smoother, as a
// job while the truck stands), tracked by the MPC on the localization's pose, and planned again
// from where it stopped when a drive ends short of the goal (stalled beside its reference after a
// sharp turn, off its path, beside a lattice path's end), at most `drives` times. A truck that
// stopped inside the planner's clearance cannot be planned from (kStartBlocked): it drives straight
// ahead or back by back_off_m, whichever end is free (ahead first), and plans again. Every tick the
// path is checked lookahead_m ahead in the planner's grid (where perception puts what it sees: a
// pallet, a blocked aisle): when the first blocked pose comes within the braking distance and
// stop_margin_m, the truck brakes along the path, and plans again from where it stopped.
//
// Ends kSucceeded when a drive arrived (nav::TrackStatus::kArrived) or the truck stands inside the
// goal's region (when one is given: close enough for what comes next, e.g. a docking line); kFailed
// with a reason (result() says which part) when no path was found or the drives ran out.

#include <cstdint>
#include <limits>
#include <optional>
#include <string>

#include "apple/core/pose2.hpp"
#include "apple/interfaces/truck_driver.hpp"
#include "apple/nav/mpc_tracker.hpp"
#include "apple/runtime/jobs.hpp"
#include "apple/skills/drive_planner.hpp"
#include "apple/skills/line_drive.hpp"
#include "apple/skills/truck_skill.hpp"

namespace apple::skills {

struct DriveToConfig {
  nav::MpcConfig mpc{};
  double control_period_s = 0.02;  // the loop's, the MPC's prediction step
  double drive_margin_s = 20.0;    // a drive is given up this long after its profile's duration,
  double stall_s = 4.0;            // or when it has not got 1 cm farther along its path in this long
  double stop_s = 0.3;             // standing still after each drive
  int drives = 3;                  // planned drives, each from where the last stopped short
  double back_off_m = 0.5;
  LineDriveConfig back_off{.line = {.speed_m_s = 0.1}};
  double lookahead_m = 8.0;        // the path is checked for blocked cells this far ahead,
  double stop_margin_m = 0.5;      // and the truck brakes when the first is within its braking distance and this
  double braking_fraction = 0.5;   // of the acceleration limit, braking for what blocks the path
  int replans = 5;                 // plans for a blocked path, at most, per goal
};

/// Where the truck may stand and count as arrived without a drive arriving, in the goal's frame:
/// within lateral_m of the goal's line, heading_rad of its heading, and at most behind_m behind it
/// (along its -x), any distance ahead. Docking's capture region: the truck reverses into the
/// pallet, so behind the approach pose is towards the pallet.
struct GoalRegion {
  double lateral_m = 0.0;
  double heading_rad = 0.0;
  double behind_m = 0.0;
  [[nodiscard]] bool contains(const Pose2& goal, const Pose2& pose) const;
};

/// How the last drive_to ended.
struct DriveToResult {
  nav::PlanStatus plan = nav::PlanStatus::kFound;      // of the last plan; not kFound: no path from where it stood
  nav::TrackStatus end = nav::TrackStatus::kNoPath;    // of the last drive (kNoPath: none driven)
  nav::SmoothStatus smooth = nav::SmoothStatus::kNoPath;  // of the last drive's path
  int drives = 0;
  int replans = 0;                                     // for a blocked path
  bool backed_off = false;
  std::string reason;                                  // when it failed
};

class DriveToSkill final : public TruckSkill {
 public:
  /// `planner` and `jobs` must outlive the skill.
  DriveToSkill(DrivePlanner& planner, runtime::JobRunner& jobs, const interfaces::TricycleGeometry& geometry,
               const interfaces::TricycleLimits& limits, const DriveToConfig& config = {});
  ~DriveToSkill() override;
  DriveToSkill(const DriveToSkill&) = delete;
  DriveToSkill& operator=(const DriveToSkill&) = delete;

  /// A new goal (map frame); the skill runs from its next tick. A plan still running is cancelled.
  void start(const Pose2& goal, const std::optional<GoalRegion>& region = std::nullopt);
  [[nodiscard]] const DriveToResult& result() const { return result_; }
  /// The path of the drive under way or the last one.
  [[nodiscard]] const PlannedDrive& planned() const { return planned_; }
  /// The tracker's last command (its errors, progress and solve time), and the tracker itself
  /// (its path and profile, its last QP).
  [[nodiscard]] const nav::TrackCommand& last_command() const { return command_; }
  [[nodiscard]] const nav::MpcTracker& tracker() const { return tracker_; }
  /// Whether a path is being tracked now (driving along it, or braking on it for a blockage).
  [[nodiscard]] bool tracking() const { return phase_ == Phase::kTracking || phase_ == Phase::kBraking; }

  [[nodiscard]] const char* name() const override { return "drive_to"; }
  [[nodiscard]] const TruckSkillOutput& tick(const TruckSkillInput& input) override;
  [[nodiscard]] const char* phase_name() const override;
  [[nodiscard]] const std::string& event() const override { return event_; }

 private:
  enum class Phase : std::uint8_t { kIdle, kDeciding, kPlanning, kBackingOff, kTracking, kBraking, kStopping, kDone };
  void set_phase(Phase phase, std::string event);
  void finish(bool succeeded, std::string reason);
  void cancel_plan();
  void decide(const TruckSkillInput& input);
  void start_plan(const TruckSkillInput& input);
  void planned(const TruckSkillInput& input);
  void track(const TruckSkillInput& input);
  // Whether the path ahead is blocked within the braking distance at the truck's speed.
  [[nodiscard]] bool blocked_ahead(const TruckSkillInput& input) const;

  DrivePlanner& planner_;
  runtime::JobRunner& jobs_;
  DriveToConfig config_;
  interfaces::TricycleLimits limits_;
  nav::MpcTracker tracker_;
  LineDriveSkill back_off_;
  Pose2 goal_{};
  std::optional<GoalRegion> region_;
  Phase phase_ = Phase::kIdle;
  bool succeeded_ = false;
  DriveToResult result_;
  // The plan job's input and output.
  std::optional<runtime::JobId> job_;
  Pose2 plan_from_{};
  double plan_steering_rad_ = 0.0;
  PlannedDrive planned_;
  bool backed_off_this_plan_ = false;
  // The drive under way.
  double give_up_s_ = 0.0;
  double best_progress_m_ = 0.0;
  double progressed_at_s_ = 0.0;
  double stop_until_s_ = 0.0;
  nav::TrackCommand command_;
  TruckSkillOutput out_;
  std::string event_;
};

}  // namespace apple::skills
