#include "apple/skills/cycle_planner.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>

#include "text_internal.hpp"

namespace apple::skills {
namespace {

std::string hand_text(const HandShape& hand) {
  if (!hand.pre_shaped()) return "hand open";
  return fmt::format("hand pre-shaped to {:.0f} deg, palm {:.3f}-{:.3f} m from the axis{}", hand.pre_shape_rad * 180.0 / M_PI,
                     hand.palm_inner_m, hand.palm_outer_m, hand.fingertip ? ", fingertip grasp" : "");
}

}  // namespace

CyclePlanner::CyclePlanner(const robot::Model& model, const PickGeometry& geometry, const PickPlaceConfig& config)
    : model_(model),
      geometry_(geometry),
      config_(config),
      controller_(model, {.period = config.motion.control_period_s}),
      kinematics_(model),
      qd_max_(model.velocity_limits()) {}

template <typename Done>
bool CyclePlanner::run(PickPhase phase, const PhaseContext& context, double timeout_s, JointVector& q, std::optional<MoveGoal>& move,
                       Done done) {
  PhaseStack stack = phase_stack(phase, context);
  move = stack.move;
  controller_.load(std::move(stack.tasks));
  const double dt = config_.motion.control_period_s;
  for (double t = 0.0; t < timeout_s; t += dt) {
    const control::ArmTickResult& r = controller_.tick(q);
    if (r.status == control::TickStatus::kBadTask) return false;
    q += dt * r.qdot.cwiseMax(-qd_max_).cwiseMin(qd_max_);
    robot::forward_kinematics(model_, q, kinematics_);
    if (done(r)) return true;
  }
  return false;
}

PickPhase CyclePlanner::rehearse(const PlanRequest& request, const PickTarget& target, const PickScene& scene, std::size_t& slot) {
  const MotionConfig& m = config_.motion;
  JointVector q = request.q;
  std::optional<MoveGoal> move;
  const auto palm_pose = [&] {
    robot::forward_kinematics(model_, q, kinematics_);
    return kinematics_.T_root_link[static_cast<std::size_t>(geometry_.palm.link)];
  };
  PhaseContext context{.geometry = geometry_, .config = config_, .scene = scene, .target = &target, .held = nullptr,
                       .slot = std::nullopt, .T_base_palm = palm_pose(), .after_failure = false};
  const auto at_move_target = [&](const control::ArmTickResult&) { return move_error(kinematics_, *move) < m.move_tolerance_m; };
  if (!run(PickPhase::kPreGrasp, context, m.move_timeout_s, q, move,
           [&](const control::ArmTickResult& r) { return pre_grasp_reached(kinematics_, *move, r.level_violation, target, config_.target); })) {
    return PickPhase::kPreGrasp;
  }
  context.T_base_palm = palm_pose();
  const auto inside_interval = [&](const control::ArmTickResult&) {
    return grasp::check(target.interval, geometry_.palm, kinematics_.T_root_link[static_cast<std::size_t>(geometry_.palm.link)]).inside;
  };
  if (!run(PickPhase::kApproach, context, m.approach_timeout_s, q, move, inside_interval)) return PickPhase::kApproach;
  // Held where it stands now relative to the palm (the pull-in draws it in by a centimetre or two).
  context.T_base_palm = palm_pose();
  const HeldObject held = held_where_it_stands(target.object, context.T_base_palm);
  context.held = &held;
  if (!run(PickPhase::kLift, context, m.move_timeout_s, q, move, at_move_target)) return PickPhase::kLift;
  // The free slots in the pattern's order (farthest from the arm first): the first one the held
  // object reaches.
  const JointVector q_lifted = q;
  const Eigen::Isometry3d T_lifted = palm_pose();
  PickPhase first_failure = PickPhase::kDone;
  for (std::size_t s = 0; s < request.slots.size(); ++s) {
    if (request.slot_filled[s]) continue;
    q = q_lifted;
    context.T_base_palm = T_lifted;
    context.slot = request.slots[s];
    const grasp::PlacementInterval placement = placement_interval(request.slots[s], held);
    const auto placed = [&](const control::ArmTickResult&) {
      return grasp::check(placement, geometry_.palm, kinematics_.T_root_link[static_cast<std::size_t>(geometry_.palm.link)]).inside;
    };
    PickPhase failed = PickPhase::kDone;
    if (!run(PickPhase::kTransfer, context, m.move_timeout_s, q, move, at_move_target)) {
      failed = PickPhase::kTransfer;
    } else {
      context.T_base_palm = palm_pose();
      if (!run(PickPhase::kPlace, context, m.move_timeout_s, q, move, placed)) failed = PickPhase::kPlace;
    }
    if (failed == PickPhase::kDone) {
      slot = s;
      return PickPhase::kDone;
    }
    if (first_failure == PickPhase::kDone) first_failure = failed;
  }
  return first_failure;
}

void CyclePlanner::plan(const PlanRequest& request, const runtime::CancelToken& cancel, CyclePlan& plan) {
  plan.outcome = PlanOutcome::kNothingPickable;
  plan.incidents.clear();
  plan.new_skipped.clear();
  plan.event.clear();
  const interfaces::DepthFrame& frame = *request.frame;
  plan.detection = perception::detect_objects(frame.cloud, frame.T_base_camera, config_.detector, detector_workspace_);
  const perception::DetectionResult& detection = plan.detection;

  std::vector<Eigen::Vector3d> skipped = request.skipped_objects;
  const auto skip = [&](Reason reason, std::string text, const Eigen::Vector3d& p) {
    skipped.push_back(p);
    plan.new_skipped.push_back(p);
    plan.incidents.push_back({.reason = reason, .text = std::move(text), .time_s = request.now_s, .object_in_base = p, .skipped = true});
  };
  // Knocked-over goods: skipped with their reason, and kept as obstacles. A lying bottle is elongated
  // sideways (tilted), not round from above, or, seen along its side, fits a huge circle (too wide).
  std::vector<Sphere> lying;
  for (const perception::RejectedCluster& rejected : detection.rejected) {
    if (rejected.verdict == perception::ClusterVerdict::kTooLow) continue;
    lying.push_back({.center = rejected.mean, .radius = config_.safety.lying_goods_radius_m});
    const bool known = std::any_of(skipped.begin(), skipped.end(), [&](const Eigen::Vector3d& p) {
      return (p - rejected.mean).head<2>().norm() < 0.1;
    });
    if (!known) skip(Reason::kLying, fmt::format("cluster of {} points is {}", rejected.points, perception::to_string(rejected.verdict)), rejected.mean);
  }
  if (detection.status != perception::DetectionStatus::kFound) {
    plan.event = fmt::format("detection: {}; nothing to pick", perception::to_string(detection.status));
    return;
  }
  robot::forward_kinematics(model_, request.q, kinematics_);
  const Eigen::Vector3d shoulder = kinematics_.T_root_link[static_cast<std::size_t>(geometry_.shoulder_link)].translation();
  const std::vector<Candidate> candidates =
      rank_targets(detection.cylinders, shoulder, skipped, config_.interval, geometry_.fingers, config_.target);
  for (const Candidate& c : candidates) {
    // Blocked and facing-away objects may become pickable once their neighbours are gone: not
    // skipped for good, only counted in the event.
    if (c.reason == Reason::kNone || c.reason == Reason::kBlocked || c.reason == Reason::kFacingAway) continue;
    skip(c.reason, c.text, detection.cylinders[static_cast<std::size_t>(c.index)].center);
  }
  int no_approach = 0;
  std::vector<std::string> rehearsal(candidates.size());  // per candidate, where its rehearsed cycle stopped
  for (std::size_t k = 0; k < candidates.size(); ++k) {
    const Candidate& c = candidates[k];
    if (c.reason != Reason::kNone) break;
    if (cancel.cancelled()) {
      plan.outcome = PlanOutcome::kCancelled;
      return;
    }
    const perception::DetectedCylinder& cylinder = detection.cylinders[static_cast<std::size_t>(c.index)];
    PickScene scene = scene_around(detection.cylinders, c.index, lying, config_, geometry_.finger_reach_m);
    scene.placed = request.placed;
    for (const bool upside_down : {false, true}) {
      const PickTarget target = make_pick_target(cylinder.cylinder(), cylinder.center, c.approach, c.sector, c.hand, upside_down, config_);
      std::size_t slot = 0;
      const PickPhase failed = rehearse(request, target, scene, slot);
      if (failed == PickPhase::kDone) {
        plan.outcome = PlanOutcome::kTarget;
        plan.target = target;
        scene.placed.clear();
        plan.scene = std::move(scene);
        plan.slot = slot;
        plan.event = fmt::format("{} objects detected; target at {} r {:.3f} m, approach from {:.0f} deg (sector +-{:.0f} deg), "
                                 "palm {}, {}, wrist reach {:.2f} m",
                                 detection.cylinders.size(), detail::point_text(cylinder.center), cylinder.radius,
                                 std::atan2(c.approach.y(), c.approach.x()) * 180.0 / M_PI, c.sector.half_angle * 180.0 / M_PI,
                                 upside_down ? "upside down" : "upright", hand_text(c.hand), c.wrist_reach_m);
        return;
      }
      rehearsal[k] += fmt::format("{}palm {} in {}", rehearsal[k].empty() ? "" : ", ", upside_down ? "upside down" : "upright",
                                  to_string(failed));
    }
    ++no_approach;
  }
  // Say why each remaining object is left, once, so the summary explains the end.
  for (std::size_t k = 0; k < candidates.size(); ++k) {
    const Candidate& c = candidates[k];
    const Reason reason = c.reason == Reason::kNone ? Reason::kNoApproach : c.reason;
    if (reason != Reason::kBlocked && reason != Reason::kFacingAway && reason != Reason::kNoApproach) continue;
    plan.incidents.push_back({.reason = reason,
                              .text = reason == Reason::kNoApproach ? "the rehearsed cycle stopped: " + rehearsal[k] : c.text,
                              .time_s = request.now_s,
                              .object_in_base = detection.cylinders[static_cast<std::size_t>(c.index)].center,
                              .skipped = true});
  }
  plan.event = fmt::format("{} objects detected, none pickable ({} whose rehearsed cycle failed)", detection.cylinders.size(), no_approach);
}

}  // namespace apple::skills
