#include "apple/skills/drive_to.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <utility>

#include "apple/nav/timed_path.hpp"

namespace apple::skills {

bool GoalRegion::contains(const Pose2& goal, const Pose2& pose) const {
  const Pose2 error = relative_pose(goal, pose);
  return std::abs(error.y_m) <= lateral_m && std::abs(wrap_angle(error.theta_rad)) <= heading_rad && error.x_m >= -behind_m;
}

DriveToSkill::DriveToSkill(DrivePlanner& planner, runtime::JobRunner& jobs, const interfaces::TricycleGeometry& geometry,
                           const interfaces::TricycleLimits& limits, const DriveToConfig& config)
    : planner_(planner), jobs_(jobs), config_(config), limits_(limits), tracker_(geometry, limits, config.mpc), back_off_(geometry) {}

DriveToSkill::~DriveToSkill() { cancel_plan(); }

void DriveToSkill::cancel_plan() {
  if (!job_) return;
  jobs_.cancel_and_release(*job_);
  job_.reset();
}

void DriveToSkill::start(const Pose2& goal, const std::optional<GoalRegion>& region) {
  cancel_plan();
  goal_ = goal;
  region_ = region;
  result_ = {};
  succeeded_ = false;
  command_ = {};
  set_phase(Phase::kDeciding, fmt::format("to ({:.2f}, {:.2f}) m, {:.1f} deg", goal.x_m, goal.y_m, goal.theta_rad * 180.0 / std::numbers::pi));
}

void DriveToSkill::set_phase(Phase phase, std::string event) {
  phase_ = phase;
  event_ = std::move(event);
  out_.phase_changed = true;
}

void DriveToSkill::finish(bool succeeded, std::string reason) {
  cancel_plan();
  succeeded_ = succeeded;
  result_.reason = succeeded ? std::string() : reason;
  set_phase(Phase::kDone, std::move(reason));
}

void DriveToSkill::decide(const TruckSkillInput& input) {
  if (result_.end == nav::TrackStatus::kArrived) return finish(true, "arrived");
  if (region_ && region_->contains(goal_, input.T_map_base)) return finish(true, "inside the goal's region");
  if (result_.drives >= config_.drives) {
    return finish(false, fmt::format("{} drives ended short of the goal (the last {})", result_.drives, nav::to_string(result_.end)));
  }
  backed_off_this_plan_ = false;
  start_plan(input);
}

void DriveToSkill::start_plan(const TruckSkillInput& input) {
  plan_from_ = input.T_map_base;
  plan_steering_rad_ = input.truck.steering_rad;
  job_ = jobs_.start("plan_drive", [this](const runtime::CancelToken&) { planned_ = planner_.plan(plan_from_, goal_, plan_steering_rad_); });
  set_phase(Phase::kPlanning, fmt::format("planning drive {} of at most {}", result_.drives + 1, config_.drives));
}

void DriveToSkill::planned(const TruckSkillInput& input) {
  if (planned_.plan == nav::PlanStatus::kStartBlocked && !backed_off_this_plan_) {
    // Stopped inside the clearance: straight out of it, then plan again.
    for (const double direction : {1.0, -1.0}) {
      const Pose2 end = compose(input.T_map_base, {direction * config_.back_off_m, 0.0, 0.0});
      if (!planner_.free(end)) continue;
      backed_off_this_plan_ = true;
      result_.backed_off = true;
      back_off_.start(end, direction > 0.0, LineFrame::kMap, config_.back_off);
      return set_phase(Phase::kBackingOff, fmt::format("the start is inside the clearance: {} {:.1f} m", direction > 0.0 ? "ahead" : "back",
                                                       config_.back_off_m));
    }
  }
  result_.plan = planned_.plan;
  if (planned_.plan != nav::PlanStatus::kFound) {
    return finish(false, fmt::format("no path from ({:.2f}, {:.2f}) m: {}", plan_from_.x_m, plan_from_.y_m, nav::to_string(planned_.plan)));
  }
  result_.smooth = planned_.smooth;
  if (planned_.points.size() < 2) {
    // A plan from the goal's own lattice state has no motion: the truck stands beside the goal.
    result_.end = nav::TrackStatus::kEndMissed;
    ++result_.drives;
    return decide(input);
  }
  try {
    tracker_.set_path(planned_.points);
  } catch (const std::invalid_argument& e) {
    return finish(false, fmt::format("the planned path cannot be tracked: {}", e.what()));
  }
  give_up_s_ = input.now_s + tracker_.path().duration_s() + config_.drive_margin_s;
  best_progress_m_ = -1.0;
  progressed_at_s_ = input.now_s;
  set_phase(Phase::kTracking, fmt::format("tracking a {:.1f} m path ({})", planned_.length_m, nav::to_string(planned_.smooth)));
  track(input);
}

bool DriveToSkill::blocked_ahead(const TruckSkillInput& input) const {
  const double speed = input.truck.speed_m_s;
  const double braking_m = speed * speed / (2.0 * config_.braking_fraction * limits_.max_acceleration_m_s2);
  return nav::distance_to_blocked(tracker_.path(), command_.progress_m, config_.lookahead_m, planner_.grid(), planner_.footprint()) <=
         braking_m + config_.stop_margin_m;
}

void DriveToSkill::track(const TruckSkillInput& input) {
  nav::TrackStatus ended = nav::TrackStatus::kTracking;  // given up, when it stays so
  bool drive_over = phase_ == Phase::kTracking && (input.now_s >= give_up_s_ || input.now_s - progressed_at_s_ >= config_.stall_s);
  if (!drive_over) {
    command_ = tracker_.command(input.T_map_base, {input.truck.speed_m_s, input.truck.steering_rad}, config_.control_period_s);
    ended = command_.status;
    drive_over = ended != nav::TrackStatus::kTracking;
  }
  if (!drive_over && phase_ == Phase::kTracking && blocked_ahead(input)) {
    set_phase(Phase::kBraking, fmt::format("the path is blocked ahead: braking at {:.1f} m along", command_.progress_m));
  }
  if (!drive_over && phase_ == Phase::kBraking) {
    // Braking along the path: the speed to zero, the steering the path's own where the truck is
    // (the tracker's, which expects the profile's speed, would turn it off the path).
    out_.drive = {0.0, tracker_.path().at_time(tracker_.path().time_at(command_.progress_m)).steering_rad};
    if (std::abs(input.truck.speed_m_s) >= config_.mpc.stopped_m_s) return;
    if (++result_.replans > config_.replans) {
      return finish(false, fmt::format("the path was blocked {} times; the last at ({:.2f}, {:.2f}) m", result_.replans, input.T_map_base.x_m,
                                       input.T_map_base.y_m));
    }
    backed_off_this_plan_ = false;
    return start_plan(input);
  }
  if (!drive_over) {
    out_.drive = command_.drive;
    // Standing to steer counts as progress: the tracker turns the wheel before a segment.
    if (command_.progress_m > best_progress_m_ + 0.01 || command_.steering_in_place) {
      best_progress_m_ = std::max(best_progress_m_, command_.progress_m);
      progressed_at_s_ = input.now_s;
    }
    return;
  }
  result_.end = ended;
  ++result_.drives;
  stop_until_s_ = input.now_s + config_.stop_s;
  set_phase(Phase::kStopping, fmt::format("drive {} ended {}", result_.drives, ended == nav::TrackStatus::kTracking ? "given up" : nav::to_string(ended)));
}

const TruckSkillOutput& DriveToSkill::tick(const TruckSkillInput& input) {
  out_.phase_changed = false;
  out_.drive = stop_command(input.truck);
  out_.status = SkillStatus::kRunning;
  switch (phase_) {
    case Phase::kIdle: out_.status = SkillStatus::kFailed; return out_;
    case Phase::kDeciding: decide(input); break;
    case Phase::kPlanning: {
      const runtime::JobState state = jobs_.poll(*job_);
      if (state == runtime::JobState::kDone || state == runtime::JobState::kCancelled) {
        jobs_.release(*job_);
        job_.reset();
        planned(input);
      }
      break;
    }
    case Phase::kBackingOff: {
      const TruckSkillOutput& line = back_off_.tick(input);
      out_.drive = line.drive;
      if (line.status == SkillStatus::kRunning) break;
      if (back_off_.arrived()) {
        start_plan(input);
      } else {
        finish(false, fmt::format("the start is inside the clearance, and backing off failed: {}", back_off_.event()));
      }
      break;
    }
    case Phase::kTracking:
    case Phase::kBraking: track(input); break;
    case Phase::kStopping:
      if (input.now_s + 1e-9 >= stop_until_s_) decide(input);
      break;
    case Phase::kDone: break;
  }
  if (phase_ == Phase::kDone) out_.status = succeeded_ ? SkillStatus::kSucceeded : SkillStatus::kFailed;
  return out_;
}

const char* DriveToSkill::phase_name() const {
  switch (phase_) {
    case Phase::kIdle: return "idle";
    case Phase::kDeciding: return "deciding";
    case Phase::kPlanning: return "planning";
    case Phase::kBackingOff: return "backing_off";
    case Phase::kTracking: return "tracking";
    case Phase::kBraking: return "braking";
    case Phase::kStopping: return "stopping";
    case Phase::kDone: return "done";
  }
  return "unknown";
}

}  // namespace apple::skills
