#include "apple/mission/pick_place.hpp"

#include <fmt/core.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "apple/control/task_library.hpp"

namespace apple::mission {
namespace {

using control::LinkAxis;
using control::LinkPoint;
using control::ModelCapsule;

/// Link capsules that can reach goods and the truck: links 3 to 7 and the gripper body.
constexpr std::array<int, 6> kGuardedCapsules = {3, 4, 5, 6, 7, 8};
/// Link capsules a held object can meet: the base to the forearm (links 0 to 5); the wrist and
/// gripper body hold it.
constexpr std::array<int, 6> kArmCapsulesNearHeldObject = {0, 1, 2, 3, 4, 5};

// The pads give under the holding current: the held bottle sits 0.005 m deeper into them than
// rigid geometry says (measured in simulation at 1200 mA, mission_sim_pick_test).
constexpr double kPadCompression = 0.005;

/// Spheres along the fully open fingers (0 rad: straight out along the palm's ±y from the pivots),
/// on the palm link: 6 per finger every 0.025 m to the tip at 0.15 m, 0.014 m in radius round the
/// phalanx's mid-line (0.022 m from its back to the pad face). They cover the phalanx's thickness,
/// not its 0.064 m height: enough against the sides of upright goods, which is what they guard.
constexpr int kSpheresPerFinger = 6;
constexpr double kFingerReach = 0.3;  // m: goods farther from the target than this stay clear of the open fingers
constexpr double kFingerSphereRadius = 0.014;
constexpr double kFingerSphereStep = 0.025;

std::array<control::LinkSphere, 2 * kSpheresPerFinger> open_finger_spheres(const gripper::FingerGeometry& finger, int palm_link) {
  std::array<control::LinkSphere, 2 * kSpheresPerFinger> spheres;
  for (int i = 0; i < kSpheresPerFinger; ++i) {
    const double along = finger.finger_length_m - 0.01 - kFingerSphereStep * (kSpheresPerFinger - 1 - i);
    for (int side = 0; side < 2; ++side) {
      const double sign = side == 0 ? 1.0 : -1.0;
      spheres[static_cast<std::size_t>(2 * i + side)] = {
          .link = palm_link, .center_link = Eigen::Vector3d(finger.pivot_x_m + 0.003, sign * (finger.pivot_y_m + along), 0.0), .radius = kFingerSphereRadius};
    }
  }
  return spheres;
}

Capsule upright_capsule(const Eigen::Vector3d& base, double height, double radius) {
  return {.a = base, .b = base + Eigen::Vector3d(0.0, 0.0, height), .radius = radius};
}

Reason reason_of(gripper::GraspFailure failure) {
  switch (failure) {
    case gripper::GraspFailure::kNothingInside: return Reason::kNothingInside;
    case gripper::GraspFailure::kSlipped: return Reason::kSlipped;
    case gripper::GraspFailure::kOverCurrent: return Reason::kOverCurrent;
    case gripper::GraspFailure::kTimeout: return Reason::kGripperTimeout;
    case gripper::GraspFailure::kBadState:
    case gripper::GraspFailure::kNone: return Reason::kDriverFault;
  }
  return Reason::kDriverFault;
}

std::string point_text(const Eigen::Vector3d& p) { return fmt::format("({:.3f}, {:.3f}, {:.3f})", p.x(), p.y(), p.z()); }

}  // namespace

const char* to_string(Phase phase) {
  switch (phase) {
    case Phase::kSensing: return "sensing";
    case Phase::kCapture: return "capture";
    case Phase::kPreGrasp: return "pre_grasp";
    case Phase::kApproach: return "approach";
    case Phase::kGrasp: return "grasp";
    case Phase::kLift: return "lift";
    case Phase::kTransfer: return "transfer";
    case Phase::kPlace: return "place";
    case Phase::kRelease: return "release";
    case Phase::kRetreat: return "retreat";
    case Phase::kDone: return "done";
  }
  return "unknown";
}

const char* to_string(DoneReason reason) {
  switch (reason) {
    case DoneReason::kNone: return "none";
    case DoneReason::kPicksReached: return "picks_reached";
    case DoneReason::kNothingPickable: return "nothing_pickable";
    case DoneReason::kTooManyFailures: return "too_many_failures";
    case DoneReason::kPatternFull: return "pattern_full";
  }
  return "unknown";
}

PickPlaceMission::PickPlaceMission(const robot::Model& model, const MissionConfig& config)
    : model_(model),
      config_(config),
      palm_link_(model.link_index("palm")),
      shoulder_link_(model.link_index("iiwa_link_2")),
      palm_{.link = palm_link_},
      controller_(model, {.period = config.motion.control_period_s}),
      kinematics_(model),
      executor_(config.gripper),
      qd_max_(model.velocity_limits()) {
  const MotionConfig& m = config_.motion;
  if (!(m.control_period_s > 0.0)) {
    throw std::invalid_argument(fmt::format("MissionConfig: control_period_s {} s must be positive", m.control_period_s));
  }
  if (m.q_sensing.size() != model.dof()) {
    throw std::invalid_argument(fmt::format("MissionConfig: q_sensing has {} values, the arm {} joints", m.q_sensing.size(), model.dof()));
  }
  for (int j = 0; j < model.dof(); ++j) {
    if (m.q_sensing[j] < model.limits(j).lower || m.q_sensing[j] > model.limits(j).upper) {
      throw std::invalid_argument(fmt::format("MissionConfig: q_sensing[{}] = {} rad is outside [{}, {}]", j, m.q_sensing[j],
                                              model.limits(j).lower, model.limits(j).upper));
    }
  }
  if (config_.pattern.rows < 1 || config_.pattern.columns < 1) {
    throw std::invalid_argument(fmt::format("MissionConfig: layer pattern {} x {} is empty", config_.pattern.rows, config_.pattern.columns));
  }
  robot::forward_kinematics(model, m.q_sensing, kinematics_);
  slots_ = layer_slots(config_.pattern, kinematics_.T_root_link[static_cast<std::size_t>(model.link_index("iiwa_link_0"))].translation());
  slot_filled_.assign(slots_.size(), false);
  out_.arm.qd = robot::JointVector::Zero(model.dof());
}

Eigen::Isometry3d PickPlaceMission::T_base_palm(const robot::JointVector& q) {
  robot::forward_kinematics(model_, q, kinematics_);
  return kinematics_.T_root_link[static_cast<std::size_t>(palm_link_)];
}

double PickPlaceMission::move_error(const robot::JointVector& q) {
  robot::forward_kinematics(model_, q, kinematics_);
  return (kinematics_.T_root_link[static_cast<std::size_t>(move_point_.link)] * move_point_.p_link - move_target_).norm();
}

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

void PickPlaceMission::enter(Phase phase, const MissionInput& input, std::string event) {
  phase_ = phase;
  phase_changed_ = true;
  phase_start_s_ = input.now_s;
  inside_since_s_ = -1.0;
  event_ = std::move(event);
  build_stack(phase, input);
}

void PickPlaceMission::fail_attempt(Reason reason, std::string text, const MissionInput& input) {
  ++attempts_;
  ++consecutive_failures_;
  failed_object_ = target_center_;
  failed_attempt_stack_ = controller_.stack_file();
  incidents_.push_back({.reason = reason, .text = text, .time_s = input.now_s, .object_in_base = target_center_, .skipped = false});
  if (attempts_ >= config_.max_attempts_per_object) {
    skipped_objects_.push_back(target_center_);
    incidents_.push_back({.reason = reason,
                          .text = fmt::format("given up after {} attempts", attempts_),
                          .time_s = input.now_s,
                          .object_in_base = target_center_,
                          .skipped = true});
  }
  holding_object_ = false;
  executor_.open();  // from failed (UT: zero current already) or holding: release and open
  // The object may still stand where it was: an obstacle on the way out (retreat, sensing).
  storage_goods_.push_back(upright_capsule(target_object_.base, target_object_.height, target_object_.radius + 0.005));
  const Eigen::Isometry3d T = T_base_palm(input.arm.q);
  retreat_target_ = T.translation() - config_.motion.retreat_back_m * T.linear().col(0) +
                    config_.motion.retreat_up_m * Eigen::Vector3d::UnitZ();
  enter(Phase::kRetreat, input, fmt::format("attempt failed: {} ({}); retreat and detect again", to_string(reason), text));
}

void PickPlaceMission::detect_and_choose(const MissionInput& input) {
  const perception::DepthFrame& frame = *input.frame;
  detection_ = perception::detect_objects(frame.cloud, frame.T_base_camera, config_.detector, detector_workspace_);
  out_.detected = true;

  // Knocked-over goods: skipped with their reason, and kept as obstacles.
  lying_goods_.clear();
  for (const perception::RejectedCluster& rejected : detection_.rejected) {
    // A lying bottle is elongated sideways (tilted), not round from above, or, seen along its
    // side, fits a huge circle (too wide).
    if (rejected.verdict == perception::ClusterVerdict::kTooLow) continue;
    lying_goods_.push_back({.center = rejected.mean, .radius = 0.5 * config_.safety.placed_height_m});
    const bool known = std::any_of(skipped_objects_.begin(), skipped_objects_.end(), [&](const Eigen::Vector3d& p) {
      return (p - rejected.mean).head<2>().norm() < 0.1;
    });
    if (!known) {
      skipped_objects_.push_back(rejected.mean);
      incidents_.push_back({.reason = Reason::kLying,
                            .text = fmt::format("cluster of {} points is {}", rejected.points, perception::to_string(rejected.verdict)),
                            .time_s = input.now_s,
                            .object_in_base = rejected.mean,
                            .skipped = true});
    }
  }
  if (detection_.status != perception::DetectionStatus::kFound) {
    done_reason_ = DoneReason::kNothingPickable;
    enter(Phase::kDone, input, fmt::format("detection: {}; nothing to pick", perception::to_string(detection_.status)));
    return;
  }
  robot::forward_kinematics(model_, input.arm.q, kinematics_);
  const Eigen::Vector3d shoulder = kinematics_.T_root_link[static_cast<std::size_t>(shoulder_link_)].translation();
  const std::vector<Candidate> candidates =
      rank_targets(detection_.cylinders, shoulder, skipped_objects_, config_.interval, config_.finger, config_.target);
  for (const Candidate& c : candidates) {
    // Blocked and facing-away objects may become pickable once their neighbours are gone: not
    // skipped for good, only counted in the event.
    if (c.reason == Reason::kNone || c.reason == Reason::kBlocked || c.reason == Reason::kFacingAway) continue;
    const Eigen::Vector3d& p = detection_.cylinders[static_cast<std::size_t>(c.index)].center;
    skipped_objects_.push_back(p);
    incidents_.push_back({.reason = c.reason, .text = c.text, .time_s = input.now_s, .object_in_base = p, .skipped = true});
  }
  // The first pickable candidate whose whole cycle (pre-grasp to place) works out on the kinematics,
  // palm upright or, when that runs the wrist into its limits, upside down (the hand is symmetric
  // under a half turn about its approach axis).
  const Candidate* chosen = nullptr;
  bool upside_down = false;
  int no_approach = 0;
  std::vector<std::string> rehearsal(candidates.size());  // per candidate, where its rehearsed cycle stopped
  for (std::size_t k = 0; k < candidates.size(); ++k) {
    const Candidate& c = candidates[k];
    if (c.reason != Reason::kNone) break;
    for (const bool flip : {false, true}) {
      prepare_target(c, flip);
      const Phase failed = rehearse_cycle(input);
      if (failed == Phase::kDone) {
        chosen = &c;
        upside_down = flip;
        break;
      }
      rehearsal[k] += fmt::format("{}palm {} in {}", rehearsal[k].empty() ? "" : ", ", flip ? "upside down" : "upright", to_string(failed));
    }
    if (chosen != nullptr) break;
    ++no_approach;
  }
  if (chosen == nullptr) {
    // Say why each remaining object is left, once, so the summary explains the end.
    for (std::size_t k = 0; k < candidates.size(); ++k) {
      const Candidate& c = candidates[k];
      const Eigen::Vector3d& p = detection_.cylinders[static_cast<std::size_t>(c.index)].center;
      const Reason reason = c.reason == Reason::kNone ? Reason::kNoApproach : c.reason;
      if (reason != Reason::kBlocked && reason != Reason::kFacingAway && reason != Reason::kNoApproach) continue;
      incidents_.push_back({.reason = reason,
                            .text = reason == Reason::kNoApproach ? "the rehearsed cycle stopped: " + rehearsal[k] : c.text,
                            .time_s = input.now_s,
                            .object_in_base = p,
                            .skipped = true});
    }
    done_reason_ = DoneReason::kNothingPickable;
    enter(Phase::kDone, input,
          fmt::format("{} objects detected, none pickable ({} whose rehearsed cycle failed)", detection_.cylinders.size(), no_approach));
    return;
  }
  const perception::DetectedCylinder& cylinder = detection_.cylinders[static_cast<std::size_t>(chosen->index)];
  if (!failed_object_ || (*failed_object_ - cylinder.center).head<2>().norm() > config_.target.same_object_m) attempts_ = 0;
  placed_before_attempt_ = picks_.size();
  enter(Phase::kPreGrasp, input,
        fmt::format("{} objects detected; target at {} r {:.3f} m, approach from {:.0f} deg (sector +-{:.0f} deg), "
                    "palm {}, wrist reach {:.2f} m, attempt {}",
                    detection_.cylinders.size(), point_text(cylinder.center), cylinder.radius,
                    std::atan2(approach_.y(), approach_.x()) * 180.0 / M_PI, chosen->sector.half_angle * 180.0 / M_PI,
                    upside_down ? "upside down" : "upright", chosen->wrist_reach_m, attempts_ + 1));
}

void PickPlaceMission::prepare_target(const Candidate& candidate, bool upside_down) {
  const perception::DetectedCylinder& cylinder = detection_.cylinders[static_cast<std::size_t>(candidate.index)];
  target_center_ = cylinder.center;
  approach_ = candidate.approach;
  target_object_ = {.base = cylinder.center - 0.5 * cylinder.height * cylinder.axis,
                    .axis = cylinder.axis,
                    .radius = cylinder.radius,
                    .height = cylinder.height};
  // Upside down: the same cylinder described from its top, so the interval's vertical cone turns
  // the palm over.
  Cylinder object = target_object_;
  if (upside_down) {
    object.base = target_object_.base + target_object_.height * target_object_.axis;
    object.axis = -target_object_.axis;
  }
  grasp::CylinderIntervalConfig interval = config_.interval;
  interval.sector = candidate.sector;
  // λ₂ of the whole bottle surface (r²/2) from the circle fit, not of the points seen: a one-sided
  // view shrinks the spread, and with it the shell, until the open fingers cannot reach it.
  interval_ = grasp::make_cylinder_interval(object, 0.5 * cylinder.radius * cylinder.radius, interval);

  storage_goods_.clear();
  neighbour_capsules_.clear();
  for (std::size_t i = 0; i < detection_.cylinders.size(); ++i) {
    const perception::DetectedCylinder& other = detection_.cylinders[i];
    if (static_cast<int>(i) == candidate.index || (other.center - cylinder.center).head<2>().norm() > 2.0 * config_.target.neighbour_radius_m) {
      continue;
    }
    const Eigen::Vector3d other_base = other.center - 0.5 * other.height * other.axis;
    storage_goods_.push_back(upright_capsule(other_base, other.height, other.radius + 0.005));
    if ((other.center - cylinder.center).head<2>().norm() < kFingerReach) {
      neighbour_capsules_.push_back(upright_capsule(other_base, other.height, other.radius + 0.003));
    }
  }
  const double mid = 0.5 * (interval_.axial_low + interval_.axial_high);
  pre_grasp_ = interval_.object.base + mid * interval_.object.axis +
               (interval_.outer_radius + config_.target.pre_grasp_distance_m) * approach_;
}

Phase PickPlaceMission::rehearse_cycle(const MissionInput& input) {
  const MotionConfig& m = config_.motion;
  MissionInput rehearsal = input;
  robot::JointVector& q = rehearsal.arm.q;
  // Runs `phase`'s stack from q until `done(q)`, at most `timeout_s`.
  const auto run = [&](Phase phase, double timeout_s, const auto& done) {
    build_stack(phase, rehearsal);
    for (double t = 0.0; t < timeout_s; t += m.control_period_s) {
      const control::ArmTickResult& r = controller_.tick(q);
      if (r.status == control::TickStatus::kBadTask) return false;
      q += m.control_period_s * r.qdot.cwiseMax(-qd_max_).cwiseMin(qd_max_);
      controller_result_ = r;
      if (done()) return true;
    }
    return false;
  };
  const auto at_move_target = [&] { return move_error(q) < m.move_tolerance_m; };
  const bool at_pre_grasp = run(Phase::kPreGrasp, m.move_timeout_s, [&] {
    return move_error(q) < config_.target.waypoint_tolerance_m && controller_result_.level_violation.size() > 1 &&
           controller_result_.level_violation[1] < 1e-3;
  });
  if (!at_pre_grasp) return Phase::kPreGrasp;
  if (!run(Phase::kApproach, m.approach_timeout_s, [&] { return grasp::check(interval_, palm_, T_base_palm(q)).inside; })) {
    return Phase::kApproach;
  }
  // Held where it stands now relative to the palm (the pull-in draws it in by a centimetre or two).
  const Eigen::Isometry3d T_palm_base = T_base_palm(q).inverse();
  object_base_in_palm_ = T_palm_base * target_object_.base;
  object_base_in_palm_.y() = 0.0;
  object_axis_in_palm_ = T_palm_base.linear() * target_object_.axis;
  if (!run(Phase::kLift, m.move_timeout_s, at_move_target)) return Phase::kLift;
  // The free slots in the pattern's order (farthest from the arm first): the first one the held
  // object reaches.
  const robot::JointVector q_lifted = q;
  Phase first_failure = Phase::kDone;
  for (std::size_t slot = 0; slot < slots_.size(); ++slot) {
    if (slot_filled_[slot]) continue;
    slot_ = slot;
    q = q_lifted;
    const grasp::PlacementInterval placement{
        .slot = slots_[slot], .object_base_in_palm = object_base_in_palm_, .object_axis_in_palm = object_axis_in_palm_};
    Phase failed = Phase::kDone;
    if (!run(Phase::kTransfer, m.move_timeout_s, at_move_target)) {
      failed = Phase::kTransfer;
    } else if (!run(Phase::kPlace, m.move_timeout_s, [&] { return grasp::check(placement, palm_, T_base_palm(q)).inside; })) {
      failed = Phase::kPlace;
    }
    if (failed == Phase::kDone) return Phase::kDone;
    if (first_failure == Phase::kDone) first_failure = failed;
  }
  return first_failure;
}

void PickPlaceMission::run_controller(const robot::JointVector& q) {
  controller_result_ = controller_.tick(q);
  out_.controller_ticked = true;
  if (controller_result_.status == control::TickStatus::kBadTask) {
    out_.arm.qd.setZero();
    controller_fault_ = true;
    return;
  }
  out_.arm.qd = controller_result_.qdot.cwiseMax(-qd_max_).cwiseMin(qd_max_);
}

const MissionOutput& PickPlaceMission::tick(const MissionInput& input) {
  const MotionConfig& m = config_.motion;
  out_.request_frame = false;
  out_.detected = false;
  out_.controller_ticked = false;
  phase_changed_ = false;
  out_.arm.mode = robot::ArmCommandMode::kVelocity;
  out_.arm.qd.setZero(model_.dof());
  if (first_tick_) {
    first_tick_ = false;
    cycle_start_s_ = input.now_s;
    executor_.open();
    enter(Phase::kSensing, input, "to the sensing pose");
  }
  grasp_tick_ = executor_.tick(input.now_s, input.gripper);
  out_.gripper = grasp_tick_.command;
  if (grasp_tick_.phase == gripper::GraspPhase::kIdle) {
    // The executor relaxes the motor when idle; the mission holds the fingers open instead, so they
    // do not swing closed while the arm moves.
    out_.gripper = {.mode = gripper::OpeningMode::kPosition, .opening_current_mA = config_.gripper.opening_current_mA,
                    .opening_rad = 0.0, .belt_velocity_mm_s = {}};
  }
  const robot::JointVector& q = input.arm.q;
  const double elapsed = input.now_s - phase_start_s_;
  const bool gripper_failed = grasp_tick_.phase == gripper::GraspPhase::kFailed;

  switch (phase_) {
    case Phase::kSensing: {
      run_controller(q);
      const bool arrived = (q - m.q_sensing).cwiseAbs().maxCoeff() < m.sensing_tolerance_rad &&
                           input.arm.qd.cwiseAbs().maxCoeff() < m.settle_speed_rad_s;
      if (gripper_failed) executor_.open();
      if (arrived && grasp_tick_.phase == gripper::GraspPhase::kIdle) {
        enter(Phase::kCapture, input, "capture the palm depth frame");
      }
      break;
    }
    case Phase::kCapture:
      if (input.frame == nullptr) {
        out_.request_frame = true;
      } else {
        detect_and_choose(input);
      }
      break;
    case Phase::kPreGrasp:
      run_controller(q);
      // Oriented (level 1 met) and near the point (level 2): the interval takes it from there.
      if (move_error(q) < config_.target.waypoint_tolerance_m && controller_result_.level_violation.size() > 1 &&
          controller_result_.level_violation[1] < 1e-3) {
        enter(Phase::kApproach, input, "at the pre-grasp point; enter the grasp interval");
      } else if (elapsed > m.move_timeout_s) {
        fail_attempt(Reason::kMotionTimeout, fmt::format("pre-grasp not reached in {:.1f} s ({:.3f} m off)", elapsed, move_error(q)),
                     input);
      }
      break;
    case Phase::kApproach: {
      run_controller(q);
      const grasp::Membership inside = grasp::check(interval_, palm_, T_base_palm(q));
      if (inside.inside) {
        if (inside_since_s_ < 0.0) inside_since_s_ = input.now_s;
        if (input.now_s - inside_since_s_ >= m.inside_hold_s) {
          executor_.grasp();
          grasp_start_s_ = input.now_s;
          enter(Phase::kGrasp, input, "palm inside the grasp interval: smart grasp");
        }
      } else {
        inside_since_s_ = -1.0;
        if (elapsed > m.approach_timeout_s) {
          fail_attempt(Reason::kApproachTimeout, fmt::format("{} by {:.3f} after {:.1f} s", inside.worst, -inside.worst_margin, elapsed), input);
        }
      }
      break;
    }
    case Phase::kGrasp:
      run_controller(q);
      if (grasp_tick_.phase == gripper::GraspPhase::kHolding) {
        holding_s_ = input.now_s;
        holding_object_ = true;
        const Eigen::Isometry3d T_palm_base = T_base_palm(q).inverse();
        Eigen::Vector3d base = T_palm_base * target_object_.base;
        base.x() = gripper::held_axis_x(config_.finger, interval_.object.radius, input.gripper.opening_rad, kPadCompression);
        base.y() = 0.0;
        object_base_in_palm_ = base;
        object_axis_in_palm_ = T_palm_base.linear() * target_object_.axis;
        enter(Phase::kLift, input,
              fmt::format("holding after {:.2f} s ({}, belts {:.0f} mm); lift", input.now_s - grasp_start_s_,
                          grasp_tick_.enveloping ? "enveloping" : "pinch", grasp_tick_.belt_travel_mm));
      } else if (gripper_failed) {
        fail_attempt(reason_of(grasp_tick_.failure), fmt::format("grasp {}", gripper::to_string(grasp_tick_.failure)), input);
      }
      break;
    case Phase::kLift:
    case Phase::kTransfer:
    case Phase::kPlace: {
      run_controller(q);
      if (gripper_failed) {
        fail_attempt(reason_of(grasp_tick_.failure), fmt::format("{} during {}", gripper::to_string(grasp_tick_.failure), to_string(phase_)), input);
        break;
      }
      const Eigen::Isometry3d T = T_base_palm(q);
      bool reached = false;
      if (phase_ == Phase::kPlace) {
        const grasp::PlacementInterval placement{.slot = slots_[slot_],
                                                 .object_base_in_palm = object_base_in_palm_,
                                                 .object_axis_in_palm = object_axis_in_palm_};
        reached = grasp::check(placement, palm_, T).inside;
      } else {
        reached = move_error(q) < m.move_tolerance_m;
      }
      if (reached) {
        if (phase_ == Phase::kLift) {
          enter(Phase::kTransfer, input, fmt::format("lifted; transfer to slot {} at {}", slot_, point_text(slots_[slot_])));
        } else if (phase_ == Phase::kTransfer) {
          enter(Phase::kPlace, input, "over the slot; place");
        } else {
          executor_.release();
          enter(Phase::kRelease, input, "in the placement interval; release");
        }
      } else if (elapsed > m.move_timeout_s) {
        fail_attempt(Reason::kMotionTimeout, fmt::format("{} did not converge in {:.1f} s", to_string(phase_), elapsed), input);
      }
      break;
    }
    case Phase::kRelease:
      run_controller(q);
      if (grasp_tick_.phase == gripper::GraspPhase::kIdle) {
        holding_object_ = false;
        picks_.push_back({.start_s = cycle_start_s_,
                          .holding_s = holding_s_,
                          .end_s = 0.0,
                          .grasp_duration_s = holding_s_ - grasp_start_s_,
                          .attempts = attempts_ + 1,
                          .object_in_base = target_center_,
                          .slot_in_base = slots_[slot_],
                          .enveloping = grasp_tick_.enveloping});
        slot_filled_[slot_] = true;
        consecutive_failures_ = 0;
        attempts_ = 0;
        failed_object_.reset();
        const Eigen::Isometry3d T = T_base_palm(q);
        retreat_target_ = T.translation() - m.retreat_back_m * T.linear().col(0) + m.retreat_up_m * Eigen::Vector3d::UnitZ();
        enter(Phase::kRetreat, input, fmt::format("released on slot {}; retreat", slot_));
      } else if (gripper_failed) {
        fail_attempt(reason_of(grasp_tick_.failure), "release failed", input);
      }
      break;
    case Phase::kRetreat: {
      // After a failed attempt the fingers may still be round the object: open them before moving,
      // or the retreat drags it along.
      if (grasp_tick_.phase == gripper::GraspPhase::kOpening) {
        phase_start_s_ = input.now_s;
        break;
      }
      run_controller(q);
      const bool reached = move_error(q) < m.move_tolerance_m;
      if (gripper_failed) executor_.open();
      if (reached || elapsed > m.move_timeout_s) {
        if (!picks_.empty() && picks_.back().end_s == 0.0) picks_.back().end_s = input.now_s;
        if (static_cast<int>(picks_.size()) >= config_.picks) {
          done_reason_ = DoneReason::kPicksReached;
          enter(Phase::kDone, input, fmt::format("{} picks placed", picks_.size()));
        } else if (std::all_of(slot_filled_.begin(), slot_filled_.end(), [](bool filled) { return filled; })) {
          done_reason_ = DoneReason::kPatternFull;
          enter(Phase::kDone, input, "every slot of the layer is used");
        } else if (consecutive_failures_ >= config_.max_consecutive_failures) {
          done_reason_ = DoneReason::kTooManyFailures;
          enter(Phase::kDone, input, fmt::format("{} failed attempts in a row", consecutive_failures_));
        } else {
          if (consecutive_failures_ == 0) cycle_start_s_ = input.now_s;
          enter(Phase::kSensing, input, "to the sensing pose");
        }
      }
      break;
    }
    case Phase::kDone:
      if (gripper_failed) executor_.open();
      break;
  }
  if (controller_fault_) {
    controller_fault_ = false;
    if (phase_ != Phase::kDone) {
      fail_attempt(Reason::kControllerFault, fmt::format("bad task '{}'", controller_.name(controller_result_.bad_task)), input);
    }
  }
  out_.phase_changed = phase_changed_;
  return out_;
}

}  // namespace apple::mission
