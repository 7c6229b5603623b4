#include "apple/skills/drop.hpp"

#include <fmt/core.h>

#include <cmath>
#include <utility>

namespace apple::skills {

DropSkill::DropSkill(const interfaces::TricycleGeometry& geometry, const catalog::TruckGeometry& truck, const DropConfig& config)
    : truck_(truck), config_(config), line_(geometry) {}

void DropSkill::start() {
  succeeded_ = false;
  deadline_s_ = -1.0;
  settle_until_s_ = -1.0;
  set_phase(Phase::kLowering, "lowering the pallet");
}

void DropSkill::set_phase(Phase phase, std::string event) {
  phase_ = phase;
  event_ = std::move(event);
  out_.phase_changed = true;
}

const TruckSkillOutput& DropSkill::tick(const TruckSkillInput& input) {
  out_.phase_changed = false;
  out_.fork_height_m.reset();
  out_.drive = stop_command(input.truck);
  out_.status = SkillStatus::kRunning;
  if (phase_ == Phase::kIdle) {
    out_.status = SkillStatus::kFailed;
    return out_;
  }
  if (phase_ == Phase::kLowering) {
    out_.fork_height_m = truck_.fork_lowest_z_m;
    const double off = std::abs(input.truck.fork_height_m - truck_.fork_lowest_z_m);
    if (deadline_s_ < 0.0) deadline_s_ = input.now_s + off / truck_.fork_lift_speed_m_s + config_.fork_margin_s;
    if (settle_until_s_ < 0.0 && off <= config_.fork_tolerance_m) settle_until_s_ = input.now_s + config_.settle_s;
    if (settle_until_s_ >= 0.0 && input.now_s + 1e-9 >= settle_until_s_) {
      line_.start(compose(input.odometry, {config_.drive_out_m, 0.0, 0.0}), true, LineFrame::kOdometry, config_.line);
      set_phase(Phase::kDrivingOut, fmt::format("down: driving {:.1f} m out of the pallet", config_.drive_out_m));
    } else if (settle_until_s_ < 0.0 && input.now_s > deadline_s_) {
      set_phase(Phase::kDone, fmt::format("the forks stayed at {:.3f} m, commanded down to {:.3f} m", input.truck.fork_height_m, truck_.fork_lowest_z_m));
    }
  }
  if (phase_ == Phase::kDrivingOut) {
    const TruckSkillOutput& line = line_.tick(input);
    out_.drive = line.drive;
    if (line.status != SkillStatus::kRunning) {
      succeeded_ = line_.arrived();
      set_phase(Phase::kDone, succeeded_ ? "out of the pallet" : fmt::format("driving out failed: {}", line_.event()));
    }
  }
  if (phase_ == Phase::kDone) out_.status = succeeded_ ? SkillStatus::kSucceeded : SkillStatus::kFailed;
  return out_;
}

const char* DropSkill::phase_name() const {
  switch (phase_) {
    case Phase::kIdle: return "idle";
    case Phase::kLowering: return "lowering";
    case Phase::kDrivingOut: return "driving_out";
    case Phase::kDone: return "done";
  }
  return "unknown";
}

}  // namespace apple::skills
