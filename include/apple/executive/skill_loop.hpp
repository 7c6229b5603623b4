#pragma once
// executive: runs skills on a robot. SkillLoop is the control loop of one skill over the hardware
// interfaces: read the drivers into a SkillInput, tick the skill, let the job runner run what the
// tick started (deterministic mode), send the commands, and let one control period pass on the plant
// (a simulator step, or the wait for the robot's next cycle). The same loop runs sim::World's
// drivers and a real robot's adapters. The whole commissioning mission over the skills comes here
// with the truck.

#include <cstdint>
#include <functional>
#include <string>

#include "apple/interfaces/arm_driver.hpp"
#include "apple/interfaces/depth_camera.hpp"
#include "apple/interfaces/gripper_driver.hpp"
#include "apple/runtime/jobs.hpp"
#include "apple/skills/skill.hpp"

namespace apple::executive {

enum class [[nodiscard]] LoopStatus : std::uint8_t {
  kRunning,
  kSkillEnded,    ///< the skill's status is no longer kRunning
  kDriverFault,   ///< a driver rejected a command or failed to read (text in SkillLoop::error())
};
[[nodiscard]] const char* to_string(LoopStatus status);

/// The drivers a skill runs on; they must outlive the loop. The camera may be null for a skill that
/// never asks for a frame.
struct Drivers {
  interfaces::ArmDriver& arm;
  interfaces::GripperDriver& gripper;
  interfaces::DepthCamera* palm_camera = nullptr;
};

/// Wall time of the last step's parts, s.
struct StepTiming {
  double tick_s = 0.0;  // the skill's tick alone
  double jobs_s = 0.0;  // run_pending (deterministic mode); 0 with a worker thread
  int jobs_run = 0;
};

class SkillLoop {
 public:
  /// `advance` lets one control period pass on the plant. `jobs` must outlive the loop.
  SkillLoop(Drivers drivers, runtime::JobRunner& jobs, std::function<void()> advance);

  /// sense, tick, run_jobs, act: one control period.
  LoopStatus step(skills::Skill& skill);

  // The parts of step, for tests that rewrite the input or watch the output between them.
  /// Reads the arm and gripper, and the palm camera when the last output asked for a frame.
  LoopStatus sense(skills::SkillInput& input);
  /// Runs the jobs the tick started (deterministic mode).
  void run_jobs();
  /// Sends the output's commands and lets one period pass.
  LoopStatus act(const skills::SkillOutput& output);

  [[nodiscard]] const skills::SkillInput& input() const { return input_; }
  /// The last step's output (valid after the first step).
  [[nodiscard]] const skills::SkillOutput& output() const { return *output_; }
  [[nodiscard]] const interfaces::DepthFrame& frame() const { return frame_; }
  [[nodiscard]] const StepTiming& timing() const { return timing_; }
  [[nodiscard]] const std::string& error() const { return error_; }

 private:
  Drivers drivers_;
  runtime::JobRunner& jobs_;
  std::function<void()> advance_;
  bool frame_requested_ = false;
  skills::SkillInput input_;
  const skills::SkillOutput* output_ = nullptr;
  interfaces::DepthFrame frame_;  // kept until the next request: a planning job may still read it
  StepTiming timing_;
  std::string error_;
};

}  // namespace apple::executive
