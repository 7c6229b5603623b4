#include "apple/mission/pick_place.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "apple/control/task_library.hpp"
#include "pick_place_shapes.hpp"

namespace apple::mission {

using detail::upright_capsule;
using detail::point_text;

namespace {

// The pads give under the holding current: the held bottle sits 0.005 m deeper into them than
// rigid geometry says (measured in simulation at 1200 mA, mission_sim_pick_test).
constexpr double kPadCompression = 0.005;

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
                          .enveloping = grasp_tick_.enveloping,
                          .upside_down = upside_down_});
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
