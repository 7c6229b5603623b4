#pragma once
// The truck's side of skills: what the truck can do (drive to a pose, follow a line, dock a pallet,
// drop it, drive to a picking stand), each a pure tick function like skills::Skill. A truck skill
// reads the truck's encoders, the localization's pose and the fork camera's frames from
// TruckSkillInput and writes the drive and fork commands into TruckSkillOutput; it holds no clock,
// log or thread, and plans (lattice, smoother) and detections run as runtime jobs while the skill
// holds the truck still. executive::TruckLoop ticks it on the drivers; the mission's executive
// runs the arm's skills and the truck's side by side (the arm holds while the truck drives, the
// truck stands while the arm picks).

#include <optional>
#include <string>

#include "apple/core/pose2.hpp"
#include "apple/interfaces/depth_camera.hpp"
#include "apple/interfaces/truck_driver.hpp"
#include "apple/skills/skill.hpp"

namespace apple::skills {

/// One control tick's view of the truck, filled by the loop.
struct TruckSkillInput {
  double now_s = 0.0;        // s, the truck driver's clock, non-decreasing
  interfaces::TruckState truck;
  Pose2 T_map_base{};        // the localization's estimate (map frame)
  Pose2 odometry{};          // the wheel odometry alone, in its own frame: smooth, for short relative moves
  /// The fork camera frame the last output asked for (request_fork_frame), taken at this tick; it
  /// stays valid, unchanged, until the skill requests the next one (a detection job may read it).
  const interfaces::DepthFrame* fork_frame = nullptr;
};

struct TruckSkillOutput {
  SkillStatus status = SkillStatus::kRunning;
  interfaces::DriveCommand drive;          // a stop unless the skill drives
  std::optional<double> fork_height_m;     // a new fork height; empty: the last one stays in force
  bool request_fork_frame = false;         // capture a fork camera frame for the next tick
  bool phase_changed = false;              // phase_name() differs from the last tick's; event() says why
};

class TruckSkill {
 public:
  virtual ~TruckSkill() = default;
  [[nodiscard]] virtual const char* name() const = 0;
  /// One control tick.
  [[nodiscard]] virtual const TruckSkillOutput& tick(const TruckSkillInput& input) = 0;
  [[nodiscard]] virtual const char* phase_name() const = 0;
  [[nodiscard]] virtual const std::string& event() const = 0;
};

/// A stop that keeps the steering wheel where it is (turning it while standing wears the tyre and
/// costs the next drive nothing to keep).
[[nodiscard]] inline interfaces::DriveCommand stop_command(const interfaces::TruckState& state) { return {0.0, state.steering_rad}; }

}  // namespace apple::skills
