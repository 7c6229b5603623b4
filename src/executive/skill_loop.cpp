#include "apple/executive/skill_loop.hpp"

#include <fmt/core.h>

#include <chrono>

namespace apple::executive {
namespace {

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

const char* to_string(LoopStatus status) {
  switch (status) {
    case LoopStatus::kRunning: return "running";
    case LoopStatus::kSkillEnded: return "skill_ended";
    case LoopStatus::kDriverFault: return "driver_fault";
  }
  return "unknown";
}

SkillLoop::SkillLoop(Drivers drivers, runtime::JobRunner& jobs, std::function<void()> advance)
    : drivers_(drivers), jobs_(jobs), advance_(std::move(advance)) {}

LoopStatus SkillLoop::sense(skills::SkillInput& input) {
  input.frame = nullptr;
  if (const auto status = drivers_.arm.read(input.arm); status != interfaces::ArmStatus::kOk) {
    error_ = fmt::format("arm read: {}", interfaces::to_string(status));
    return LoopStatus::kDriverFault;
  }
  input.now_s = input.arm.stamp_s;
  if (const auto status = drivers_.gripper.read(input.gripper); status != interfaces::GripperStatus::kOk) {
    error_ = fmt::format("gripper read: {}", interfaces::to_string(status));
    return LoopStatus::kDriverFault;
  }
  if (frame_requested_) {
    if (drivers_.palm_camera == nullptr) {
      error_ = "the skill asked for a palm frame, and the robot has no palm camera";
      return LoopStatus::kDriverFault;
    }
    if (const auto status = drivers_.palm_camera->capture(frame_); status != interfaces::DepthCameraStatus::kOk) {
      error_ = fmt::format("palm camera capture: {}", interfaces::to_string(status));
      return LoopStatus::kDriverFault;
    }
    input.frame = &frame_;
  }
  return LoopStatus::kRunning;
}

void SkillLoop::run_jobs() {
  const auto start = std::chrono::steady_clock::now();
  timing_.jobs_run = jobs_.run_pending();
  timing_.jobs_s = timing_.jobs_run > 0 ? seconds_since(start) : 0.0;
}

LoopStatus SkillLoop::act(const skills::SkillOutput& output) {
  frame_requested_ = output.request_frame;
  if (const auto status = drivers_.arm.command(output.arm); status != interfaces::ArmStatus::kOk) {
    error_ = fmt::format("arm command: {}", interfaces::to_string(status));
    return LoopStatus::kDriverFault;
  }
  if (const auto status = drivers_.gripper.command(output.gripper); status != interfaces::GripperStatus::kOk) {
    error_ = fmt::format("gripper command: {}", interfaces::to_string(status));
    return LoopStatus::kDriverFault;
  }
  advance_();
  return LoopStatus::kRunning;
}

LoopStatus SkillLoop::step(skills::Skill& skill) {
  if (sense(input_) != LoopStatus::kRunning) return LoopStatus::kDriverFault;
  const auto start = std::chrono::steady_clock::now();
  const skills::SkillOutput& output = skill.tick(input_);
  timing_.tick_s = seconds_since(start);
  output_ = &output;
  run_jobs();
  if (output.status != skills::SkillStatus::kRunning) return LoopStatus::kSkillEnded;
  return act(output);
}

}  // namespace apple::executive
