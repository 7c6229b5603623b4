#pragma once
// The closed-loop grasp scene shared by the controller's closed-loop test and the `grasp` case of
// `apple bench hqp`: a 0.5 l bottle (the catalogue's) on the storage pallet beside the truck, a
// neighbouring bottle as a capsule obstacle and the pallet top as a plane obstacle, all in the
// truck frame. Level 0 holds the joint limits and the obstacle distances, level 1 the demo's grasp
// interval of the bottle, level 2 (added by the caller) the posture.

#include <random>
#include <vector>

#include "apple/catalog/catalog.hpp"
#include "apple/control/arm_controller.hpp"
#include "apple/core/geometry.hpp"

namespace apple::testing {

struct GraspScene {
  Eigen::Vector3d bottle_base = Eigen::Vector3d::Zero();  // (0.75, -1.0) on the EUR pallet's deck
  double bottle_radius = 0.0;  // m, the catalogue's bottle
  double bottle_height = 0.0;  // m
  // The demo's interval: inner radius 3·sqrt(λ₂) + 0.07 m with λ₂ = r²/2 for points on the bottle's
  // surface, outer radius 0.04 m more, planes at 30 % and 70 % of the height, cones of 0.05 rad.
  double inner_radius = 0.0;  // m, set by grasp_scene()
  double outer_radius = 0.0;  // m
  double plane_low = 0.0;     // m, palm origin height
  double plane_high = 0.0;    // m
  double cone_half_angle = 0.05;  // rad
  // The controller aims this far inside the interval, so exponential convergence ends inside it.
  double aim_inside = 0.004;        // m
  double aim_inside_angle = 0.01;   // rad
  Capsule neighbour;
  Plane pallet_top;
  double obstacle_margin = 0.02;  // m
  /// The arm capsules that can reach the obstacles: the catalogue's `guarded` group.
  std::vector<int> guarded_capsules;
  /// A configuration with the palm inside the interval; random starts are drawn around it.
  JointVector q_nominal;
};

/// The scene for `model` (the APPLE arm) from the catalogue's bottle, EUR pallet and capsule groups.
[[nodiscard]] GraspScene grasp_scene(const robot::Model& model, const catalog::Catalog& catalog);

/// Level `level`: joint position and velocity limits, and every guarded capsule's distance to the
/// neighbour and to the pallet top.
void add_scene_safety(control::ArmController& controller, const GraspScene& scene, int level);

/// Level `level`: the grasp interval of the bottle for the palm origin of link `palm`.
void add_scene_interval(control::ArmController& controller, const GraspScene& scene, int palm, int level);

/// The smallest distance of a guarded capsule to an obstacle, at the kinematics in `data` (m).
[[nodiscard]] double closest_obstacle(const robot::Model& model, const robot::KinematicsData& data,
                                      const GraspScene& scene);

/// A start drawn from q_nominal ± 0.5 rad per joint, inside the limits and outside the limit task's
/// 0.05 rad margin, and at least 0.01 m clear of the obstacle margin (draws again otherwise).
[[nodiscard]] JointVector random_start(const robot::Model& model, const GraspScene& scene, std::mt19937& rng);

}  // namespace apple::testing
