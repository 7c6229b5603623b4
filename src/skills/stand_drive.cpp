#include "apple/skills/stand_drive.hpp"

#include <fmt/core.h>

#include <cmath>
#include <utility>

namespace apple::skills {

StandDriveSkill::StandDriveSkill(DrivePlanner& planner, runtime::JobRunner& jobs, const interfaces::TricycleGeometry& geometry,
                                 const interfaces::TricycleLimits& limits, const StandDriveConfig& config)
    : config_(config), drive_(planner, jobs, geometry, limits, config.drive), line_(geometry) {}

void StandDriveSkill::start(const Pose2& stand, const std::optional<Pose2>& previous) {
  stand_ = stand;
  previous_ = previous;
  planned_ = !previous.has_value();
  arrived_ = false;
  reason_.clear();
  set_phase(Phase::kStarting, fmt::format("to the stand at ({:.2f}, {:.2f}) m", stand.x_m, stand.y_m));
}

void StandDriveSkill::set_phase(Phase phase, std::string event) {
  phase_ = phase;
  event_ = std::move(event);
  out_.phase_changed = true;
}

void StandDriveSkill::finish(std::string reason) {
  arrived_ = reason.empty();
  reason_ = reason;
  set_phase(Phase::kDone, arrived_ ? "at the stand" : std::move(reason));
}

void StandDriveSkill::onto_stand(bool forwards) {
  line_.start(stand_, forwards, LineFrame::kMap, config_.line);
  set_phase(Phase::kOntoStand, "along the stand's line");
}

const TruckSkillOutput& StandDriveSkill::tick(const TruckSkillInput& input) {
  out_.phase_changed = false;
  out_.drive = stop_command(input.truck);
  out_.status = SkillStatus::kRunning;
  const Pose2 entry = compose(stand_, {-config_.lead_m, 0.0, 0.0});
  if (phase_ == Phase::kIdle) {
    out_.status = SkillStatus::kFailed;
    return out_;
  }
  if (phase_ == Phase::kStarting) {
    if (!previous_) {
      drive_.start(entry);
      set_phase(Phase::kToSide, "a planned drive onto the stand's line");
    } else if (std::abs(relative_pose(*previous_, stand_).y_m) > config_.same_line_m) {
      const Pose2 on_last_line = compose(*previous_, {relative_pose(*previous_, entry).x_m, 0.0, 0.0});
      line_.start(on_last_line, relative_pose(input.T_map_base, on_last_line).x_m > 0.0, LineFrame::kMap, config_.line);
      set_phase(Phase::kAlongSide, "along the last stand's line");
    } else {
      onto_stand(relative_pose(input.T_map_base, stand_).x_m > 0.0);
    }
  }
  if (phase_ == Phase::kToSide) {
    const TruckSkillOutput& drive = drive_.tick(input);
    out_.drive = drive.drive;
    if (drive.status != SkillStatus::kRunning) {
      const DriveToResult& result = drive_.result();
      // Beside the lattice path's end the line follower takes it from there.
      if (result.plan != nav::PlanStatus::kFound) {
        finish(fmt::format("no path to the side: {}", result.reason));
      } else if (result.end != nav::TrackStatus::kArrived && result.end != nav::TrackStatus::kEndMissed) {
        finish(fmt::format("the drive to the side ended {} ({} drives)", nav::to_string(result.end), result.drives));
      } else {
        onto_stand(true);
      }
    }
  }
  if (phase_ == Phase::kAlongSide) {
    const TruckSkillOutput& line = line_.tick(input);
    out_.drive = line.drive;
    if (line.status != SkillStatus::kRunning) {
      if (line_.arrived()) {
        onto_stand(true);
      } else {
        finish(fmt::format("the line along the side failed: {}", line_.event()));
      }
    }
  }
  if (phase_ == Phase::kOntoStand) {
    const TruckSkillOutput& line = line_.tick(input);
    out_.drive = line.drive;
    if (line.status != SkillStatus::kRunning) {
      if (line_.arrived()) {
        finish("");
      } else {
        finish(fmt::format("the line to the stand failed: {}", line_.event()));
      }
    }
  }
  if (phase_ == Phase::kDone) out_.status = arrived_ ? SkillStatus::kSucceeded : SkillStatus::kFailed;
  return out_;
}

const char* StandDriveSkill::phase_name() const {
  switch (phase_) {
    case Phase::kIdle: return "idle";
    case Phase::kStarting: return "starting";
    case Phase::kToSide: return "to_side";
    case Phase::kAlongSide: return "along_side";
    case Phase::kOntoStand: return "onto_stand";
    case Phase::kDone: return "done";
  }
  return "unknown";
}

}  // namespace apple::skills
