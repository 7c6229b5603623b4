// PickPlaceMission: detection, target choice and the kinematic rehearsal of a cycle.

#include "apple/mission/pick_place.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>

#include "apple/control/task_library.hpp"
#include "pick_place_shapes.hpp"

namespace apple::mission {

using detail::kFingerReach;
using detail::upright_capsule;
using detail::point_text;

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
  upside_down_ = upside_down;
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
  // Low on the object (above the interval's lower plane, whichever way up the palm is): a finger
  // that reaches the bottle first pushes it there with less leverage to tip it.
  const double low_plane_m = (upside_down ? 1.0 - interval.high_fraction : interval.low_fraction) * target_object_.height;
  pre_grasp_ = target_object_.base + (low_plane_m + config_.target.grasp_above_low_plane_m) * target_object_.axis +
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

}  // namespace apple::mission
