#pragma once
// The pick-and-place mission against sim::World (target apple::mission_sim): the runner reads the
// world's drivers into a MissionInput, sends a MissionOutput's commands and steps the physics for
// one control period; `run_mission` is the one-call loop over both for tests and tools. The CLI
// runs the loop itself so it can time the mission ticks.

#include <cstdint>

#include "apple/mission/pick_place.hpp"
#include "apple/sim/world.hpp"

namespace apple::mission {

enum class [[nodiscard]] RunStatus : std::uint8_t {
  kRunning,
  kDone,          ///< the mission reached kDone
  kTimeLimit,     ///< the simulated time limit passed first
  kDriverFault,   ///< a driver rejected a command or the camera failed (text in SimRunner::error())
};
[[nodiscard]] const char* to_string(RunStatus status);

class SimRunner {
 public:
  /// `world` and `mission` must outlive the runner. Throws std::invalid_argument when the mission's
  /// control period is not a whole number of physics steps.
  SimRunner(sim::World& world, const PickPlaceMission& mission);

  /// Reads the arm and gripper, and the palm camera when the last output asked for a frame.
  [[nodiscard]] RunStatus sense(MissionInput& input);
  /// Commands the arm and gripper and steps the physics for one control period.
  [[nodiscard]] RunStatus act(const MissionOutput& output);

  [[nodiscard]] const perception::DepthFrame& frame() const { return frame_; }
  [[nodiscard]] const std::string& error() const { return error_; }

 private:
  sim::World& world_;
  int steps_per_tick_ = 1;
  bool frame_requested_ = false;
  perception::DepthFrame frame_;
  std::string error_;
};

/// Ticks `mission` against `world` until it is done or `max_sim_s` of simulated time passed.
[[nodiscard]] RunStatus run_mission(sim::World& world, PickPlaceMission& mission, double max_sim_s);

}  // namespace apple::mission
