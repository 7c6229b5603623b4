#pragma once
// What the truck skills' tests drive: a kinematic tricycle that ramps towards the command within
// the limits (nav::limit_command, as the TruckDriver contract asks) and moves along the exact arc,
// its pose known exactly (a perfect localization and odometry), ticked at the control period with
// the skill's jobs run in between: the skills' logic without the simulator.

#include <algorithm>
#include <cmath>

#include "apple/core/pose2.hpp"
#include "apple/interfaces/truck_driver.hpp"
#include "apple/nav/tricycle.hpp"
#include "apple/runtime/jobs.hpp"
#include "apple/skills/truck_skill.hpp"

namespace apple::skills::testing {

struct KinematicTruck {
  interfaces::TricycleGeometry geometry;
  interfaces::TricycleLimits limits;
  Pose2 pose{};
  interfaces::DriveCommand driving;   // the speed and steering angle it has now
  double now_s = 0.0;
  double fork_height_m = 0.1;
  double fork_speed_m_s = 0.1;
  bool stuck = false;                 // the drive does not move (blocked wheels)

  [[nodiscard]] TruckSkillInput input() const {
    TruckSkillInput in;
    in.now_s = now_s;
    in.truck = {.stamp_s = now_s, .drive_wheel_angle_rad = 0.0, .steering_rad = driving.steering_rad, .speed_m_s = driving.speed_m_s,
                .fork_height_m = fork_height_m, .fork_load_kg = 0.0};
    in.T_map_base = pose;
    in.odometry = pose;
    return in;
  }

  void apply(const TruckSkillOutput& out, double dt_s) {
    driving = nav::limit_command(driving, out.drive, dt_s, geometry, limits);
    if (stuck) driving.speed_m_s = 0.0;
    const double wheel = driving.speed_m_s * dt_s / std::cos(driving.steering_rad);
    pose = nav::advance(pose, nav::arc_step(wheel, driving.steering_rad, geometry));
    if (out.fork_height_m) {
      const double step = fork_speed_m_s * dt_s;
      fork_height_m += std::clamp(*out.fork_height_m - fork_height_m, -step, step);
    }
    now_s += dt_s;
  }
};

/// Ticks `skill` on `truck` every `period_s` until it ends or `timeout_s` passes; its status then.
inline SkillStatus run_skill(TruckSkill& skill, KinematicTruck& truck, runtime::JobRunner& jobs, double timeout_s, double period_s = 0.02) {
  const double until = truck.now_s + timeout_s;
  while (truck.now_s < until) {
    const TruckSkillOutput& out = skill.tick(truck.input());
    (void)jobs.run_pending();
    if (out.status != SkillStatus::kRunning) return out.status;
    truck.apply(out, period_s);
  }
  return SkillStatus::kRunning;
}

}  // namespace apple::skills::testing
