#include "apple/eval/grasp_trial.hpp"

#include <fmt/core.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "apple/catalog/catalog.hpp"
#include "apple/control/arm_controller.hpp"
#include "apple/grasp/interval.hpp"
#include "apple/gripper/grasp_executor.hpp"
#include "apple/perception/detector.hpp"
#include "apple/robot/kinematics.hpp"
#include "apple/sim/world.hpp"
#include "apple/skills/pick_recipes.hpp"
#include "apple/skills/targets.hpp"

namespace apple::eval {
namespace {

using skills::PhaseContext;
using skills::PickPhase;

constexpr double kFallenRad = 0.5;  // a bottle tilted more than this has fallen over

struct TrialBottle {
  std::string name;
  Eigen::Vector2d xy;
};

/// The storage pallet of the default scenario with `bottles` of `radius` on it, the arm at the sensing pose.
sim::Scenario trial_scenario(const std::filesystem::path& root, std::uint64_t seed, const std::vector<TrialBottle>& bottles, double radius) {
  std::string objects;
  for (const TrialBottle& b : bottles) {
    objects += fmt::format("  - {{name: {}, type: bottle, position: [{:.6f}, {:.6f}, 0.144], radius: {:.6f}}}\n", b.name, b.xy.x(), b.xy.y(), radius);
  }
  const std::string text = fmt::format(
      "name: grasp_trial\nseed: {}\n"
      "robot:\n"
      "  urdf: models/apple/apple_iiwa14.urdf\n"
      "  mjcf: models/apple/apple_iiwa14_vf2.xml\n"
      "  mjcf_actuation: models/apple/apple_iiwa14_vf2_actuation.xml\n"
      "  initial_joint_positions: [-0.6, -1.2, 0.0, -0.8, 0.0, 1.9, 0.0]\n"
      "truck: {{pose: [0, 0, 0], half_pallet: true}}\n"
      "hall: {{size: [8, 8]}}\n"
      "pallets:\n  - {{name: storage, type: eur, pose: [0.55, -1.25, 0.0]}}\n"
      "objects:\n{}",
      seed, objects);
  return sim::load_scenario(ConfigNode::parse(text, "grasp_trial.yaml"), root);
}

double tilt_of(const sim::World& world, const std::string& body = "bottle") {
  return std::acos(std::clamp(world.T_world_body(body).linear()(2, 2), -1.0, 1.0));
}

/// Drives the arm and gripper of `world` with one controller and executor, a tick per control period.
class TrialRig {
 public:
  TrialRig(sim::World& world, const robot::Model& model, const skills::PickPlaceConfig& skill, const gripper::GraspExecutorConfig& grasp)
      : world_(world),
        model_(model),
        skill_(skill),
        geometry_(skills::resolve_pick_geometry(model, world.scenario().catalog, skill)),
        controller_(model, {.period = skill.motion.control_period_s}),
        executor_(grasp),
        kinematics_(model),
        steps_per_tick_(static_cast<int>(std::lround(skill.motion.control_period_s / world.timestep_s()))),
        qd_max_(model.velocity_limits()) {
    executor_.open();
  }

  enum class Move : std::uint8_t { kReached, kBlocked, kTimeout };

  /// A recipe's stack until `done(tick result)` or `timeout_s`; false on a timeout or a bad task.
  template <typename Done>
  bool run(skills::PhaseStack stack, double timeout_s, Done done) {
    move_ = stack.move;
    controller_.load(std::move(stack.tasks));
    const double end_s = world_.time_s() + timeout_s;
    while (world_.time_s() < end_s) {
      const control::ArmTickResult& r = controller_.tick(arm_.q);
      if (r.status == control::TickStatus::kBadTask) return false;
      if (done(r)) return true;
      tick(r.qdot);
    }
    return false;
  }

  /// The trial's own move: the palm to the pose `T_goal` (base frame), position and orientation with
  /// `dynamics` on level 1 over the skill's safety level, the working posture below. kReached within
  /// `tolerance_m` and 3 × that in rad (per metre); kBlocked when the palm, short of that, has moved
  /// less than 1 mm in the last 0.2 s (pressed against the object, or held by a joint limit).
  Move move_palm(const PhaseContext& context, const Eigen::Isometry3d& T_goal, control::TaskDynamics dynamics, double tolerance_m,
                 double timeout_s) {
    control::TaskStack stack = skills::safety_tasks(context, true, false);
    const control::LinkPoint origin{geometry_.palm.link, Eigen::Vector3d::Zero()};
    stack.add(std::make_unique<control::PointPosition>(origin, T_goal.translation()), 1, dynamics);
    stack.add(std::make_unique<control::FrameOrientation>(geometry_.palm.link, T_goal.linear()), 1, dynamics);
    stack.add(std::make_unique<control::Posture>(skill_.motion.q_work), 2, {.gain = skill_.motion.posture_gain});
    Eigen::Vector3d p_window = T_base_palm().translation();
    double window_s = world_.time_s();
    Move result = Move::kTimeout;
    run({.tasks = std::move(stack), .move = std::nullopt}, timeout_s, [&](const control::ArmTickResult&) {
      const Eigen::Isometry3d T = T_base_palm();
      const double angle = Eigen::AngleAxisd(T.linear().transpose() * T_goal.linear()).angle();
      if ((T.translation() - T_goal.translation()).norm() < tolerance_m && angle < 3.0 * tolerance_m) {
        result = Move::kReached;
        return true;
      }
      if (world_.time_s() - window_s >= 0.2) {
        if ((T.translation() - p_window).norm() < 0.001) {
          result = Move::kBlocked;
          return true;
        }
        p_window = T.translation();
        window_s = world_.time_s();
      }
      return false;
    });
    return result;
  }

  /// Steps with the arm still for `seconds`, or until `stop` (called with the executor's tick) says so.
  template <typename Stop>
  void hold(double seconds, Stop stop) {
    const double end_s = world_.time_s() + seconds;
    while (world_.time_s() < end_s && !stop(grasp_tick_)) tick(JointVector::Zero(model_.dof()));
  }

  [[nodiscard]] const Eigen::Isometry3d& T_base_palm() {
    robot::forward_kinematics(model_, arm_.q, kinematics_);
    return kinematics_.T_root_link[static_cast<std::size_t>(geometry_.palm.link)];
  }
  [[nodiscard]] Eigen::Vector3d p_shoulder() {
    robot::forward_kinematics(model_, arm_.q, kinematics_);
    return kinematics_.T_root_link[static_cast<std::size_t>(geometry_.shoulder_link)].translation();
  }
  [[nodiscard]] bool read() {
    return world_.arm().read(arm_) == interfaces::ArmStatus::kOk && world_.gripper().read(gripper_) == interfaces::GripperStatus::kOk;
  }
  [[nodiscard]] const robot::KinematicsData& kinematics() {
    robot::forward_kinematics(model_, arm_.q, kinematics_);
    return kinematics_;
  }
  [[nodiscard]] const skills::PickGeometry& geometry() const { return geometry_; }
  [[nodiscard]] const std::optional<skills::MoveGoal>& move() const { return move_; }
  [[nodiscard]] const interfaces::GripperState& gripper_state() const { return gripper_; }
  gripper::GraspExecutor& executor() { return executor_; }
  [[nodiscard]] const gripper::GraspTick& grasp_tick() const { return grasp_tick_; }
  [[nodiscard]] bool driver_fault() const { return driver_fault_; }

  void set_idle_opening(double opening_rad) { idle_opening_rad_ = opening_rad; }

 private:
  void tick(const JointVector& qd) {
    grasp_tick_ = executor_.tick(world_.time_s(), gripper_);
    interfaces::GripperCommand g = grasp_tick_.command;
    if (grasp_tick_.phase == gripper::GraspPhase::kIdle) {  // keep the fingers open (or pre-shaped), as the skill does
      g = gripper::open_command(executor_.config(), idle_opening_rad_);
    }
    const interfaces::ArmCommand arm{.mode = interfaces::ArmCommandMode::kVelocity, .q = {}, .qd = qd.cwiseMax(-qd_max_).cwiseMin(qd_max_)};
    if (world_.arm().command(arm) != interfaces::ArmStatus::kOk || world_.gripper().command(g) != interfaces::GripperStatus::kOk) {
      driver_fault_ = true;
    }
    for (int i = 0; i < steps_per_tick_; ++i) world_.step();
    if (!read()) driver_fault_ = true;
  }

  sim::World& world_;
  const robot::Model& model_;
  const skills::PickPlaceConfig& skill_;
  skills::PickGeometry geometry_;
  control::ArmController controller_;
  gripper::GraspExecutor executor_;
  robot::KinematicsData kinematics_;
  int steps_per_tick_;
  JointVector qd_max_;
  interfaces::ArmState arm_;
  interfaces::GripperState gripper_;
  gripper::GraspTick grasp_tick_;
  std::optional<skills::MoveGoal> move_;
  bool driver_fault_ = false;
  double idle_opening_rad_ = 0.0;
};

/// The goods settled with the fingers open, then one frame of the noisy palm camera at the sensing
/// pose through the skill's detector; false with `result.failure` set when a driver or the camera
/// fails.
bool settle_and_detect(sim::World& world, TrialRig& rig, const skills::PickPlaceConfig& skill, perception::DetectionResult& detection,
                       GraspTrialResult& result) {
  if (!rig.read()) {
    result.failure = "driver";
    return false;
  }
  rig.hold(0.3, [](const gripper::GraspTick&) { return false; });
  interfaces::DepthFrame frame;
  if (world.palm_camera().capture(frame) != interfaces::DepthCameraStatus::kOk) {
    result.failure = "camera";
    return false;
  }
  perception::DetectorWorkspace workspace;
  detection = perception::detect_objects(frame.cloud, frame.T_base_camera, skill.detector, workspace);
  return true;
}

/// After the grasp held: the skill's lift, then a hold; the bottle must come along with the palm.
/// The bottle in the palm frame (ground truth) before and after: how far it slid along the palm's
/// vertical axis, the held axis (a bottle settling between the pads, along the palm's x, is held
/// all the same). The lift leaves the palm free to tilt within the held axis' cone, so world
/// heights would blame a tilt on the grasp.
void lift_and_judge(sim::World& world, TrialRig& rig, PhaseContext& context, const Cylinder& object, const GraspTrialConfig& config,
                    GraspTrialResult& result) {
  const auto p_palm_bottle = [&]() -> Eigen::Vector3d {
    return ((world.T_world_base() * rig.T_base_palm()).inverse() * world.T_world_body("bottle")).translation();
  };
  const Eigen::Vector3d in_hand_before = p_palm_bottle();
  const double z_palm_before = rig.T_base_palm().translation().z();
  const skills::HeldObject held = skills::held_in_hand(object, rig.T_base_palm(), rig.geometry().fingers, rig.gripper_state().opening_rad);
  context.held = &held;
  context.T_base_palm = rig.T_base_palm();
  const skills::MotionConfig& m = context.config.motion;
  rig.run(skills::lift_stack(context), m.move_timeout_s, [&](const control::ArmTickResult&) {
    return skills::move_error(rig.kinematics(), *rig.move()) < m.move_tolerance_m;
  });  // judged by the rises below
  rig.hold(config.hold_s, [](const gripper::GraspTick& t) { return t.phase == gripper::GraspPhase::kFailed; });
  const double palm_rise = rig.T_base_palm().translation().z() - z_palm_before;
  result.slide_m = std::abs((p_palm_bottle() - in_hand_before).dot(rig.geometry().palm.vertical_axis));
  context.held = nullptr;
  if (rig.driver_fault()) {
    result.failure = "driver";
  } else if (rig.grasp_tick().phase != gripper::GraspPhase::kHolding) {
    result.failure = std::string(gripper::to_string(rig.grasp_tick().failure));
  } else if (palm_rise < config.min_lift_m) {
    result.failure = "lift_not_reached";
  } else if (result.slide_m > config.max_slide_m) {
    result.failure = "slid_in_hand";
  } else {
    result.success = true;
  }
}

GraspTrialResult run_single_trial(const std::filesystem::path& root, std::uint64_t seed, const GraspTrialConfig& config,
                                  const skills::PickPlaceConfig& skill) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  GraspTrialResult result;
  result.radius_m = config.radius_min_m + 0.5 * (unit(rng) + 1.0) * (config.radius_max_m - config.radius_min_m);
  const Eigen::Vector2d xy = config.nominal_xy + config.position_spread_m * Eigen::Vector2d(unit(rng), unit(rng));
  result.offset_m = config.offset_m * Eigen::Vector3d(unit(rng), unit(rng), unit(rng));
  result.yaw_offset_rad = config.offset_rad * unit(rng);

  sim::World world(trial_scenario(root, seed, {{.name = "bottle", .xy = xy}}, result.radius_m));
  const robot::Model model = robot::Model::from_urdf_file(world.scenario().urdf);
  gripper::GraspExecutorConfig grasp = skill.gripper;
  if (!config.pull_in) grasp.belt_speed_mm_s = 0.0;
  TrialRig rig(world, model, skill, grasp);
  perception::DetectionResult detection;
  if (!settle_and_detect(world, rig, skill, detection, result)) return result;
  const perception::DetectedCylinder* seen = nullptr;
  for (const perception::DetectedCylinder& c : detection.cylinders) {
    if ((c.center.head<2>() - xy).norm() < 0.05) seen = &c;
  }
  if (seen == nullptr) {
    result.failure = "not_detected";
    return result;
  }

  // The target as the skill makes it, approached from the shoulder's side, alone on the deck.
  const Cylinder object = seen->cylinder();
  Eigen::Vector3d to_shoulder = rig.p_shoulder() - seen->center;
  to_shoulder.z() = 0.0;
  const Eigen::Vector3d a = to_shoulder.normalized();  // axis to palm
  const skills::PickTarget target = skills::make_pick_target(
      object, seen->center, a, {.direction = a, .half_angle = skill.target.sector_half_angle_rad}, {}, false, skill);
  const skills::PickScene scene;
  skills::PickPlaceConfig trial_skill = skill;
  trial_skill.motion.lift_height_m = config.lift_m;
  PhaseContext context{.geometry = rig.geometry(), .config = trial_skill, .scene = scene, .target = &target, .held = nullptr,
                       .slot = std::nullopt, .T_base_palm = rig.T_base_palm(), .after_failure = false};

  // The nominal palm pose as the skill aims: inside the shell by the aim, low in the interval,
  // approach axis horizontal towards the axis, palm z up; then the offset.
  const grasp::CylinderInterval& interval = target.interval;
  const double rho = interval.inner_radius + skill.aim.inside;
  const double z_grasp = interval.axial_low + skill.target.grasp_above_low_plane_m;
  Eigen::Matrix3d R;
  R.col(0) = -a;
  R.col(2) = Eigen::Vector3d::UnitZ();
  R.col(1) = R.col(2).cross(R.col(0));
  Eigen::Isometry3d T_goal = Eigen::Isometry3d::Identity();
  T_goal.linear() = Eigen::AngleAxisd(result.yaw_offset_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix() * R;
  T_goal.translation() = object.base + z_grasp * object.axis + rho * a + result.offset_m;
  Eigen::Isometry3d T_pre = T_goal;
  T_pre.translation() -= config.pre_grasp_back_m * T_goal.linear().col(0);

  // The skill's pre-grasp move; then the trial's: turn to the disturbed orientation and come in along
  // the approach axis (pressing against the bottle at the end, an offset towards it, is where a real
  // palm would stop too).
  const control::TaskDynamics approach{.gain = skill.motion.interval_gain, .max_rate = skill.motion.interval_max_rate};
  const bool at_pre_grasp = rig.run(skills::pre_grasp_stack(context), config.approach_timeout_s, [&](const control::ArmTickResult& r) {
    return skills::pre_grasp_reached(rig.kinematics(), *rig.move(), r.level_violation, target, skill.target);
  });
  if (!at_pre_grasp || rig.move_palm(context, T_pre, approach, 0.01, config.approach_timeout_s) == TrialRig::Move::kTimeout ||
      rig.move_palm(context, T_goal, approach, 0.003, config.approach_timeout_s) == TrialRig::Move::kTimeout) {
    result.failure = rig.driver_fault() ? "driver" : "approach_timeout";
    return result;
  }

  // A bottle the approach pushed over is not the grasp's failure: reported apart.
  if (tilt_of(world) > kFallenRad) {
    result.failure = "knocked_over_in_approach";
    return result;
  }

  // Smart grasp with the arm still.
  const double grasp_start_s = world.time_s();
  rig.executor().grasp();
  rig.hold(skill.gripper.closing_timeout_s + skill.gripper.pull_in_timeout_s + 1.0, [](const gripper::GraspTick& t) {
    return t.phase == gripper::GraspPhase::kHolding || t.phase == gripper::GraspPhase::kFailed;
  });
  const gripper::GraspTick& after_grasp = rig.grasp_tick();
  result.tilt_after_grasp_rad = tilt_of(world);
  if (after_grasp.phase != gripper::GraspPhase::kHolding) {
    result.failure = after_grasp.phase == gripper::GraspPhase::kFailed ? std::string(gripper::to_string(after_grasp.failure)) : "grasp_timeout";
    return result;
  }
  result.time_to_stable_s = world.time_s() - grasp_start_s;
  result.enveloping = after_grasp.enveloping;
  result.belt_travel_mm = after_grasp.belt_travel_mm;

  lift_and_judge(world, rig, context, object, config, result);
  return result;
}

/// The neighbours' places round a target at `xy` whose front row faces `towards_arm` (unit,
/// horizontal), bottles of `radius`: the row neighbours left and right and the three behind, each at
/// its own gap, each present with 1 - missing_probability. `row_gap_m`: the narrower gap to a row
/// neighbour that is there (+inf when neither is).
std::vector<TrialBottle> dense_block(const Eigen::Vector2d& xy, const Eigen::Vector2d& towards_arm, double radius, const GraspTrialConfig& config,
                                     std::mt19937_64& rng, double& row_gap_m) {
  std::uniform_real_distribution<double> gap(config.gap_min_m, config.gap_max_m);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const Eigen::Vector2d along(-towards_arm.y(), towards_arm.x());
  const double left = 2.0 * radius + gap(rng), right = 2.0 * radius + gap(rng), back = 2.0 * radius + gap(rng);
  const double back_left = 2.0 * radius + gap(rng), back_right = 2.0 * radius + gap(rng);
  const Eigen::Vector2d behind = xy - back * towards_arm;
  const std::vector<Eigen::Vector2d> places{xy - left * along, xy + right * along, behind, behind - back_left * along, behind + back_right * along};
  std::vector<TrialBottle> bottles;
  row_gap_m = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < places.size(); ++i) {
    if (unit(rng) < config.missing_probability) continue;
    bottles.push_back({.name = fmt::format("neighbour_{}", i), .xy = places[i]});
    if (i < 2) row_gap_m = std::min(row_gap_m, (i == 0 ? left : right) - 2.0 * radius);
  }
  return bottles;
}

const char* hand_name(const skills::HandShape& hand) {
  if (!hand.pre_shaped()) return "open";
  if (!hand.fingertip) return "pre_shaped";
  return "fingertip";
}

GraspTrialResult run_dense_trial(const std::filesystem::path& root, std::uint64_t seed, const GraspTrialConfig& config,
                                 const skills::PickPlaceConfig& skill_in) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  skills::PickPlaceConfig skill = skill_in;
  skill.target.pre_shape = config.pre_shape;
  skill.motion.lift_height_m = std::max(skill.motion.lift_height_m, config.lift_m);  // the lift must clear the neighbours
  if (!config.pull_in) skill.gripper.belt_speed_mm_s = 0.0;
  GraspTrialResult result;
  result.radius_m = config.radius_min_m + 0.5 * (unit(rng) + 1.0) * (config.radius_max_m - config.radius_min_m);
  const Eigen::Vector2d xy = config.nominal_xy + config.position_spread_m * Eigen::Vector2d(unit(rng), unit(rng));

  // The rows face the shoulder (where it stands at the sensing pose), turned at random.
  const robot::Model model = robot::Model::from_urdf_file(root / "models/apple/apple_iiwa14.urdf");
  robot::KinematicsData sensing(model);
  robot::forward_kinematics(model, skill.motion.q_sensing, sensing);
  const Eigen::Vector3d shoulder =
      sensing.T_root_link[static_cast<std::size_t>(model.link_index(catalog::load_catalog(root / "models/apple/catalog.yaml").arm.shoulder_link))]
          .translation();
  const double yaw = std::atan2(shoulder.y() - xy.y(), shoulder.x() - xy.x()) + config.rows_yaw_spread_rad * unit(rng);
  std::vector<TrialBottle> bottles = dense_block(xy, {std::cos(yaw), std::sin(yaw)}, result.radius_m, config, rng, result.row_gap_m);
  result.neighbours = static_cast<int>(bottles.size());
  const std::vector<TrialBottle> neighbours = bottles;
  bottles.push_back({.name = "bottle", .xy = xy});

  sim::World world(trial_scenario(root, seed, bottles, result.radius_m));
  TrialRig rig(world, model, skill, skill.gripper);
  const auto tally_neighbours = [&] {
    for (const TrialBottle& n : neighbours) {
      // The truck stands at the hall's origin: the trial's places are world and base coordinates alike.
      const Eigen::Vector3d p = world.T_world_body(n.name).translation();
      result.neighbour_shift_max_m = std::max(result.neighbour_shift_max_m, (p.head<2>() - n.xy).norm());
      if (tilt_of(world, n.name) > kFallenRad) ++result.neighbours_knocked_over;
    }
    return result;
  };
  perception::DetectionResult detection;
  if (!settle_and_detect(world, rig, skill, detection, result)) return result;
  int seen = -1;
  for (std::size_t i = 0; i < detection.cylinders.size(); ++i) {
    if ((detection.cylinders[i].center.head<2>() - xy).norm() < 0.03) seen = static_cast<int>(i);
  }
  if (seen < 0) {
    result.failure = "not_detected";
    return tally_neighbours();
  }

  // The skill's target choice among what was detected.
  const std::vector<skills::Candidate> ranked =
      skills::rank_targets(detection.cylinders, rig.p_shoulder(), {}, skill.interval, rig.geometry().fingers, skill.target);
  const auto chosen = std::find_if(ranked.begin(), ranked.end(), [&](const skills::Candidate& c) { return c.index == seen; });
  if (chosen->reason != skills::Reason::kNone) {
    result.failure = skills::to_string(chosen->reason);
    result.refusal = chosen->text;
    return tally_neighbours();
  }
  result.hand = hand_name(chosen->hand);
  result.pre_shape_rad = chosen->hand.pre_shape_rad;
  const perception::DetectedCylinder& target_cylinder = detection.cylinders[static_cast<std::size_t>(seen)];
  const Cylinder object = target_cylinder.cylinder();
  const skills::PickTarget target =
      skills::make_pick_target(object, target_cylinder.center, chosen->approach, chosen->sector, chosen->hand, false, skill);
  const skills::PickScene scene = skills::scene_around(detection.cylinders, seen, {}, skill, rig.geometry().finger_reach_m);
  PhaseContext context{.geometry = rig.geometry(), .config = skill, .scene = scene, .target = &target, .held = nullptr,
                       .slot = std::nullopt, .T_base_palm = rig.T_base_palm(), .after_failure = false};

  // The skill's pre-grasp with the hand open, the pre-shape there, and the approach: into the grasp
  // interval, held there inside_hold_s.
  const bool at_pre_grasp = rig.run(skills::pre_grasp_stack(context), skill.motion.move_timeout_s, [&](const control::ArmTickResult& r) {
    return skills::pre_grasp_reached(rig.kinematics(), *rig.move(), r.level_violation, target, skill.target);
  });
  if (!at_pre_grasp) {  // as the skill: the attempt ends here, before the fingers pre-shape among the goods
    result.failure = rig.driver_fault() ? "driver" : "pre_grasp_not_reached";
    return tally_neighbours();
  }
  rig.set_idle_opening(target.hand.pre_shape_rad);
  rig.hold(skill.gripper.opening_timeout_s, [&](const gripper::GraspTick&) {
    return rig.gripper_state().opening_rad >= target.hand.pre_shape_rad - skill.gripper.open_rad;
  });
  context.T_base_palm = rig.T_base_palm();
  double inside_since_s = -1.0;
  const bool inside = rig.run(skills::approach_stack(context), skill.motion.approach_timeout_s, [&](const control::ArmTickResult&) {
    if (!grasp::check(target.interval, rig.geometry().palm, rig.T_base_palm()).inside) {
      inside_since_s = -1.0;
      return false;
    }
    if (inside_since_s < 0.0) inside_since_s = world.time_s();
    return world.time_s() - inside_since_s >= skill.motion.inside_hold_s;
  });
  if (!inside) {
    result.failure = rig.driver_fault() ? "driver" : "approach_timeout";
    return tally_neighbours();
  }
  if (tilt_of(world) > kFallenRad) {
    result.failure = "knocked_over_in_approach";
    return tally_neighbours();
  }

  // The smart grasp with the arm still, then the skill's lift.
  const double grasp_start_s = world.time_s();
  rig.executor().grasp(1e3 * target.hand.min_pull_in_m);
  rig.hold(skill.gripper.closing_timeout_s + skill.gripper.pull_in_timeout_s + 1.0, [](const gripper::GraspTick& t) {
    return t.phase == gripper::GraspPhase::kHolding || t.phase == gripper::GraspPhase::kFailed;
  });
  result.tilt_after_grasp_rad = tilt_of(world);
  if (rig.grasp_tick().phase != gripper::GraspPhase::kHolding) {
    result.failure = rig.grasp_tick().phase == gripper::GraspPhase::kFailed ? std::string(gripper::to_string(rig.grasp_tick().failure))
                                                                            : "grasp_timeout";
    return tally_neighbours();
  }
  result.time_to_stable_s = world.time_s() - grasp_start_s;
  result.enveloping = rig.grasp_tick().enveloping;
  result.belt_travel_mm = rig.grasp_tick().belt_travel_mm;
  lift_and_judge(world, rig, context, object, config, result);
  return tally_neighbours();
}

}  // namespace

GraspTrialResult run_grasp_trial(const std::filesystem::path& root, std::uint64_t seed, const GraspTrialConfig& config,
                                 const skills::PickPlaceConfig& skill) {
  return config.scene == GraspScene::kDense ? run_dense_trial(root, seed, config, skill) : run_single_trial(root, seed, config, skill);
}

}  // namespace apple::eval
