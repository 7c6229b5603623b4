#pragma once
// StandDriveSkill: the truck driven to a picking stand beside a storage pallet (stands.hpp) so
// that it parks on the stand within the line follower's centimetre: onto a new side by a planned
// drive (DriveToSkill) to a point on the stand's line lead_m before it, then along the line
// (LineDriveSkill) to the stand; to the next stand on the same side along the side (the last
// stand's line to lead_m before the next one when the next one's line lies elsewhere, then its
// own). All on the localization's map pose: the pose at the stand is the one the arm's skill is
// handed (its palm camera re-detects the goods from there).

#include <cstdint>
#include <optional>
#include <string>

#include "apple/core/pose2.hpp"
#include "apple/runtime/jobs.hpp"
#include "apple/skills/drive_planner.hpp"
#include "apple/skills/drive_to.hpp"
#include "apple/skills/line_drive.hpp"
#include "apple/skills/truck_skill.hpp"

namespace apple::skills {

struct StandDriveConfig {
  DriveToConfig drive;
  LineDriveConfig line{.line = {.speed_m_s = 0.3}};  // onto a stand, and from stand to stand
  double lead_m = 2.5;         // a stand's line is entered this far before it: the line follower
                               // leaves 5e-4 of a lateral offset as heading error after 2.5 m
                               // (1 deg for 0.3 m after 1.5 m)
  double same_line_m = 0.03;   // the next stand on a side is driven to along the last one's line when its line is this near
};

class StandDriveSkill final : public TruckSkill {
 public:
  /// `planner` and `jobs` must outlive the skill.
  StandDriveSkill(DrivePlanner& planner, runtime::JobRunner& jobs, const interfaces::TricycleGeometry& geometry,
                  const interfaces::TricycleLimits& limits, const StandDriveConfig& config = {});

  /// To `stand` (map frame). `previous`: the stand the truck stands at now on the same side of the
  /// pallet (the move goes along the side), or none (a planned drive onto the side).
  void start(const Pose2& stand, const std::optional<Pose2>& previous);
  /// Whether the move was a planned drive onto the side; why it failed (empty when it arrived).
  [[nodiscard]] bool planned() const { return planned_; }
  [[nodiscard]] const std::string& reason() const { return reason_; }
  [[nodiscard]] const DriveToSkill& drive() const { return drive_; }

  [[nodiscard]] const char* name() const override { return "drive_to_stand"; }
  [[nodiscard]] const TruckSkillOutput& tick(const TruckSkillInput& input) override;
  [[nodiscard]] const char* phase_name() const override;
  [[nodiscard]] const std::string& event() const override { return event_; }

 private:
  enum class Phase : std::uint8_t { kIdle, kStarting, kToSide, kAlongSide, kOntoStand, kDone };
  void set_phase(Phase phase, std::string event);
  void finish(std::string reason);
  void onto_stand(bool forwards);

  StandDriveConfig config_;
  DriveToSkill drive_;
  LineDriveSkill line_;
  Pose2 stand_{};
  std::optional<Pose2> previous_;
  Phase phase_ = Phase::kIdle;
  bool planned_ = false;
  bool arrived_ = false;
  std::string reason_;
  TruckSkillOutput out_;
  std::string event_;
};

}  // namespace apple::skills
