#include "apple/skills/pick_place.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "text_internal.hpp"


namespace apple::skills {
namespace {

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

void check_joint_vector(const robot::Model& model, const JointVector& q, const char* name, bool within_limits) {
  if (q.size() != model.dof()) {
    throw std::invalid_argument(fmt::format("PickPlaceConfig: motion.{} has {} values, the arm {} joints", name, q.size(), model.dof()));
  }
  if (!within_limits) return;
  for (int j = 0; j < model.dof(); ++j) {
    if (q[j] < model.limits(j).lower || q[j] > model.limits(j).upper) {
      throw std::invalid_argument(fmt::format("PickPlaceConfig: motion.{}[{}] = {} rad is outside [{}, {}]", name, j, q[j],
                                              model.limits(j).lower, model.limits(j).upper));
    }
  }
}

/// The layer's slots from the catalogue's pallet on the forks.
std::vector<Eigen::Vector3d> slots_of(const robot::Model& model, const catalog::Catalog& catalog, const PickPlaceConfig& config,
                                      const PickGeometry& geometry) {
  const catalog::PalletGeometry& pallet = catalog.pallet(config.pattern.pallet);
  const Eigen::Vector3d top(catalog.truck.load_center_x_m, 0.0, catalog.deck_top_on_forks(pallet));
  robot::KinematicsData kinematics(model);
  robot::forward_kinematics(model, config.motion.q_sensing, kinematics);
  return layer_slots(config.pattern, top, kinematics.T_root_link[static_cast<std::size_t>(geometry.arm_base_link)].translation());
}

}  // namespace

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

const char* to_string(SkillStatus status) {
  switch (status) {
    case SkillStatus::kRunning: return "running";
    case SkillStatus::kSucceeded: return "succeeded";
    case SkillStatus::kFailed: return "failed";
  }
  return "unknown";
}

PickPlaceSkill::PickPlaceSkill(const robot::Model& model, const catalog::Catalog& catalog, const PickPlaceConfig& config,
                               runtime::JobRunner& jobs)
    : model_(model),
      config_(config),
      geometry_(resolve_pick_geometry(model, catalog, config)),
      qd_max_(model.velocity_limits()),
      controller_(model, {.period = config.motion.control_period_s}),
      kinematics_(model),
      executor_(config.gripper),
      jobs_(jobs),
      planner_(model, geometry_, config_) {
  check_joint_vector(model, config_.motion.q_sensing, "q_sensing", true);
  check_joint_vector(model, config_.motion.q_work, "q_work", false);
  slots_ = slots_of(model, catalog, config_, geometry_);
  progress_.slot_filled.assign(slots_.size(), false);
  out_.arm.qd = JointVector::Zero(model.dof());
  // Room for the whole task, so the capture tick that starts a plan copies without allocating.
  request_.skipped_objects.reserve(64);
  request_.slots = slots_;
  request_.placed.reserve(slots_.size());
  scene_.placed.reserve(slots_.size());
}

PickPlaceSkill::~PickPlaceSkill() {
  // The planning job reads this skill's members: it must end before they go.
  if (planning_) jobs_.cancel_and_release(*planning_);
}

const Eigen::Isometry3d& PickPlaceSkill::T_base_palm(const JointVector& q) {
  robot::forward_kinematics(model_, q, kinematics_);
  return kinematics_.T_root_link[static_cast<std::size_t>(geometry_.palm.link)];
}

double PickPlaceSkill::move_error_at(const JointVector& q) {
  robot::forward_kinematics(model_, q, kinematics_);
  return move_error(kinematics_, *move_);
}

void PickPlaceSkill::enter(PickPhase phase, const SkillInput& input, std::string event) {
  phase_ = phase;
  out_.phase_changed = true;
  phase_start_s_ = input.now_s;
  inside_since_s_ = -1.0;
  event_ = std::move(event);
  const bool has_target = phase != PickPhase::kSensing && phase != PickPhase::kCapture && phase != PickPhase::kDone;
  const PhaseContext context{.geometry = geometry_,
                             .config = config_,
                             .scene = scene_,
                             .target = has_target ? &attempt_.target : nullptr,
                             .held = attempt_.held ? &*attempt_.held : nullptr,
                             .slot = slots_[attempt_.slot],
                             .T_base_palm = T_base_palm(input.arm.q),
                             .after_failure = attempt_.failed};
  PhaseStack stack = phase_stack(phase, context);
  move_ = stack.move;
  controller_.load(std::move(stack.tasks));
  if (phase == PickPhase::kDone) {
    const bool goal = progress_.done_reason == DoneReason::kPicksReached || progress_.done_reason == DoneReason::kPatternFull;
    out_.status = goal ? SkillStatus::kSucceeded : SkillStatus::kFailed;
  }
}

void PickPlaceSkill::fail_attempt(Reason reason, std::string text, const SkillInput& input) {
  const Eigen::Vector3d& center = attempt_.target.center;
  ++attempt_.attempts;
  ++progress_.consecutive_failures;
  attempt_.failed_object = center;
  attempt_.failed = true;
  attempt_.held.reset();
  progress_.failed_attempt_stack = controller_.stack_file();
  progress_.incidents.push_back({.reason = reason, .text = text, .time_s = input.now_s, .object_in_base = center, .skipped = false});
  if (attempt_.attempts >= config_.max_attempts_per_object) {
    progress_.skipped_objects.push_back(center);
    progress_.incidents.push_back({.reason = reason,
                                   .text = fmt::format("given up after {} attempts", attempt_.attempts),
                                   .time_s = input.now_s,
                                   .object_in_base = center,
                                   .skipped = true});
  }
  // From failed (UT: zero current already) or holding: release and open, a pre-shaped hand only to
  // its pre-shape, which passes the neighbours.
  executor_.open(attempt_.target.hand.pre_shape_rad);
  // The object may still stand where it was: an obstacle on the way out (retreat, sensing).
  const Cylinder& object = attempt_.target.object;
  scene_.storage_goods.push_back(upright_capsule(object.base, object.height, object.radius + config_.safety.goods_inflation_m));
  enter(PickPhase::kRetreat, input, fmt::format("attempt failed: {} ({}); retreat and detect again", to_string(reason), text));
}

void PickPlaceSkill::run_controller(const JointVector& q) {
  controller_result_ = controller_.tick(q);
  controller_ticked_ = true;
  if (controller_result_.status == control::TickStatus::kBadTask) {
    out_.arm.qd.setZero();
    controller_fault_ = true;
    return;
  }
  out_.arm.qd = controller_result_.qdot.cwiseMax(-qd_max_).cwiseMin(qd_max_);
}

void PickPlaceSkill::start_planning(const SkillInput& input) {
  request_.frame = input.frame;
  request_.now_s = input.now_s;
  request_.q = input.arm.q;
  request_.skipped_objects = progress_.skipped_objects;
  request_.slot_filled = progress_.slot_filled;
  request_.placed = scene_.placed;
  planning_ = jobs_.start("plan_pick_cycle", [this](const runtime::CancelToken& cancel) { planner_.plan(request_, cancel, plan_); });
}

void PickPlaceSkill::take_plan(const SkillInput& input) {
  detected_ = true;
  for (Incident& incident : plan_.incidents) progress_.incidents.push_back(std::move(incident));
  for (const Eigen::Vector3d& p : plan_.new_skipped) progress_.skipped_objects.push_back(p);
  if (plan_.outcome != PlanOutcome::kTarget) {
    progress_.done_reason = DoneReason::kNothingPickable;
    enter(PickPhase::kDone, input, plan_.event);
    return;
  }
  const Eigen::Vector3d& center = plan_.target.center;
  if (!attempt_.failed_object || (*attempt_.failed_object - center).head<2>().norm() > config_.target.same_object_m) attempt_.attempts = 0;
  attempt_.target = plan_.target;
  attempt_.slot = plan_.slot;
  attempt_.failed = false;
  std::swap(scene_.storage_goods, plan_.scene.storage_goods);
  std::swap(scene_.lying_goods, plan_.scene.lying_goods);
  std::swap(scene_.neighbours, plan_.scene.neighbours);
  enter(PickPhase::kPreGrasp, input, fmt::format("{}, attempt {}", plan_.event, attempt_.attempts + 1));
}

void PickPlaceSkill::finish_retreat(const SkillInput& input) {
  if (!progress_.picks.empty() && progress_.picks.back().end_s == 0.0) progress_.picks.back().end_s = input.now_s;
  if (static_cast<int>(progress_.picks.size()) >= config_.picks) {
    progress_.done_reason = DoneReason::kPicksReached;
    enter(PickPhase::kDone, input, fmt::format("{} picks placed", progress_.picks.size()));
  } else if (std::all_of(progress_.slot_filled.begin(), progress_.slot_filled.end(), [](bool filled) { return filled; })) {
    progress_.done_reason = DoneReason::kPatternFull;
    enter(PickPhase::kDone, input, "every slot of the layer is used");
  } else if (progress_.consecutive_failures >= config_.max_consecutive_failures) {
    progress_.done_reason = DoneReason::kTooManyFailures;
    enter(PickPhase::kDone, input, fmt::format("{} failed attempts in a row", progress_.consecutive_failures));
  } else {
    if (progress_.consecutive_failures == 0) attempt_.cycle_start_s = input.now_s;
    enter(PickPhase::kSensing, input, "to the sensing pose");
  }
}

double PickPlaceSkill::idle_opening_rad() const {
  // Pre-shaped from the pre-grasp point into the interval, and on the way out after a failed
  // attempt there; open everywhere else.
  const bool near_target = phase_ == PickPhase::kApproach || (phase_ == PickPhase::kRetreat && attempt_.failed);
  return near_target ? attempt_.target.hand.pre_shape_rad : 0.0;
}

bool PickPlaceSkill::pre_shaping(const SkillInput& input) const {
  const HandShape& hand = attempt_.target.hand;
  return hand.pre_shaped() && input.gripper.opening_rad < hand.pre_shape_rad - config_.gripper.open_rad;
}

const SkillOutput& PickPlaceSkill::tick(const SkillInput& input) {
  const MotionConfig& m = config_.motion;
  out_.request_frame = false;
  out_.phase_changed = false;
  detected_ = false;
  controller_ticked_ = false;
  out_.arm.mode = interfaces::ArmCommandMode::kVelocity;
  out_.arm.qd.setZero(model_.dof());
  if (first_tick_) {
    first_tick_ = false;
    attempt_.cycle_start_s = input.now_s;
    executor_.open();
    enter(PickPhase::kSensing, input, "to the sensing pose");
  }
  grasp_tick_ = executor_.tick(input.now_s, input.gripper);
  out_.gripper = grasp_tick_.command;
  if (grasp_tick_.phase == gripper::GraspPhase::kIdle) {
    // The executor relaxes the motor when idle; the skill holds the fingers open (or pre-shaped)
    // instead, so they do not swing closed while the arm moves.
    out_.gripper = gripper::open_command(config_.gripper, idle_opening_rad());
  }
  const JointVector& q = input.arm.q;
  const double elapsed = input.now_s - phase_start_s_;
  const bool gripper_failed = grasp_tick_.phase == gripper::GraspPhase::kFailed;

  switch (phase_) {
    case PickPhase::kSensing: {
      run_controller(q);
      const bool arrived = (q - m.q_sensing).cwiseAbs().maxCoeff() < m.sensing_tolerance_rad &&
                           input.arm.qd.cwiseAbs().maxCoeff() < m.settle_speed_rad_s;
      if (gripper_failed) executor_.open();
      if (arrived && grasp_tick_.phase == gripper::GraspPhase::kIdle) enter(PickPhase::kCapture, input, "capture the palm depth frame");
      break;
    }
    case PickPhase::kCapture:
      // The arm holds still (zero velocity) until the plan is done.
      if (planning_) {
        const runtime::JobState state = jobs_.poll(*planning_);
        if (state == runtime::JobState::kDone || state == runtime::JobState::kCancelled) {
          jobs_.release(*planning_);
          planning_.reset();
          take_plan(input);
        }
      } else if (input.frame == nullptr) {
        out_.request_frame = true;
      } else {
        start_planning(input);
      }
      break;
    case PickPhase::kPreGrasp:
      run_controller(q);
      robot::forward_kinematics(model_, q, kinematics_);
      if (pre_grasp_reached(kinematics_, *move_, controller_result_.level_violation, attempt_.target, config_.target)) {
        enter(PickPhase::kApproach, input, "at the pre-grasp point; enter the grasp interval");
      } else if (elapsed > m.move_timeout_s) {
        fail_attempt(Reason::kMotionTimeout, fmt::format("pre-grasp not reached in {:.1f} s ({:.3f} m off)", elapsed, move_error_at(q)), input);
      }
      break;
    case PickPhase::kApproach: {
      if (pre_shaping(input)) {  // the arm waits at the pre-grasp point while the fingers close to the pre-shape
        phase_start_s_ = input.now_s;
        break;
      }
      run_controller(q);
      const grasp::Membership inside = grasp::check(attempt_.target.interval, geometry_.palm, T_base_palm(q));
      if (inside.inside) {
        if (inside_since_s_ < 0.0) inside_since_s_ = input.now_s;
        if (input.now_s - inside_since_s_ >= m.inside_hold_s) {
          executor_.grasp(1e3 * attempt_.target.hand.min_pull_in_m);
          attempt_.grasp_start_s = input.now_s;
          enter(PickPhase::kGrasp, input, "palm inside the grasp interval: smart grasp");
        }
      } else {
        inside_since_s_ = -1.0;
        if (elapsed > m.approach_timeout_s) {
          fail_attempt(Reason::kApproachTimeout, fmt::format("{} by {:.3f} after {:.1f} s", inside.worst, -inside.worst_margin, elapsed), input);
        }
      }
      break;
    }
    case PickPhase::kGrasp:
      run_controller(q);
      if (grasp_tick_.phase == gripper::GraspPhase::kHolding) {
        attempt_.holding_s = input.now_s;
        attempt_.held = held_in_hand(attempt_.target.object, T_base_palm(q), geometry_.fingers, input.gripper.opening_rad);
        enter(PickPhase::kLift, input,
              fmt::format("holding after {:.2f} s ({}, belts {:.0f} mm); lift", input.now_s - attempt_.grasp_start_s,
                          grasp_tick_.enveloping ? "enveloping" : "pinch", grasp_tick_.belt_travel_mm));
      } else if (gripper_failed) {
        fail_attempt(reason_of(grasp_tick_.failure), fmt::format("grasp {}", gripper::to_string(grasp_tick_.failure)), input);
      }
      break;
    case PickPhase::kLift:
    case PickPhase::kTransfer:
    case PickPhase::kPlace: {
      run_controller(q);
      if (gripper_failed) {
        fail_attempt(reason_of(grasp_tick_.failure),
                     fmt::format("{} during {}", gripper::to_string(grasp_tick_.failure), to_string(phase_)), input);
        break;
      }
      const Eigen::Vector3d& slot = slots_[attempt_.slot];
      const bool reached = phase_ == PickPhase::kPlace
                               ? grasp::check(placement_interval(slot, *attempt_.held), geometry_.palm, T_base_palm(q)).inside
                               : move_error_at(q) < m.move_tolerance_m;
      if (reached) {
        if (phase_ == PickPhase::kLift) {
          enter(PickPhase::kTransfer, input, fmt::format("lifted; transfer to slot {} at {}", attempt_.slot, detail::point_text(slot)));
        } else if (phase_ == PickPhase::kTransfer) {
          enter(PickPhase::kPlace, input, "over the slot; place");
        } else {
          executor_.release();
          enter(PickPhase::kRelease, input, "in the placement interval; release");
        }
      } else if (elapsed > m.move_timeout_s) {
        fail_attempt(Reason::kMotionTimeout, fmt::format("{} did not converge in {:.1f} s", to_string(phase_), elapsed), input);
      }
      break;
    }
    case PickPhase::kRelease:
      run_controller(q);
      if (grasp_tick_.phase == gripper::GraspPhase::kIdle) {
        const Cylinder& object = attempt_.target.object;
        progress_.picks.push_back({.start_s = attempt_.cycle_start_s,
                                   .holding_s = attempt_.holding_s,
                                   .end_s = 0.0,
                                   .grasp_duration_s = attempt_.holding_s - attempt_.grasp_start_s,
                                   .attempts = attempt_.attempts + 1,
                                   .object_in_base = attempt_.target.center,
                                   .slot_in_base = slots_[attempt_.slot],
                                   .enveloping = grasp_tick_.enveloping,
                                   .upside_down = attempt_.target.upside_down});
        progress_.slot_filled[attempt_.slot] = true;
        scene_.placed.push_back(upright_capsule(slots_[attempt_.slot], object.height, object.radius + config_.safety.placed_inflation_m));
        progress_.consecutive_failures = 0;
        attempt_.attempts = 0;
        attempt_.failed_object.reset();
        attempt_.held.reset();
        enter(PickPhase::kRetreat, input, fmt::format("released on slot {}; retreat", attempt_.slot));
      } else if (gripper_failed) {
        fail_attempt(reason_of(grasp_tick_.failure), "release failed", input);
      }
      break;
    case PickPhase::kRetreat:
      // After a failed attempt the fingers may still be round the object: open them before moving,
      // or the retreat drags it along.
      if (grasp_tick_.phase == gripper::GraspPhase::kOpening) {
        phase_start_s_ = input.now_s;
        break;
      }
      run_controller(q);
      if (gripper_failed) executor_.open();
      if (move_error_at(q) < m.move_tolerance_m || elapsed > m.move_timeout_s) finish_retreat(input);
      break;
    case PickPhase::kDone:
      if (gripper_failed) executor_.open();
      break;
  }
  if (controller_fault_) {
    controller_fault_ = false;
    if (phase_ != PickPhase::kDone) {
      fail_attempt(Reason::kControllerFault, fmt::format("bad task '{}'", controller_.name(controller_result_.bad_task)), input);
    }
  }
  return out_;
}

}  // namespace apple::skills
