#include "apple/skills/pick_recipes.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <memory>

#include "apple/gripper/finger_geometry.hpp"
#include "apple/robot/model.hpp"

namespace apple::skills {

using control::LinkAxis;
using control::LinkPoint;
using control::ModelCapsule;
using control::TaskDynamics;

namespace {

TaskDynamics obstacle_dynamics(const SafetyConfig& s) { return {.gain = s.obstacle_gain}; }
TaskDynamics move_dynamics(const MotionConfig& m) { return {.gain = m.move_gain, .max_rate = m.move_max_rate}; }
TaskDynamics near_goods_dynamics(const MotionConfig& m) { return {.gain = m.near_goods_gain, .max_rate = m.near_goods_max_rate}; }

void add_obstacle(control::TaskStack& stack, const control::RobotPrimitive& robot, const control::Obstacle& obstacle, double margin,
                  const SafetyConfig& s) {
  stack.add(std::make_unique<control::ObstacleDistance>(robot, obstacle, margin), 0, obstacle_dynamics(s));
}

void add_posture(control::TaskStack& stack, const MotionConfig& m) {
  stack.add(std::make_unique<control::Posture>(m.q_work), 3, {.gain = m.posture_gain});
}

/// The open fingers' spheres off the placed goods near the palm: leaving the layer with the hand
/// open (after a release), the sensing move would otherwise sweep one over.
void add_open_fingers_near_placed(control::TaskStack& stack, const PhaseContext& c) {
  const Eigen::Vector3d p_palm = c.T_base_palm.translation();
  for (const Capsule& placed : c.scene.placed) {
    if ((placed.a - p_palm).head<2>().norm() > c.geometry.finger_reach_m + 0.2) continue;
    for (const control::LinkSphere& sphere : c.geometry.open_fingers) add_obstacle(stack, sphere, placed, c.config.safety.finger_margin_m, c.config.safety);
  }
}

/// The fingers as the hand holds them near the target: fully open, or at the target's pre-shape
/// (entering the interval, and retreating after a failed attempt); and how far their spheres keep
/// off the neighbours.
struct ApproachFingers {
  std::vector<control::LinkSphere> spheres;
  double neighbour_margin_m = 0.0;
};

ApproachFingers approach_fingers(const PhaseContext& c, bool pre_shaped) {
  if (!pre_shaped || c.target == nullptr || !c.target->hand.pre_shaped()) return {c.geometry.open_fingers, c.config.safety.finger_margin_m};
  return {finger_spheres(c.geometry, c.target->hand.pre_shape_rad), c.config.safety.pre_shaped_finger_margin_m};
}

const PickTarget& target_of(const PhaseContext& c, PickPhase phase) {
  if (c.target == nullptr) throw std::logic_error(fmt::format("pick recipe: phase {} needs a target", to_string(phase)));
  return *c.target;
}

const HeldObject& held_of(const PhaseContext& c, PickPhase phase) {
  if (c.held == nullptr) throw std::logic_error(fmt::format("pick recipe: phase {} needs a held object", to_string(phase)));
  return *c.held;
}

const Eigen::Vector3d& slot_of(const PhaseContext& c, PickPhase phase) {
  if (!c.slot) throw std::logic_error(fmt::format("pick recipe: phase {} needs a slot", to_string(phase)));
  return *c.slot;
}

}  // namespace

std::vector<control::LinkSphere> finger_spheres(const PickGeometry& geometry, double opening_rad) {
  const catalog::OpenFingerSpheres& spheres = geometry.finger_spheres;
  const catalog::FingerGeometry& finger = geometry.fingers;
  const bool open = opening_rad <= 0.0;
  // Pre-shaped: centred on the finger body's mid-line, as thick as it.
  const double forward = open ? spheres.forward_m : 0.5 * (finger.pad_offset_m - finger.back_offset_m);
  const double radius = open ? spheres.radius_m : 0.5 * (finger.pad_offset_m + finger.back_offset_m);
  std::vector<control::LinkSphere> out;
  for (int i = 0; i < spheres.per_finger; ++i) {
    const double along = finger.finger_length_m - spheres.tip_inset_m - spheres.step_m * (spheres.per_finger - 1 - i);
    for (const double side : {1.0, -1.0}) {
      const gripper::FingerLine line = gripper::finger_line(finger, std::sin(opening_rad), std::cos(opening_rad), side);
      const Eigen::Vector2d c = line.pivot + along * line.along + forward * line.pad_normal;
      out.push_back({.link = geometry.palm.link, .center_link = Eigen::Vector3d(c.x(), c.y(), 0.0), .radius = radius});
    }
  }
  return out;
}

Capsule upright_capsule(const Eigen::Vector3d& base, double height, double radius) {
  return {.a = base, .b = base + Eigen::Vector3d(0.0, 0.0, height), .radius = radius};
}

PickScene scene_around(std::span<const perception::DetectedCylinder> cylinders, int index, std::span<const Sphere> lying,
                       const PickPlaceConfig& config, double finger_reach_m) {
  PickScene scene{.storage_goods = {}, .lying_goods = {lying.begin(), lying.end()}, .neighbours = {}, .placed = {}};
  const Eigen::Vector3d& center = cylinders[static_cast<std::size_t>(index)].center;
  for (std::size_t i = 0; i < cylinders.size(); ++i) {
    const perception::DetectedCylinder& other = cylinders[i];
    const double distance = (other.center - center).head<2>().norm();
    if (static_cast<int>(i) == index || distance > 2.0 * config.target.neighbour_radius_m) continue;
    const Cylinder good = other.cylinder();
    scene.storage_goods.push_back(upright_capsule(good.base, good.height, good.radius + config.safety.goods_inflation_m));
    if (distance < finger_reach_m) {
      scene.neighbours.push_back(upright_capsule(good.base, good.height, good.radius + config.safety.neighbour_inflation_m));
    }
  }
  return scene;
}

const char* to_string(PickPhase phase) {
  switch (phase) {
    case PickPhase::kSensing: return "sensing";
    case PickPhase::kCapture: return "capture";
    case PickPhase::kPreGrasp: return "pre_grasp";
    case PickPhase::kApproach: return "approach";
    case PickPhase::kGrasp: return "grasp";
    case PickPhase::kLift: return "lift";
    case PickPhase::kTransfer: return "transfer";
    case PickPhase::kPlace: return "place";
    case PickPhase::kRelease: return "release";
    case PickPhase::kRetreat: return "retreat";
    case PickPhase::kDone: return "done";
  }
  return "unknown";
}

PickGeometry resolve_pick_geometry(const robot::Model& model, const catalog::Catalog& catalog, const PickPlaceConfig& config) {
  const catalog::GripperGeometry& gripper = catalog.gripper;
  PickGeometry g;
  g.palm = {.link = model.link_index(gripper.palm_link)};
  g.shoulder_link = model.link_index(catalog.arm.shoulder_link);
  g.arm_base_link = model.link_index(catalog.arm.base_link);
  g.guarded_capsules = robot::capsules_on_links(model, catalog.capsule_group("guarded").links);
  g.near_held_object = robot::capsules_on_links(model, catalog.capsule_group("near_held_object").links);
  const std::vector<int> body = robot::capsules_on_links(model, catalog.capsule_group("gripper_body").links);
  if (body.size() != 1) {
    throw robot::ModelError(fmt::format("{}: capsule group 'gripper_body' has {} capsules, expected 1", model.name(), body.size()));
  }
  g.gripper_capsule = body.front();
  g.fingers = gripper.fingers;
  g.finger_spheres = gripper.open_finger_spheres;
  g.finger_reach_m = 2.0 * gripper.fingers.finger_length_m;
  g.open_fingers = finger_spheres(g, 0.0);
  const double storage_deck = catalog.pallet(config.safety.storage_pallet).height_m;
  const double layer_deck = catalog.deck_top_on_forks(catalog.pallet(config.pattern.pallet));
  g.deck = Plane::through(Eigen::Vector3d(0.0, 0.0, std::max(storage_deck, layer_deck)), Eigen::Vector3d::UnitZ());
  g.mast = Plane::through(Eigen::Vector3d(catalog.truck.mast_front_x_m, 0.0, 0.0), -Eigen::Vector3d::UnitX());
  return g;
}

PickTarget make_pick_target(const Cylinder& object, const Eigen::Vector3d& center, const Eigen::Vector3d& approach,
                            const grasp::Sector& sector, const HandShape& hand, bool upside_down, const PickPlaceConfig& config) {
  PickTarget t{.center = center, .object = object, .approach = approach, .upside_down = upside_down, .hand = hand, .interval = {},
               .pre_grasp = {}};
  // Upside down: the same cylinder described from its top, so the interval's vertical cone turns
  // the palm over.
  Cylinder described = object;
  if (upside_down) {
    described.base = object.base + object.height * object.axis;
    described.axis = -object.axis;
  }
  grasp::CylinderIntervalConfig interval = config.interval;
  interval.sector = sector;
  if (hand.pre_shaped()) {  // its own band: the inner radius is the clearance alone
    interval.sigma_factor = 0.0;
    interval.clearance = hand.palm_inner_m;
    interval.shell_width = hand.palm_outer_m - hand.palm_inner_m;
    interval.approach_half_angle = hand.approach_half_angle_rad;
  }
  t.interval = grasp::make_cylinder_interval(described, 0.5 * object.radius * object.radius, interval);
  // Low on the object (above the interval's lower plane, whichever way up the palm is): a finger
  // that reaches the bottle first pushes it there with less leverage to tip it.
  const double low_plane_m = (upside_down ? 1.0 - interval.high_fraction : interval.low_fraction) * object.height;
  const double pre_grasp_palm_m = hand.pre_shaped() ? hand.pre_grasp_palm_m : t.interval.outer_radius + config.target.pre_grasp_distance_m;
  t.pre_grasp = object.base + (low_plane_m + config.target.grasp_above_low_plane_m) * object.axis + pre_grasp_palm_m * approach;
  return t;
}

control::TaskStack safety_tasks(const PhaseContext& c, bool near_storage, bool open_fingers, bool pre_shaped) {
  const SafetyConfig& s = c.config.safety;
  control::TaskStack stack;
  stack.add(std::make_unique<control::JointPositionLimits>(s.joint_limit_margin_rad), 0);
  stack.add(std::make_unique<control::JointVelocityLimits>(s.velocity_scale), 0);
  for (const int capsule : c.geometry.guarded_capsules) {
    add_obstacle(stack, ModelCapsule{capsule}, c.geometry.deck, s.deck_margin_m, s);
    add_obstacle(stack, ModelCapsule{capsule}, c.geometry.mast, s.mast_margin_m, s);
    if (near_storage) {
      for (const Capsule& goods : c.scene.storage_goods) add_obstacle(stack, ModelCapsule{capsule}, goods, s.goods_margin_m, s);
      for (const Sphere& lying : c.scene.lying_goods) add_obstacle(stack, ModelCapsule{capsule}, lying, s.goods_margin_m, s);
    }
    for (const Capsule& placed : c.scene.placed) add_obstacle(stack, ModelCapsule{capsule}, placed, s.goods_margin_m, s);
  }
  if (open_fingers) {
    const ApproachFingers fingers = approach_fingers(c, pre_shaped);
    for (const control::LinkSphere& sphere : fingers.spheres) {
      for (const Capsule& neighbour : c.scene.neighbours) add_obstacle(stack, sphere, neighbour, fingers.neighbour_margin_m, s);
    }
  }
  return stack;
}

control::TaskStack held_object_tasks(const PhaseContext& c) {
  // The held object as a capsule on the palm, from its estimated base along its axis: it must stay
  // off the arm's own links up to the forearm (the shoulder is what it met when swung over the
  // truck palm down), the placed goods and the mast.
  const SafetyConfig& s = c.config.safety;
  const HeldObject& held = held_of(c, PickPhase::kLift);
  const robot::LinkCapsule capsule{.link = c.geometry.palm.link,
                                   .a_link = held.base_in_palm,
                                   .b_link = held.base_in_palm + held.height_m * held.axis_in_palm,
                                   .radius = held.radius_m + s.goods_inflation_m};
  control::TaskStack stack;
  for (const int link_capsule : c.geometry.near_held_object) {
    stack.add(std::make_unique<control::CapsuleSeparation>(capsule, ModelCapsule{link_capsule}, s.goods_margin_m), 0, obstacle_dynamics(s));
  }
  add_obstacle(stack, capsule, c.geometry.mast, s.mast_margin_m, s);
  for (const Capsule& placed : c.scene.placed) add_obstacle(stack, capsule, placed, s.goods_margin_m, s);
  return stack;
}

PhaseStack sensing_stack(const PhaseContext& c) {
  const MotionConfig& m = c.config.motion;
  PhaseStack p{.tasks = safety_tasks(c, true, false), .move = std::nullopt};
  add_open_fingers_near_placed(p.tasks, c);
  p.tasks.add(std::make_unique<control::Posture>(m.q_sensing), 1, {.gain = m.sensing_gain, .max_rate = m.sensing_max_rate});
  return p;
}

PhaseStack pre_grasp_stack(const PhaseContext& c) {
  // Orientation first (level 1), position below it (level 2): turning the palm level while it
  // travels otherwise runs the wrist into its joint limits. The open fingers are kept off the goods
  // by their spheres (level 0) and off the target below. A pre-shaped hand travels open too: its
  // fingers, reaching far ahead when pre-shaped, would otherwise meet the goods' tops on the way
  // down; it pre-shapes at the pre-grasp point, where the target choice checked the closing.
  const PickTarget& t = target_of(c, PickPhase::kPreGrasp);
  const MotionConfig& m = c.config.motion;
  const grasp::CylinderInterval& interval = t.interval;
  const int palm = c.geometry.palm.link;
  const LinkPoint origin{palm, Eigen::Vector3d::Zero()};
  PhaseStack p{.tasks = safety_tasks(c, true, true), .move = MoveGoal{.point = origin, .target = t.pre_grasp}};
  p.tasks.add(std::make_unique<control::PointPosition>(origin, t.pre_grasp), 2, near_goods_dynamics(m));
  p.tasks.add(std::make_unique<control::AxisTowardsLine>(LinkAxis{palm, c.geometry.palm.approach_axis}, origin,
                                                         Line{interval.object.base, interval.object.axis},
                                                         interval.approach_half_angle - c.config.aim.inside_angle),
              1, near_goods_dynamics(m));
  p.tasks.add(std::make_unique<control::AxisInCone>(LinkAxis{palm, c.geometry.palm.vertical_axis}, interval.object.axis,
                                                    interval.vertical_half_angle - c.config.aim.inside_angle),
              1, near_goods_dynamics(m));
  // The target itself keeps the gripper body and the open fingers clear on the way.
  const double clearance = c.config.target.pre_grasp_clearance_m;
  const Capsule target = upright_capsule(t.object.base, t.object.height, t.object.radius);
  add_obstacle(p.tasks, ModelCapsule{c.geometry.gripper_capsule}, target, clearance, c.config.safety);
  for (const control::LinkSphere& sphere : c.geometry.open_fingers) add_obstacle(p.tasks, sphere, target, clearance, c.config.safety);
  add_posture(p.tasks, m);
  return p;
}

namespace {

/// The grasp interval on level 1; the open fingers' spheres only while the hand is open.
PhaseStack interval_stack(const PhaseContext& c, PickPhase phase) {
  const PickTarget& t = target_of(c, phase);
  const MotionConfig& m = c.config.motion;
  PhaseStack p{.tasks = safety_tasks(c, true, phase == PickPhase::kApproach, true), .move = std::nullopt};
  p.tasks.append(grasp::interval_tasks(t.interval, c.geometry.palm, 1, {.gain = m.interval_gain, .max_rate = m.interval_max_rate},
                                       c.config.aim));
  add_posture(p.tasks, m);
  return p;
}

}  // namespace

PhaseStack approach_stack(const PhaseContext& c) { return interval_stack(c, PickPhase::kApproach); }
PhaseStack grasp_stack(const PhaseContext& c) { return interval_stack(c, PickPhase::kGrasp); }

PhaseStack lift_stack(const PhaseContext& c) {
  const HeldObject& held = held_of(c, PickPhase::kLift);
  const MotionConfig& m = c.config.motion;
  const int palm = c.geometry.palm.link;
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  const LinkPoint origin{palm, Eigen::Vector3d::Zero()};
  const Eigen::Vector3d target = c.T_base_palm.translation() + m.lift_height_m * up;
  PhaseStack p{.tasks = safety_tasks(c, true, false), .move = MoveGoal{.point = origin, .target = target}};
  p.tasks.append(held_object_tasks(c));
  p.tasks.add(std::make_unique<control::PointPosition>(origin, target), 1, near_goods_dynamics(m));
  p.tasks.add(std::make_unique<control::AxisInCone>(LinkAxis{palm, held.axis_in_palm}, up, 0.04), 1, near_goods_dynamics(m));
  add_posture(p.tasks, m);
  return p;
}

PhaseStack transfer_stack(const PhaseContext& c) {
  const HeldObject& held = held_of(c, PickPhase::kTransfer);
  const MotionConfig& m = c.config.motion;
  const int palm = c.geometry.palm.link;
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  const LinkPoint base{palm, held.base_in_palm};
  const Eigen::Vector3d target = slot_of(c, PickPhase::kTransfer) + m.transfer_clearance_m * up;
  PhaseStack p{.tasks = safety_tasks(c, false, false), .move = MoveGoal{.point = base, .target = target}};
  p.tasks.append(held_object_tasks(c));
  p.tasks.add(std::make_unique<control::PointPosition>(base, target), 1, move_dynamics(m));
  p.tasks.add(std::make_unique<control::AxisInCone>(LinkAxis{palm, held.axis_in_palm}, up, 0.04), 1, move_dynamics(m));
  add_posture(p.tasks, m);
  return p;
}

PhaseStack place_stack(const PhaseContext& c) {
  const MotionConfig& m = c.config.motion;
  PhaseStack p{.tasks = safety_tasks(c, false, false), .move = std::nullopt};
  p.tasks.append(held_object_tasks(c));
  p.tasks.append(grasp::interval_tasks(placement_interval(slot_of(c, PickPhase::kPlace), held_of(c, PickPhase::kPlace)), c.geometry.palm, 1,
                                       {.gain = m.place_gain, .max_rate = m.place_max_rate}, c.config.place_aim));
  add_posture(p.tasks, m);
  return p;
}

PhaseStack retreat_stack(const PhaseContext& c) {
  const MotionConfig& m = c.config.motion;
  const int palm = c.geometry.palm.link;
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  const LinkPoint origin{palm, Eigen::Vector3d::Zero()};
  const Eigen::Isometry3d& T = c.T_base_palm;
  const Eigen::Vector3d target = T.translation() - m.retreat_back_m * T.linear().col(0) + m.retreat_up_m * up;
  // After a failed attempt the open hand is still among the goods: its fingers stay off them.
  const bool hand_among_goods = c.held == nullptr && c.after_failure;
  PhaseStack p{.tasks = safety_tasks(c, true, hand_among_goods, true), .move = MoveGoal{.point = origin, .target = target}};
  if (c.held == nullptr) add_open_fingers_near_placed(p.tasks, c);
  p.tasks.add(std::make_unique<control::PointPosition>(origin, target), 1, move_dynamics(m));
  p.tasks.add(std::make_unique<control::AxisInCone>(LinkAxis{palm, Eigen::Vector3d::UnitZ()}, up, 0.1), 1, move_dynamics(m));
  add_posture(p.tasks, m);
  return p;
}

PhaseStack phase_stack(PickPhase phase, const PhaseContext& context) {
  switch (phase) {
    case PickPhase::kSensing: return sensing_stack(context);
    case PickPhase::kPreGrasp: return pre_grasp_stack(context);
    case PickPhase::kApproach: return approach_stack(context);
    case PickPhase::kGrasp: return grasp_stack(context);
    case PickPhase::kLift: return lift_stack(context);
    case PickPhase::kTransfer: return transfer_stack(context);
    case PickPhase::kPlace:
    case PickPhase::kRelease: return place_stack(context);
    case PickPhase::kRetreat: return retreat_stack(context);
    case PickPhase::kCapture:
    case PickPhase::kDone: break;
  }
  return {.tasks = safety_tasks(context, false, false), .move = std::nullopt};
}

grasp::PlacementInterval placement_interval(const Eigen::Vector3d& slot, const HeldObject& held) {
  return {.slot = slot, .object_base_in_palm = held.base_in_palm, .object_axis_in_palm = held.axis_in_palm};
}

HeldObject held_where_it_stands(const Cylinder& object, const Eigen::Isometry3d& T_base_palm) {
  const Eigen::Isometry3d T_palm_base = T_base_palm.inverse();
  HeldObject held{.base_in_palm = T_palm_base * object.base,
                  .axis_in_palm = T_palm_base.linear() * object.axis,
                  .radius_m = object.radius,
                  .height_m = object.height};
  held.base_in_palm.y() = 0.0;
  return held;
}

HeldObject held_in_hand(const Cylinder& object, const Eigen::Isometry3d& T_base_palm, const catalog::FingerGeometry& fingers,
                        double opening_rad) {
  // The pads give under the holding current: the held bottle sits 0.005 m deeper into them than
  // rigid geometry says (measured in simulation at 1200 mA, skills_sim_pick_test).
  constexpr double kPadCompression = 0.005;
  HeldObject held = held_where_it_stands(object, T_base_palm);
  held.base_in_palm.x() = gripper::held_axis_x(fingers, object.radius, opening_rad, kPadCompression);
  return held;
}

double move_error(const robot::KinematicsData& data, const MoveGoal& goal) {
  return (data.T_root_link[static_cast<std::size_t>(goal.point.link)] * goal.point.p_link - goal.target).norm();
}

bool pre_grasp_reached(const robot::KinematicsData& data, const MoveGoal& goal, const std::vector<double>& level_violation,
                       const PickTarget& target, const TargetConfig& config) {
  const double tolerance = target.hand.pre_shaped() ? config.pre_shaped_waypoint_tolerance_m : config.waypoint_tolerance_m;
  return move_error(data, goal) < tolerance && level_violation.size() > 1 && level_violation[1] < 1e-3;
}

}  // namespace apple::skills
