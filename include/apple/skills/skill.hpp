#pragma once
// skills: what the robot can do, each a pure tick function behind one small interface an executive
// sequences (pick-and-place now; drive-to, dock and drop with the truck). A skill reads the time and
// the drivers' states from SkillInput and writes commands into SkillOutput; it holds no clock, log or
// thread. Deliberation too slow for a control tick (a rehearsal, a plan) goes to the
// runtime::JobRunner the skill is given, and the skill holds the robot safe until the job is done.

#include <cstdint>
#include <string>

#include "apple/interfaces/arm_driver.hpp"
#include "apple/interfaces/depth_camera.hpp"
#include "apple/interfaces/gripper_driver.hpp"

namespace apple::skills {

enum class SkillStatus : std::uint8_t {
  kRunning,
  kSucceeded,  ///< the skill's goal is met
  kFailed,     ///< it ended short of its goal; the skill's own done reason says why
};
[[nodiscard]] const char* to_string(SkillStatus status);

/// One tick's view of the robot, filled by the loop from the drivers it has.
struct SkillInput {
  double now_s = 0.0;  // s, non-decreasing
  interfaces::ArmState arm;
  interfaces::GripperState gripper;
  /// The palm frame the last output asked for (request_frame), on the tick after the request; it
  /// stays valid, unchanged, until the skill requests the next one (a planning job may read it).
  const interfaces::DepthFrame* frame = nullptr;
};

struct SkillOutput {
  SkillStatus status = SkillStatus::kRunning;
  interfaces::ArmCommand arm{.mode = interfaces::ArmCommandMode::kVelocity, .q = {}, .qd = {}};
  interfaces::GripperCommand gripper;
  bool request_frame = false;   // capture a palm depth frame for the next tick
  bool phase_changed = false;   // phase() differs from the last tick's; event() says what happened
};

class Skill {
 public:
  virtual ~Skill() = default;
  [[nodiscard]] virtual const char* name() const = 0;
  /// One control tick. Allocation-free once the skill is in a phase (phase changes may allocate).
  [[nodiscard]] virtual const SkillOutput& tick(const SkillInput& input) = 0;
  /// The phase now and what the last phase change did, for progress lines.
  [[nodiscard]] virtual const char* phase_name() const = 0;
  [[nodiscard]] virtual const std::string& event() const = 0;
};

}  // namespace apple::skills
