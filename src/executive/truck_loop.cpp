#include "apple/executive/truck_loop.hpp"

#include <fmt/core.h>

#include <chrono>
#include <stdexcept>

namespace apple::executive {
namespace {

constexpr double kTimeEpsilon_s = 1e-9;

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

TruckLoop::TruckLoop(TruckDrivers drivers, nav::TruckLocalizer& localizer, runtime::JobRunner& jobs, std::function<void()> advance,
                     const TruckLoopConfig& config)
    : drivers_(drivers), localizer_(localizer), jobs_(jobs), advance_(std::move(advance)), config_(config), lidar_info_(drivers.lidar.info()) {
  const double period = drivers_.truck.info().period_s;
  if (!(config.control_period_s >= period)) {
    throw std::invalid_argument(fmt::format("truck loop: the control period {} s is shorter than the truck driver's period {} s",
                                            config.control_period_s, period));
  }
  if (!(lidar_info_.rate_hz > 0.0)) throw std::invalid_argument(fmt::format("truck loop: the lidar's rate {} Hz is not positive", lidar_info_.rate_hz));
  scan_period_s_ = 1.0 / lidar_info_.rate_hz;
}

LoopStatus TruckLoop::fault(std::string message) {
  error_ = std::move(message);
  return LoopStatus::kDriverFault;
}

LoopStatus TruckLoop::start(const Pose2& pose, double sigma_m, double sigma_rad) {
  if (const auto status = drivers_.truck.read(state_); status != interfaces::TruckStatus::kOk) {
    return fault(fmt::format("truck read: {}", interfaces::to_string(status)));
  }
  localizer_.initialize(pose, sigma_m, sigma_rad, state_);
  next_scan_s_ = state_.stamp_s + scan_period_s_;
  return LoopStatus::kRunning;
}

LoopStatus TruckLoop::advance() {
  advance_();
  if (const auto status = drivers_.truck.read(state_); status != interfaces::TruckStatus::kOk) {
    return fault(fmt::format("truck read: {}", interfaces::to_string(status)));
  }
  localizer_.on_truck_state(state_);
  if (state_.stamp_s + kTimeEpsilon_s < next_scan_s_) return LoopStatus::kRunning;
  next_scan_s_ += scan_period_s_;
  // A scan not ready or failed is skipped: the odometry carries the estimate to the next one.
  if (drivers_.lidar.capture(scan_) == interfaces::LidarStatus::kOk) (void)localizer_.on_scan(scan_, lidar_info_);
  return LoopStatus::kRunning;
}

LoopStatus TruckLoop::sense() {
  input_.now_s = state_.stamp_s;
  input_.truck = state_;
  input_.T_map_base = localizer_.estimate();
  input_.odometry = localizer_.odometry();
  input_.fork_frame = nullptr;
  if (frame_requested_) {
    if (drivers_.fork_camera == nullptr) return fault("the skill asked for a fork camera frame, and the truck has no fork camera");
    if (const auto status = drivers_.fork_camera->capture(frame_); status != interfaces::DepthCameraStatus::kOk) {
      return fault(fmt::format("fork camera capture: {}", interfaces::to_string(status)));
    }
    input_.fork_frame = &frame_;
  }
  return LoopStatus::kRunning;
}

LoopStatus TruckLoop::act(const skills::TruckSkillOutput& output) {
  frame_requested_ = output.request_fork_frame;
  if (const auto status = drivers_.truck.command(output.drive); status != interfaces::TruckStatus::kOk) {
    return fault(fmt::format("truck command ({:.3f} m/s, {:.3f} rad): {}", output.drive.speed_m_s, output.drive.steering_rad,
                             interfaces::to_string(status)));
  }
  if (output.fork_height_m) {
    if (const LoopStatus status = command_forks(*output.fork_height_m); status != LoopStatus::kRunning) return status;
  }
  return advance_until(state_.stamp_s + config_.control_period_s);
}

LoopStatus TruckLoop::advance_until(double stamp_s) {
  while (state_.stamp_s + kTimeEpsilon_s < stamp_s) {
    if (const LoopStatus status = advance(); status != LoopStatus::kRunning) return status;
  }
  return LoopStatus::kRunning;
}

LoopStatus TruckLoop::step(skills::TruckSkill& skill) {
  if (sense() != LoopStatus::kRunning) return LoopStatus::kDriverFault;
  const auto start = std::chrono::steady_clock::now();
  const skills::TruckSkillOutput& output = skill.tick(input_);
  timing_.tick_s = seconds_since(start);
  output_ = &output;
  const auto jobs_start = std::chrono::steady_clock::now();
  timing_.jobs_run = jobs_.run_pending();
  timing_.jobs_s = timing_.jobs_run > 0 ? seconds_since(jobs_start) : 0.0;
  if (output.status != skills::SkillStatus::kRunning) return LoopStatus::kSkillEnded;
  return act(output);
}

LoopStatus TruckLoop::run(skills::TruckSkill& skill, double timeout_s) {
  const double until = state_.stamp_s + timeout_s;
  while (state_.stamp_s < until) {
    if (const LoopStatus status = step(skill); status != LoopStatus::kRunning) return status;
  }
  return LoopStatus::kRunning;
}

LoopStatus TruckLoop::hold(double seconds) {
  if (const auto status = drivers_.truck.command(skills::stop_command(state_)); status != interfaces::TruckStatus::kOk) {
    return fault(fmt::format("truck command (stop): {}", interfaces::to_string(status)));
  }
  return advance_until(state_.stamp_s + seconds);
}

LoopStatus TruckLoop::command_forks(double height_m) {
  if (const auto status = drivers_.truck.command_forks(height_m); status != interfaces::TruckStatus::kOk) {
    return fault(fmt::format("fork command ({:.3f} m): {}", height_m, interfaces::to_string(status)));
  }
  return LoopStatus::kRunning;
}

}  // namespace apple::executive
