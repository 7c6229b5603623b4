#include "apple/eval/localized_truck.hpp"

#include <fmt/core.h>

#include <stdexcept>

#include "apple/core/se3.hpp"
#include "apple/sim/world.hpp"

namespace apple::eval {

LocalizedTruck::LocalizedTruck(sim::World& world, const nav::NdtMap& map, const LocalizationConfig& config, std::uint64_t seed,
                               const executive::TruckLoopConfig& loop)
    : world_(world),
      localizer_(map, world.truck().info().geometry, config.localizer, seed),
      jobs_(runtime::JobMode::kDeterministic),
      loop_({.truck = world.truck(), .lidar = world.lidar(), .fork_camera = &world.fork_camera()}, localizer_, jobs_, [&world] { world.step(); },
            loop) {
  check(loop_.start(truth(), config.initial_sigma_m, config.initial_sigma_rad));
}

void LocalizedTruck::check(executive::LoopStatus status) const {
  if (status == executive::LoopStatus::kDriverFault) throw std::runtime_error(fmt::format("simulated truck: {}", loop_.error()));
}

void LocalizedTruck::step() { check(loop_.advance()); }

void LocalizedTruck::step_for(double seconds) {
  const double until = time_s() + seconds;
  while (time_s() < until) step();
}

skills::SkillStatus LocalizedTruck::run(skills::TruckSkill& skill, double timeout_s) {
  const executive::LoopStatus status = loop_.run(skill, timeout_s);
  check(status);
  return status == executive::LoopStatus::kSkillEnded ? loop_.output().status : skills::SkillStatus::kRunning;
}

void LocalizedTruck::hold(double seconds) { check(loop_.hold(seconds)); }

Pose2 LocalizedTruck::truth() const { return planar_pose(world_.T_world_base()); }

}  // namespace apple::eval
