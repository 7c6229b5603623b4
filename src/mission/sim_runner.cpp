#include "apple/mission/sim_runner.hpp"

#include <fmt/core.h>

#include <cmath>
#include <stdexcept>

namespace apple::mission {

const char* to_string(RunStatus status) {
  switch (status) {
    case RunStatus::kRunning: return "running";
    case RunStatus::kDone: return "done";
    case RunStatus::kTimeLimit: return "time_limit";
    case RunStatus::kDriverFault: return "driver_fault";
  }
  return "unknown";
}

SimRunner::SimRunner(sim::World& world, const PickPlaceMission& mission) : world_(world) {
  const double period = mission.config().motion.control_period_s;
  const double ratio = period / world.timestep_s();
  steps_per_tick_ = static_cast<int>(std::lround(ratio));
  if (steps_per_tick_ < 1 || std::abs(ratio - steps_per_tick_) > 1e-6) {
    throw std::invalid_argument(fmt::format("SimRunner: control period {} s is not a whole number of physics steps of {} s",
                                            period, world.timestep_s()));
  }
}

RunStatus SimRunner::sense(MissionInput& input) {
  input.now_s = world_.time_s();
  input.frame = nullptr;
  if (const auto status = world_.arm().read(input.arm); status != robot::ArmStatus::kOk) {
    error_ = fmt::format("arm read: {}", robot::to_string(status));
    return RunStatus::kDriverFault;
  }
  if (const auto status = world_.gripper().read(input.gripper); status != gripper::GripperStatus::kOk) {
    error_ = fmt::format("gripper read: {}", gripper::to_string(status));
    return RunStatus::kDriverFault;
  }
  if (frame_requested_) {
    if (world_.palm_camera().capture(frame_) != perception::DepthCameraStatus::kOk) {
      error_ = "palm camera capture failed";
      return RunStatus::kDriverFault;
    }
    input.frame = &frame_;
  }
  return RunStatus::kRunning;
}

RunStatus SimRunner::act(const MissionOutput& output) {
  frame_requested_ = output.request_frame;
  if (const auto status = world_.arm().command(output.arm); status != robot::ArmStatus::kOk) {
    error_ = fmt::format("arm command: {}", robot::to_string(status));
    return RunStatus::kDriverFault;
  }
  if (const auto status = world_.gripper().command(output.gripper); status != gripper::GripperStatus::kOk) {
    error_ = fmt::format("gripper command: {}", gripper::to_string(status));
    return RunStatus::kDriverFault;
  }
  for (int i = 0; i < steps_per_tick_; ++i) world_.step();
  return RunStatus::kRunning;
}

RunStatus run_mission(sim::World& world, PickPlaceMission& mission, double max_sim_s) {
  SimRunner runner(world, mission);
  MissionInput input;
  const double end_s = world.time_s() + max_sim_s;
  while (world.time_s() < end_s) {
    if (runner.sense(input) != RunStatus::kRunning) return RunStatus::kDriverFault;
    const MissionOutput& output = mission.tick(input);
    if (mission.phase() == Phase::kDone) return RunStatus::kDone;
    if (runner.act(output) != RunStatus::kRunning) return RunStatus::kDriverFault;
  }
  return RunStatus::kTimeLimit;
}

}  // namespace apple::mission
