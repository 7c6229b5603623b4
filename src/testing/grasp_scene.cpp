#include "apple/testing/grasp_scene.hpp"

#include <algorithm>
#include <cmath>
#include <memory>

#include "apple/control/task_library.hpp"
#include "apple/core/distance.hpp"

namespace apple::testing {

GraspScene grasp_scene(const robot::Model& model, const catalog::Catalog& catalog) {
  const catalog::GoodsGeometry& bottle = catalog.goods_type("bottle");
  GraspScene scene;
  scene.bottle_base = Eigen::Vector3d(0.75, -1.0, catalog.pallet("eur").height_m);
  scene.bottle_radius = bottle.radius_m;
  scene.bottle_height = bottle.height_m;
  scene.guarded_capsules = robot::capsules_on_links(model, catalog.capsule_group("guarded").links);
  scene.inner_radius = 3.0 * scene.bottle_radius / std::sqrt(2.0) + 0.07;
  scene.outer_radius = scene.inner_radius + 0.04;
  scene.plane_low = scene.bottle_base.z() + 0.3 * scene.bottle_height;
  scene.plane_high = scene.bottle_base.z() + 0.7 * scene.bottle_height;
  scene.neighbour = {.a = scene.bottle_base + Eigen::Vector3d(0.0, -0.16, 0.0),
                     .b = scene.bottle_base + Eigen::Vector3d(0.0, -0.16, scene.bottle_height),
                     .radius = scene.bottle_radius};
  scene.pallet_top = Plane::through(scene.bottle_base, Eigen::Vector3d::UnitZ());
  scene.q_nominal = (JointVector(7) << -0.375, 1.12, -2.42, -1.17, -1.49, 1.83, -1.36).finished();
  return scene;
}

void add_scene_safety(control::ArmController& controller, const GraspScene& scene, int level) {
  controller.add(std::make_unique<control::JointPositionLimits>(), level);
  controller.add(std::make_unique<control::JointVelocityLimits>(), level);
  for (int capsule : scene.guarded_capsules) {
    controller.add(std::make_unique<control::ObstacleDistance>(control::ModelCapsule{capsule}, scene.neighbour, scene.obstacle_margin),
                   level, control::TaskDynamics{.gain = 20.0});
    controller.add(std::make_unique<control::ObstacleDistance>(control::ModelCapsule{capsule}, scene.pallet_top, scene.obstacle_margin),
                   level, control::TaskDynamics{.gain = 20.0});
  }
}

void add_scene_interval(control::ArmController& controller, const GraspScene& scene, int palm, int level) {
  const control::LinkPoint origin{palm, Eigen::Vector3d::Zero()};
  const control::TaskDynamics dynamics{.gain = 2.0, .max_rate = 1.0};
  const Cylinder axis{.base = scene.bottle_base, .axis = Eigen::Vector3d::UnitZ(), .radius = 0.0, .height = scene.bottle_height};
  Cylinder inner = axis, outer = axis;
  inner.radius = scene.inner_radius + scene.aim_inside;
  outer.radius = scene.outer_radius - scene.aim_inside;
  controller.add(std::make_unique<control::PointCylinder>(origin, inner, control::CylinderRelation::kOutside), level, dynamics);
  controller.add(std::make_unique<control::PointCylinder>(origin, outer, control::CylinderRelation::kInside), level, dynamics);
  controller.add(std::make_unique<control::PointBetweenPlanes>(origin, Eigen::Vector3d::UnitZ(), scene.plane_low + scene.aim_inside,
                                                      scene.plane_high - scene.aim_inside),
                 level, dynamics);
  controller.add(std::make_unique<control::AxisTowardsLine>(control::LinkAxis{palm, Eigen::Vector3d::UnitX()}, origin,
                                                   Line{scene.bottle_base, Eigen::Vector3d::UnitZ()},
                                                   scene.cone_half_angle - scene.aim_inside_angle),
                 level, dynamics);
  controller.add(std::make_unique<control::AxisInCone>(control::LinkAxis{palm, Eigen::Vector3d::UnitZ()}, Eigen::Vector3d::UnitZ(),
                                              scene.cone_half_angle - scene.aim_inside_angle),
                 level, dynamics);
}

double closest_obstacle(const robot::Model& model, const robot::KinematicsData& data, const GraspScene& scene) {
  double closest = INFINITY;
  for (int capsule : scene.guarded_capsules) {
    const Capsule c = robot::capsule_in_root(model, data, capsule);
    closest = std::min({closest, distance(c, scene.neighbour).value, distance(c, scene.pallet_top).value});
  }
  return closest;
}

JointVector random_start(const robot::Model& model, const GraspScene& scene, std::mt19937& rng) {
  robot::KinematicsData data(model);
  while (true) {
    JointVector q = scene.q_nominal;
    for (int j = 0; j < model.dof(); ++j) {
      q[j] = std::clamp(q[j] + std::uniform_real_distribution<double>(-0.5, 0.5)(rng), model.limits(j).lower + 0.06,
                        model.limits(j).upper - 0.06);
    }
    robot::forward_kinematics(model, q, data);
    if (closest_obstacle(model, data, scene) >= scene.obstacle_margin + 0.01) return q;
  }
}

}  // namespace apple::testing
