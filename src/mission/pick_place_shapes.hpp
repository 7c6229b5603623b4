#pragma once
// Shapes and constants shared by the parts of PickPlaceMission (pick_place.cpp: the state machine,
// pick_place_stacks.cpp: the controller's stack per phase, pick_place_targets.cpp: detection,
// target choice and the rehearsal). Internal to src/mission.

#include <fmt/core.h>

#include <Eigen/Core>

#include <array>
#include <string>

#include "apple/control/task_library.hpp"
#include "apple/core/geometry.hpp"
#include "apple/gripper/finger_geometry.hpp"

namespace apple::mission::detail {

/// Link capsules that can reach goods and the truck: links 3 to 7 and the gripper body.
constexpr std::array<int, 6> kGuardedCapsules = {3, 4, 5, 6, 7, 8};
/// Link capsules a held object can meet: the base to the forearm (links 0 to 5); the wrist and
/// gripper body hold it.
constexpr std::array<int, 6> kArmCapsulesNearHeldObject = {0, 1, 2, 3, 4, 5};

/// Spheres along the fully open fingers (0 rad: straight out along the palm's ±y from the pivots),
/// on the palm link: 6 per finger every 0.025 m to the tip at 0.15 m, 0.014 m in radius round the
/// phalanx's mid-line (0.022 m from its back to the pad face). They cover the phalanx's thickness,
/// not its 0.064 m height: enough against the sides of upright goods, which is what they guard.
constexpr int kSpheresPerFinger = 6;
constexpr double kFingerReach = 0.3;  // m: goods farther from the target than this stay clear of the open fingers
constexpr double kFingerSphereRadius = 0.014;
constexpr double kFingerSphereStep = 0.025;

inline std::array<control::LinkSphere, 2 * kSpheresPerFinger> open_finger_spheres(const gripper::FingerGeometry& finger,
                                                                                  int palm_link) {
  std::array<control::LinkSphere, 2 * kSpheresPerFinger> spheres;
  for (int i = 0; i < kSpheresPerFinger; ++i) {
    const double along = finger.finger_length_m - 0.01 - kFingerSphereStep * (kSpheresPerFinger - 1 - i);
    for (int side = 0; side < 2; ++side) {
      const double sign = side == 0 ? 1.0 : -1.0;
      spheres[static_cast<std::size_t>(2 * i + side)] = {
          .link = palm_link,
          .center_link = Eigen::Vector3d(finger.pivot_x_m + 0.003, sign * (finger.pivot_y_m + along), 0.0),
          .radius = kFingerSphereRadius};
    }
  }
  return spheres;
}

inline Capsule upright_capsule(const Eigen::Vector3d& base, double height, double radius) {
  return {.a = base, .b = base + Eigen::Vector3d(0.0, 0.0, height), .radius = radius};
}

inline std::string point_text(const Eigen::Vector3d& p) { return fmt::format("({:.3f}, {:.3f}, {:.3f})", p.x(), p.y(), p.z()); }

}  // namespace apple::mission::detail
