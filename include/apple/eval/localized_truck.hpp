#pragma once
// The simulated truck with its localization, as the drive, dock and stand evaluations run it:
// sim::World's truck, lidar and fork camera under an executive::TruckLoop (the wheel odometry at
// every physics step, NDT-MCL at every lidar scan on a map of the hall, the truck skills ticked at
// the control rate, their jobs run deterministically between ticks). The truth is the simulator's,
// for measuring only.

#include <cstdint>

#include "apple/core/pose2.hpp"
#include "apple/executive/truck_loop.hpp"
#include "apple/interfaces/truck_driver.hpp"
#include "apple/nav/ndt_map.hpp"
#include "apple/nav/truck_localizer.hpp"
#include "apple/runtime/jobs.hpp"

namespace apple::sim {
class World;
}

namespace apple::eval {

struct LocalizationConfig {
  nav::TruckLocalizerConfig localizer;
  double initial_sigma_m = 0.05;    // the particles start around the truth with this spread
  double initial_sigma_rad = 0.01;
};

class LocalizedTruck {
 public:
  /// The localization starts around the world's truth (LocalizationConfig's spread), seeded.
  /// Throws std::runtime_error when the truck cannot be read.
  LocalizedTruck(sim::World& world, const nav::NdtMap& map, const LocalizationConfig& config, std::uint64_t seed,
                 const executive::TruckLoopConfig& loop = {});

  /// One physics step (the odometry, a localization update when a scan is due), for evaluations
  /// that run their own controller; step_for steps `seconds` of them.
  void step();
  void step_for(double seconds);
  /// Ticks `skill` until it ends (or `timeout_s` passes: then it was still running). Throws
  /// std::runtime_error for a driver fault.
  skills::SkillStatus run(skills::TruckSkill& skill, double timeout_s);
  /// Stops and lets `seconds` pass.
  void hold(double seconds);

  [[nodiscard]] Pose2 estimate() const { return loop_.estimate(); }
  [[nodiscard]] const Pose2& odometry() const { return loop_.odometry(); }
  [[nodiscard]] Pose2 truth() const;
  [[nodiscard]] const interfaces::TruckState& state() const { return loop_.state(); }
  [[nodiscard]] double time_s() const { return loop_.now_s(); }
  [[nodiscard]] sim::World& world() { return world_; }
  [[nodiscard]] executive::TruckLoop& loop() { return loop_; }
  [[nodiscard]] runtime::JobRunner& jobs() { return jobs_; }

 private:
  void check(executive::LoopStatus status) const;

  sim::World& world_;
  nav::TruckLocalizer localizer_;
  runtime::JobRunner jobs_;
  executive::TruckLoop loop_;
};

}  // namespace apple::eval
