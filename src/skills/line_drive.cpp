#include "apple/skills/line_drive.hpp"

#include <fmt/core.h>

#include <cmath>
#include <utility>

namespace apple::skills {

LineDriveSkill::LineDriveSkill(const interfaces::TricycleGeometry& geometry) : geometry_(geometry) {}

void LineDriveSkill::start(const Pose2& end, bool forwards, LineFrame frame, const LineDriveConfig& config) {
  end_ = end;
  forwards_ = forwards;
  frame_ = frame;
  config_ = config;
  arrived_ = false;
  started_ = false;
  command_ = {};
  set_phase(Phase::kFollowing, fmt::format("along the line to ({:.2f}, {:.2f}) m, {}, on the {}", end.x_m, end.y_m,
                                           forwards ? "forwards" : "backwards", frame == LineFrame::kMap ? "map pose" : "odometry"));
}

void LineDriveSkill::set_phase(Phase phase, std::string event) {
  phase_ = phase;
  event_ = std::move(event);
  out_.phase_changed = true;
}

const TruckSkillOutput& LineDriveSkill::tick(const TruckSkillInput& input) {
  out_.phase_changed = false;
  out_.drive = stop_command(input.truck);
  if (phase_ == Phase::kIdle) {
    out_.status = SkillStatus::kFailed;
    return out_;
  }
  out_.status = SkillStatus::kRunning;
  if (phase_ == Phase::kFollowing) {
    if (!started_) {
      started_ = true;
      deadline_s_ = input.now_s + config_.timeout_s;
    }
    const Pose2& pose = frame_ == LineFrame::kMap ? input.T_map_base : input.odometry;
    command_ = nav::follow_line(pose, end_, forwards_, geometry_, config_.line);
    if (command_.status == nav::LineStatus::kFollowing && input.now_s < deadline_s_) {
      out_.drive = command_.drive;
      return out_;
    }
    arrived_ = command_.status == nav::LineStatus::kArrived;
    stop_until_s_ = input.now_s + config_.stop_s;
    set_phase(Phase::kStopping, arrived_ ? "at the line's end"
              : command_.status == nav::LineStatus::kNotFinite
                  ? "the pose or the line is not finite"
                  : fmt::format("gave up after {:.0f} s, {:.2f} m short of the line's end", config_.timeout_s, command_.remaining_m));
  }
  if (phase_ == Phase::kStopping && input.now_s + 1e-9 >= stop_until_s_) phase_ = Phase::kDone;
  if (phase_ == Phase::kDone) out_.status = arrived_ ? SkillStatus::kSucceeded : SkillStatus::kFailed;
  return out_;
}

const char* LineDriveSkill::phase_name() const {
  switch (phase_) {
    case Phase::kIdle: return "idle";
    case Phase::kFollowing: return "following";
    case Phase::kStopping: return "stopping";
    case Phase::kDone: return "done";
  }
  return "unknown";
}

}  // namespace apple::skills
