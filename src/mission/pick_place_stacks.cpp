// PickPlaceMission: the controller's stack for each phase (docs/mission.md, "State machine").

#include "apple/mission/pick_place.hpp"

#include <algorithm>

#include "apple/control/task_library.hpp"
#include "pick_place_shapes.hpp"

namespace apple::mission {

using detail::kGuardedCapsules;
using detail::kArmCapsulesNearHeldObject;
using detail::kFingerReach;
using detail::open_finger_spheres;
using detail::upright_capsule;
using control::LinkAxis;
using control::LinkPoint;
using control::ModelCapsule;

void PickPlaceMission::add_safety(bool with_storage_goods, bool with_open_fingers) {
  const SafetyConfig& s = config_.safety;
  const control::TaskDynamics obstacle{.gain = s.obstacle_gain};
  controller_.add(std::make_unique<control::JointPositionLimits>(s.joint_limit_margin_rad), 0);
  controller_.add(std::make_unique<control::JointVelocityLimits>(s.velocity_scale), 0);
  const Plane floor = Plane::through(Eigen::Vector3d(0.0, 0.0, s.floor_z_m), Eigen::Vector3d::UnitZ());
  const Plane truck = Plane::through(Eigen::Vector3d(s.truck_front_x_m, 0.0, 0.0), -Eigen::Vector3d::UnitX());
  for (int capsule : kGuardedCapsules) {
    controller_.add(std::make_unique<control::ObstacleDistance>(ModelCapsule{capsule}, floor, s.floor_margin_m), 0, obstacle);
    controller_.add(std::make_unique<control::ObstacleDistance>(ModelCapsule{capsule}, truck, s.truck_margin_m), 0, obstacle);
    if (with_storage_goods) {
      for (const Capsule& goods : storage_goods_) {
        controller_.add(std::make_unique<control::ObstacleDistance>(ModelCapsule{capsule}, goods, s.goods_margin_m), 0, obstacle);
      }
      for (const Sphere& lying : lying_goods_) {
        controller_.add(std::make_unique<control::ObstacleDistance>(ModelCapsule{capsule}, lying, s.goods_margin_m), 0, obstacle);
      }
    }
    for (std::size_t i = 0; i < slots_.size(); ++i) {
      if (!slot_filled_[i]) continue;
      const Capsule placed = upright_capsule(slots_[i], s.placed_height_m, s.placed_radius_m);
      controller_.add(std::make_unique<control::ObstacleDistance>(ModelCapsule{capsule}, placed, s.goods_margin_m), 0, obstacle);
    }
  }
  // The fingers are not in the capsule model: spheres along the open fingers keep them off the
  // neighbours of the target.
  if (!with_open_fingers) return;
  for (const control::LinkSphere& sphere : open_finger_spheres(config_.finger, palm_link_)) {
    for (const Capsule& neighbour : neighbour_capsules_) {
      controller_.add(std::make_unique<control::ObstacleDistance>(sphere, neighbour, s.finger_margin_m), 0, obstacle);
    }
  }
}

void PickPlaceMission::add_open_fingers_near_placed(const Eigen::Vector3d& p_palm) {
  const SafetyConfig& s = config_.safety;
  for (std::size_t i = 0; i < slots_.size(); ++i) {
    if (!slot_filled_[i] || (slots_[i] - p_palm).head<2>().norm() > kFingerReach + 0.2) continue;
    const Capsule placed = upright_capsule(slots_[i], s.placed_height_m, s.placed_radius_m);
    for (const control::LinkSphere& sphere : open_finger_spheres(config_.finger, palm_link_)) {
      controller_.add(std::make_unique<control::ObstacleDistance>(sphere, placed, s.finger_margin_m), 0, {.gain = s.obstacle_gain});
    }
  }
}

void PickPlaceMission::add_held_object() {
  // The held bottle as a capsule on the palm, from its estimated base along its axis: it must stay
  // off the arm's own links up to the forearm (the shoulder is what it met when swung over the
  // truck palm down), the placed bottles and the mast.
  const SafetyConfig& s = config_.safety;
  const control::TaskDynamics obstacle{.gain = s.obstacle_gain};
  const robot::LinkCapsule held{.link = palm_link_,
                                .a_link = object_base_in_palm_,
                                .b_link = object_base_in_palm_ + target_object_.height * object_axis_in_palm_,
                                .radius = target_object_.radius + 0.005};
  for (int capsule : kArmCapsulesNearHeldObject) {
    controller_.add(std::make_unique<control::CapsuleSeparation>(held, ModelCapsule{capsule}, s.goods_margin_m), 0, obstacle);
  }
  const Plane truck = Plane::through(Eigen::Vector3d(s.truck_front_x_m, 0.0, 0.0), -Eigen::Vector3d::UnitX());
  controller_.add(std::make_unique<control::ObstacleDistance>(held, truck, s.truck_margin_m), 0, obstacle);
  for (std::size_t i = 0; i < slots_.size(); ++i) {
    if (!slot_filled_[i]) continue;
    const Capsule placed = upright_capsule(slots_[i], s.placed_height_m, s.placed_radius_m);
    controller_.add(std::make_unique<control::ObstacleDistance>(held, placed, s.goods_margin_m), 0, obstacle);
  }
}

void PickPlaceMission::add_posture() {
  controller_.add(std::make_unique<control::Posture>(config_.motion.q_work), 3, {.gain = config_.motion.posture_gain});
}

void PickPlaceMission::build_stack(Phase phase, const MissionInput& input) {
  const MotionConfig& m = config_.motion;
  controller_.clear();
  // The storage goods matter wherever the arm may be near the storage pallet; the open fingers
  // from the first waypoint until they close (and on the way out of a failed attempt).
  const bool open_hand_near_goods = phase == Phase::kPreGrasp || phase == Phase::kApproach ||
                                    (phase == Phase::kRetreat && !holding_object_ && picks_.size() == placed_before_attempt_);
  add_safety(phase == Phase::kPreGrasp || phase == Phase::kApproach || phase == Phase::kGrasp ||
                 phase == Phase::kLift || phase == Phase::kSensing || phase == Phase::kRetreat,
             open_hand_near_goods);
  const Eigen::Isometry3d T = T_base_palm(input.arm.q);
  // Leaving the half pallet with the hand open (after a release): its fingers off the placed
  // bottles near the palm, which the sensing move would otherwise sweep over.
  if ((phase == Phase::kRetreat || phase == Phase::kSensing) && !holding_object_) add_open_fingers_near_placed(T.translation());
  const LinkPoint palm_origin{palm_link_, Eigen::Vector3d::Zero()};
  const control::TaskDynamics move{.gain = m.move_gain, .max_rate = m.move_max_rate};
  const control::TaskDynamics near_goods{.gain = m.near_goods_gain, .max_rate = m.near_goods_max_rate};
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  const auto add_move = [&](LinkPoint point, const Eigen::Vector3d& target, control::TaskDynamics dynamics) {
    move_point_ = point;
    move_target_ = target;
    controller_.add(std::make_unique<control::PointPosition>(point, target), 1, dynamics);
  };
  switch (phase) {
    case Phase::kSensing:
      controller_.add(std::make_unique<control::Posture>(m.q_sensing), 1, {.gain = m.sensing_gain, .max_rate = m.sensing_max_rate});
      return;
    case Phase::kPreGrasp: {
      // Orientation first (level 1), position below it (level 2): turning the palm level while it
      // travels otherwise runs the wrist into its joint limits. The open fingers are kept off the
      // goods by their spheres (level 0, add_safety) and off the target below.
      move_point_ = palm_origin;
      move_target_ = pre_grasp_;
      controller_.add(std::make_unique<control::PointPosition>(palm_origin, move_target_), 2, near_goods);
      const Line axis{interval_.object.base, interval_.object.axis};
      controller_.add(std::make_unique<control::AxisTowardsLine>(LinkAxis{palm_link_, palm_.approach_axis}, palm_origin, axis,
                                                                 interval_.approach_half_angle - config_.aim.inside_angle),
                      1, near_goods);
      controller_.add(std::make_unique<control::AxisInCone>(LinkAxis{palm_link_, palm_.vertical_axis}, interval_.object.axis,
                                                            interval_.vertical_half_angle - config_.aim.inside_angle),
                      1, near_goods);
      // The target itself keeps the gripper body (and so the open fingers) clear on the way.
      const Capsule target{.a = interval_.object.base,
                           .b = interval_.object.base + interval_.object.height * interval_.object.axis,
                           .radius = interval_.object.radius};
      controller_.add(std::make_unique<control::ObstacleDistance>(ModelCapsule{kGuardedCapsules.back()}, target,
                                                                  config_.target.pre_grasp_clearance_m),
                      0, {.gain = config_.safety.obstacle_gain});
      const Capsule target_capsule = upright_capsule(target_object_.base, target_object_.height, target_object_.radius);
      for (const control::LinkSphere& sphere : open_finger_spheres(config_.finger, palm_link_)) {
        controller_.add(std::make_unique<control::ObstacleDistance>(sphere, target_capsule, config_.target.pre_grasp_clearance_m), 0,
                        {.gain = config_.safety.obstacle_gain});
      }
      break;
    }
    case Phase::kApproach:
    case Phase::kGrasp:
      (void)grasp::add_tasks(controller_, interval_, palm_, 1, {.gain = m.interval_gain, .max_rate = m.interval_max_rate}, config_.aim);
      break;
    case Phase::kLift:
      add_held_object();
      add_move(palm_origin, T.translation() + m.lift_height_m * up, near_goods);
      controller_.add(std::make_unique<control::AxisInCone>(LinkAxis{palm_link_, object_axis_in_palm_}, up, 0.04), 1, near_goods);
      break;
    case Phase::kTransfer:
      add_held_object();
      add_move(LinkPoint{palm_link_, object_base_in_palm_}, slots_[slot_] + m.transfer_clearance_m * up, move);
      controller_.add(std::make_unique<control::AxisInCone>(LinkAxis{palm_link_, object_axis_in_palm_}, up, 0.04), 1, move);
      break;
    case Phase::kPlace:
    case Phase::kRelease: {
      add_held_object();
      grasp::PlacementInterval placement{.slot = slots_[slot_],
                                         .object_base_in_palm = object_base_in_palm_,
                                         .object_axis_in_palm = object_axis_in_palm_};
      (void)grasp::add_tasks(controller_, placement, palm_, 1, {.gain = m.place_gain, .max_rate = m.place_max_rate}, config_.place_aim);
      break;
    }
    case Phase::kRetreat:
      add_move(palm_origin, retreat_target_, move);
      controller_.add(std::make_unique<control::AxisInCone>(LinkAxis{palm_link_, Eigen::Vector3d::UnitZ()}, up, 0.1), 1, move);
      break;
    case Phase::kCapture:
    case Phase::kDone:
      return;
  }
  add_posture();
}

}  // namespace apple::mission
