#pragma once
// TruckLoop: the control loop of one truck skill over the truck's hardware interfaces, the truck's
// SkillLoop. The plant advances one driver period at a time (a simulator step, or the wait for the
// truck's next state); at every period the loop reads the truck and moves the localization's
// odometry on, at every lidar period it feeds the newest scan to NDT-MCL, and at every control
// period it ticks the skill: sense (the pose, the fork camera frame the skill asked for), tick, the
// jobs the tick started (deterministic mode), act (drive and fork commands). The same loop runs
// sim::World's drivers and a real truck's adapters.

#include <functional>
#include <string>

#include "apple/core/pose2.hpp"
#include "apple/executive/skill_loop.hpp"
#include "apple/interfaces/depth_camera.hpp"
#include "apple/interfaces/lidar.hpp"
#include "apple/interfaces/truck_driver.hpp"
#include "apple/nav/truck_localizer.hpp"
#include "apple/runtime/jobs.hpp"
#include "apple/skills/truck_skill.hpp"

namespace apple::executive {

/// The drivers a truck skill runs on; they must outlive the loop. The fork camera may be null for
/// skills that never ask for a frame.
struct TruckDrivers {
  interfaces::TruckDriver& truck;
  interfaces::Lidar& lidar;
  interfaces::DepthCamera* fork_camera = nullptr;
};

struct TruckLoopConfig {
  double control_period_s = 0.02;  // 50 Hz: the MPC's rate
};

class TruckLoop {
 public:
  /// `advance` lets one driver period (TruckInfo::period_s) pass on the plant. The localizer and
  /// the jobs must outlive the loop. Throws std::invalid_argument for a control period shorter
  /// than the driver's.
  TruckLoop(TruckDrivers drivers, nav::TruckLocalizer& localizer, runtime::JobRunner& jobs, std::function<void()> advance,
            const TruckLoopConfig& config = {});

  /// Reads the truck and starts the localization around `pose` (map frame) with the given spread.
  LoopStatus start(const Pose2& pose, double sigma_m, double sigma_rad);
  /// One control period with `skill`: sense, tick, run_jobs, act, then driver periods until the
  /// next control tick. kSkillEnded (no commands sent, no time passed) once the skill's status is
  /// no longer kRunning.
  LoopStatus step(skills::TruckSkill& skill);
  /// Steps `skill` until it ends, a driver fails, or `timeout_s` of the driver's clock passed
  /// (kRunning then: the caller decides).
  LoopStatus run(skills::TruckSkill& skill, double timeout_s);
  /// Commands a stop (steering kept) and lets `seconds` pass: the truck settles, the forks move.
  LoopStatus hold(double seconds);
  /// Commands the forks to `height_m` (they move while the loop runs).
  LoopStatus command_forks(double height_m);
  /// One driver period without a skill: the plant advances, the truck is read, the odometry moves
  /// on, a scan is localized when due (for evaluations that command the truck themselves).
  LoopStatus advance();

  [[nodiscard]] double now_s() const { return state_.stamp_s; }
  [[nodiscard]] const interfaces::TruckState& state() const { return state_; }
  [[nodiscard]] Pose2 estimate() const { return localizer_.estimate(); }
  [[nodiscard]] const Pose2& odometry() const { return localizer_.odometry(); }
  [[nodiscard]] const skills::TruckSkillInput& input() const { return input_; }
  /// The last step's output (valid after the first step).
  [[nodiscard]] const skills::TruckSkillOutput& output() const { return *output_; }
  [[nodiscard]] const StepTiming& timing() const { return timing_; }
  [[nodiscard]] const std::string& error() const { return error_; }

 private:
  // Driver periods until the truck's stamp reaches `stamp_s`.
  LoopStatus advance_until(double stamp_s);
  LoopStatus sense();
  LoopStatus act(const skills::TruckSkillOutput& output);
  LoopStatus fault(std::string message);

  TruckDrivers drivers_;
  nav::TruckLocalizer& localizer_;
  runtime::JobRunner& jobs_;
  std::function<void()> advance_;
  TruckLoopConfig config_;
  interfaces::LidarInfo lidar_info_;
  double scan_period_s_ = 0.1;
  double next_scan_s_ = 0.0;
  double next_control_s_ = 0.0;
  bool frame_requested_ = false;
  interfaces::TruckState state_;
  interfaces::LidarScan scan_;
  interfaces::DepthFrame frame_;  // kept until the next request: a detection job may still read it
  skills::TruckSkillInput input_;
  const skills::TruckSkillOutput* output_ = nullptr;
  StepTiming timing_;
  std::string error_;
};

}  // namespace apple::executive
