#pragma once
// LineDriveSkill: the truck driven along a straight line to a stop at its end pose, forwards or
// backwards (nav::follow_line), on the localization's map pose or on the odometry alone (short
// moves relative to where the truck stands: out of a pallet, back off an obstacle). Ends
// kSucceeded at the end, kFailed after its timeout or for a non-finite pose; either way after a
// short stop.

#include <cstdint>
#include <string>

#include "apple/core/pose2.hpp"
#include "apple/interfaces/truck_driver.hpp"
#include "apple/nav/pallet_docking.hpp"
#include "apple/skills/truck_skill.hpp"

namespace apple::skills {

/// Which pose a line is followed on (and its end given in).
enum class LineFrame : std::uint8_t { kMap, kOdometry };

struct LineDriveConfig {
  nav::LineFollowerConfig line{.speed_m_s = 0.3};
  double timeout_s = 60.0;   // from the first tick to giving up
  double stop_s = 0.3;       // standing still before the skill ends
};

class LineDriveSkill final : public TruckSkill {
 public:
  explicit LineDriveSkill(const interfaces::TricycleGeometry& geometry);

  /// A new line: to `end` (in `frame`), `forwards` or backwards. The skill runs from its next tick.
  void start(const Pose2& end, bool forwards, LineFrame frame, const LineDriveConfig& config);
  /// Whether the last line ended at its end.
  [[nodiscard]] bool arrived() const { return arrived_; }
  /// The follower's last command (errors against the line, the distance left).
  [[nodiscard]] const nav::LineCommand& last_command() const { return command_; }

  [[nodiscard]] const char* name() const override { return "line_drive"; }
  [[nodiscard]] const TruckSkillOutput& tick(const TruckSkillInput& input) override;
  [[nodiscard]] const char* phase_name() const override;
  [[nodiscard]] const std::string& event() const override { return event_; }

 private:
  enum class Phase : std::uint8_t { kIdle, kFollowing, kStopping, kDone };
  void set_phase(Phase phase, std::string event);

  interfaces::TricycleGeometry geometry_;
  LineDriveConfig config_;
  Pose2 end_{};
  bool forwards_ = true;
  LineFrame frame_ = LineFrame::kMap;
  Phase phase_ = Phase::kIdle;
  bool started_ = false;
  double deadline_s_ = 0.0;
  double stop_until_s_ = 0.0;
  bool arrived_ = false;
  nav::LineCommand command_;
  TruckSkillOutput out_;
  std::string event_;
};

}  // namespace apple::skills
