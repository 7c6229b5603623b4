#include "apple/mission/grasp_trial.hpp"

#include <fmt/core.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "apple/control/arm_controller.hpp"
#include "apple/control/task_library.hpp"
#include "apple/grasp/interval.hpp"
#include "apple/gripper/grasp_executor.hpp"
#include "apple/perception/detector.hpp"
#include "apple/robot/kinematics.hpp"
#include "apple/sim/world.hpp"
#include "pick_place_shapes.hpp"

namespace apple::mission {
namespace {

constexpr double kFallenRad = 0.5;  // a bottle tilted more than this has fallen over

/// The storage pallet of the default scenario with one bottle on it, the arm at the sensing pose.
sim::Scenario trial_scenario(const std::filesystem::path& root, std::uint64_t seed, const Eigen::Vector2d& xy, double radius) {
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
      "objects:\n  - {{name: bottle, type: bottle, position: [{:.6f}, {:.6f}, 0.144], radius: {:.6f}}}\n",
      seed, xy.x(), xy.y(), radius);
  return sim::load_scenario(ConfigNode::parse(text, "grasp_trial.yaml"), root);
}

/// Drives the arm and gripper of `world` with one controller and executor, a tick per control period.
class TrialRig {
 public:
  TrialRig(sim::World& world, const robot::Model& model, const MissionConfig& mission, const gripper::GraspExecutorConfig& grasp)
      : world_(world),
        model_(model),
        mission_(mission),
        controller_(model, {.period = mission.motion.control_period_s}),
        executor_(grasp),
        kinematics_(model),
        palm_(model.link_index("palm")),
        steps_per_tick_(static_cast<int>(std::lround(mission.motion.control_period_s / world.timestep_s()))),
        qd_max_(model.velocity_limits()) {
    executor_.open();
  }

  enum class Move : std::uint8_t { kReached, kBlocked, kTimeout };

  /// The palm to `T_goal` (base frame): joint limits and, when given, `keep_clear` against the
  /// gripper body and the open fingertips on level 0, position and orientation with `move` on level 1, the
  /// working posture on level 2. kReached within `tolerance_m` and 3 × that in rad (per metre);
  /// kBlocked when the palm, short of that, has moved less than 1 mm in the last 0.2 s (pressed
  /// against the object, or held by a joint limit).
  Move move_palm(const Eigen::Isometry3d& T_goal, control::TaskDynamics move, double tolerance_m, double timeout_s,
                 const Capsule* keep_clear = nullptr) {
    controller_.clear();
    controller_.add(std::make_unique<control::JointPositionLimits>(mission_.safety.joint_limit_margin_rad), 0);
    controller_.add(std::make_unique<control::JointVelocityLimits>(mission_.safety.velocity_scale), 0);
    if (keep_clear != nullptr) {
      const control::TaskDynamics obstacle{.gain = mission_.safety.obstacle_gain};
      constexpr int kGripperCapsule = 8;
      controller_.add(std::make_unique<control::ObstacleDistance>(control::ModelCapsule{kGripperCapsule}, *keep_clear, 0.02), 0, obstacle);
      const gripper::FingerGeometry& f = mission_.finger;
      for (const double side : {1.0, -1.0}) {
        const control::LinkSphere tip{.link = palm_, .center_link = {f.pivot_x_m, side * (f.pivot_y_m + f.finger_length_m - 0.01), 0.0},
                                      .radius = f.pad_offset_m};
        controller_.add(std::make_unique<control::ObstacleDistance>(tip, *keep_clear, 0.02), 0, obstacle);
      }
    }
    controller_.add(std::make_unique<control::PointPosition>(control::LinkPoint{palm_, Eigen::Vector3d::Zero()}, T_goal.translation()), 1,
                    move);
    controller_.add(std::make_unique<control::FrameOrientation>(palm_, T_goal.linear()), 1, move);
    controller_.add(std::make_unique<control::Posture>(mission_.motion.q_work), 2, {.gain = mission_.motion.posture_gain});
    const double start_s = world_.time_s();
    Eigen::Vector3d p_window = T_base_palm().translation();
    double window_s = start_s;
    while (world_.time_s() < start_s + timeout_s) {
      const Eigen::Isometry3d T = T_base_palm();
      const double angle = Eigen::AngleAxisd(T.linear().transpose() * T_goal.linear()).angle();
      if ((T.translation() - T_goal.translation()).norm() < tolerance_m && angle < 3.0 * tolerance_m) return Move::kReached;
      if (world_.time_s() - window_s >= 0.2) {
        if ((T.translation() - p_window).norm() < 0.001) return Move::kBlocked;
        p_window = T.translation();
        window_s = world_.time_s();
      }
      const control::ArmTickResult& r = controller_.tick(arm_.q);
      if (r.status == control::TickStatus::kBadTask) return Move::kTimeout;
      tick(r.qdot);
    }
    return Move::kTimeout;
  }

  /// The mission's pre-grasp move (pick_place_stacks.cpp): the palm's approach axis towards the
  /// object's axis and its vertical axis along it on level 1 (within `interval`'s cones less the aim), the palm to `p_pre` on level 2,
  /// posture on level 3; the gripper body and the open-finger spheres 0.02 m off `object` on
  /// level 0. Returns true within 0.03 m with level 1 met.
  bool move_to_pre_grasp(const Eigen::Vector3d& p_pre, const Capsule& object, const grasp::CylinderInterval& interval,
                         control::TaskDynamics move, double timeout_s) {
    controller_.clear();
    controller_.add(std::make_unique<control::JointPositionLimits>(mission_.safety.joint_limit_margin_rad), 0);
    controller_.add(std::make_unique<control::JointVelocityLimits>(mission_.safety.velocity_scale), 0);
    const control::TaskDynamics obstacle{.gain = mission_.safety.obstacle_gain};
    const double clearance = mission_.target.pre_grasp_clearance_m;
    constexpr int kGripperCapsule = 8;
    controller_.add(std::make_unique<control::ObstacleDistance>(control::ModelCapsule{kGripperCapsule}, object, clearance), 0, obstacle);
    for (const control::LinkSphere& sphere : detail::open_finger_spheres(mission_.finger, palm_)) {
      controller_.add(std::make_unique<control::ObstacleDistance>(sphere, object, clearance), 0, obstacle);
    }
    const control::LinkPoint origin{palm_, Eigen::Vector3d::Zero()};
    const Eigen::Vector3d axis = (object.b - object.a).normalized();
    controller_.add(std::make_unique<control::AxisTowardsLine>(control::LinkAxis{palm_, Eigen::Vector3d::UnitX()}, origin,
                                                               Line{object.a, axis},
                                                               interval.approach_half_angle - mission_.aim.inside_angle),
                    1, move);
    controller_.add(std::make_unique<control::AxisInCone>(control::LinkAxis{palm_, Eigen::Vector3d::UnitZ()}, axis,
                                                          interval.vertical_half_angle - mission_.aim.inside_angle),
                    1, move);
    controller_.add(std::make_unique<control::PointPosition>(origin, p_pre), 2, move);
    controller_.add(std::make_unique<control::Posture>(mission_.motion.q_work), 3, {.gain = mission_.motion.posture_gain});
    const double end_s = world_.time_s() + timeout_s;
    while (world_.time_s() < end_s) {
      const control::ArmTickResult& r = controller_.tick(arm_.q);
      if (r.status == control::TickStatus::kBadTask) return false;
      if ((T_base_palm().translation() - p_pre).norm() < mission_.target.waypoint_tolerance_m && r.level_violation.size() > 1 &&
          r.level_violation[1] < 1e-3) {
        return true;
      }
      tick(r.qdot);
    }
    return false;
  }

  /// Steps with the arm still for `seconds`, or until `stop` (called with the executor's tick) says so.
  template <typename Stop>
  void hold(double seconds, Stop stop) {
    const double end_s = world_.time_s() + seconds;
    while (world_.time_s() < end_s && !stop(grasp_tick_)) tick(robot::JointVector::Zero(model_.dof()));
  }

  [[nodiscard]] Eigen::Isometry3d T_base_palm() {
    robot::forward_kinematics(model_, arm_.q, kinematics_);
    return kinematics_.T_root_link[static_cast<std::size_t>(palm_)];
  }
  [[nodiscard]] Eigen::Vector3d p_base_link(const std::string& link) {
    robot::forward_kinematics(model_, arm_.q, kinematics_);
    return kinematics_.T_root_link[static_cast<std::size_t>(model_.link_index(link))].translation();
  }
  void read() {
    (void)world_.arm().read(arm_);
    (void)world_.gripper().read(gripper_);
  }
  gripper::GraspExecutor& executor() { return executor_; }
  [[nodiscard]] const gripper::GraspTick& grasp_tick() const { return grasp_tick_; }

 private:
  void tick(const robot::JointVector& qd) {
    grasp_tick_ = executor_.tick(world_.time_s(), gripper_);
    gripper::GripperCommand g = grasp_tick_.command;
    if (grasp_tick_.phase == gripper::GraspPhase::kIdle) {  // keep the fingers open, as the mission does
      g = {.mode = gripper::OpeningMode::kPosition, .opening_current_mA = executor_.config().opening_current_mA, .opening_rad = 0.0,
           .belt_velocity_mm_s = {}};
    }
    (void)world_.arm().command({.mode = robot::ArmCommandMode::kVelocity, .q = {}, .qd = qd.cwiseMax(-qd_max_).cwiseMin(qd_max_)});
    (void)world_.gripper().command(g);
    for (int i = 0; i < steps_per_tick_; ++i) world_.step();
    read();
  }

  sim::World& world_;
  const robot::Model& model_;
  const MissionConfig& mission_;
  control::ArmController controller_;
  gripper::GraspExecutor executor_;
  robot::KinematicsData kinematics_;
  int palm_;
  int steps_per_tick_;
  robot::JointVector qd_max_;
  robot::ArmState arm_;
  gripper::GripperState gripper_;
  gripper::GraspTick grasp_tick_;
};

}  // namespace

GraspTrialResult run_grasp_trial(const std::filesystem::path& root, std::uint64_t seed, const GraspTrialConfig& config,
                                 const MissionConfig& mission) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  GraspTrialResult result;
  result.radius_m = config.radius_min_m + 0.5 * (unit(rng) + 1.0) * (config.radius_max_m - config.radius_min_m);
  const Eigen::Vector2d xy = config.nominal_xy + config.position_spread_m * Eigen::Vector2d(unit(rng), unit(rng));
  result.offset_m = config.offset_m * Eigen::Vector3d(unit(rng), unit(rng), unit(rng));
  result.yaw_offset_rad = config.offset_rad * unit(rng);

  sim::World world(trial_scenario(root, seed, xy, result.radius_m));
  const robot::Model model = robot::Model::from_urdf_file(world.scenario().urdf);
  gripper::GraspExecutorConfig grasp = mission.gripper;
  if (!config.pull_in) grasp.belt_speed_mm_s = 0.0;
  TrialRig rig(world, model, mission, grasp);
  rig.read();
  rig.hold(0.3, [](const gripper::GraspTick&) { return false; });  // fingers open, goods settled

  // Detect through the noisy palm camera at the sensing pose.
  perception::DepthFrame frame;
  if (world.palm_camera().capture(frame) != perception::DepthCameraStatus::kOk) {
    result.failure = "camera";
    return result;
  }
  perception::DetectorWorkspace workspace;
  const perception::DetectionResult detection = perception::detect_objects(frame.cloud, frame.T_base_camera, mission.detector, workspace);
  const perception::DetectedCylinder* seen = nullptr;
  for (const perception::DetectedCylinder& c : detection.cylinders) {
    if ((c.center.head<2>() - xy).norm() < 0.05) seen = &c;
  }
  if (seen == nullptr) {
    result.failure = "not_detected";
    return result;
  }

  // The nominal palm pose as the mission aims: inside the shell by the aim, low in the interval,
  // approach axis horizontal towards the axis from the shoulder's side, palm z up; then the offset.
  const Cylinder object{.base = seen->center - 0.5 * seen->height * seen->axis, .axis = seen->axis, .radius = seen->radius, .height = seen->height};
  const grasp::CylinderInterval interval = grasp::make_cylinder_interval(object, 0.5 * seen->radius * seen->radius, mission.interval);
  Eigen::Vector3d to_shoulder = rig.p_base_link("iiwa_link_2") - seen->center;
  to_shoulder.z() = 0.0;
  const Eigen::Vector3d a = to_shoulder.normalized();  // axis to palm
  const double rho = interval.inner_radius + mission.aim.inside;
  const double z_grasp = interval.axial_low + mission.target.grasp_above_low_plane_m;
  Eigen::Isometry3d T_goal = Eigen::Isometry3d::Identity();
  Eigen::Matrix3d R;
  R.col(0) = -a;
  R.col(2) = Eigen::Vector3d::UnitZ();
  R.col(1) = R.col(2).cross(R.col(0));
  T_goal.linear() = Eigen::AngleAxisd(result.yaw_offset_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix() * R;
  T_goal.translation() = object.base + z_grasp * object.axis + rho * a + result.offset_m;
  Eigen::Isometry3d T_pre = T_goal;
  T_pre.translation() -= config.pre_grasp_back_m * T_goal.linear().col(0);

  // To the pre-grasp point as the mission goes there (cones, the bottle kept clear), turn to the
  // disturbed orientation, then in along the approach axis; pressing against the bottle at the end
  // (an offset towards it) is where a real palm would stop too.
  const Capsule bottle{.a = object.base, .b = object.base + object.height * object.axis, .radius = object.radius};
  // The mission's dynamics: among the goods to the pre-grasp pose and for the lift, its interval
  // gains for the last bit.
  const control::TaskDynamics move{.gain = mission.motion.near_goods_gain, .max_rate = mission.motion.near_goods_max_rate};
  const control::TaskDynamics approach{.gain = mission.motion.interval_gain, .max_rate = mission.motion.interval_max_rate};
  if (!rig.move_to_pre_grasp(T_pre.translation(), bottle, interval, move, config.approach_timeout_s) ||
      rig.move_palm(T_pre, approach, 0.01, config.approach_timeout_s) == TrialRig::Move::kTimeout ||
      rig.move_palm(T_goal, approach, 0.003, config.approach_timeout_s) == TrialRig::Move::kTimeout) {
    result.failure = "approach_timeout";
    return result;
  }

  // A bottle the approach pushed over is not the grasp's failure: reported apart.
  if (std::acos(std::clamp(world.T_world_body("bottle").linear()(2, 2), -1.0, 1.0)) > kFallenRad) {
    result.failure = "knocked_over_in_approach";
    return result;
  }

  // Smart grasp with the arm still.
  const double grasp_start_s = world.time_s();
  rig.executor().grasp();
  rig.hold(mission.gripper.closing_timeout_s + mission.gripper.pull_in_timeout_s + 1.0, [](const gripper::GraspTick& t) {
    return t.phase == gripper::GraspPhase::kHolding || t.phase == gripper::GraspPhase::kFailed;
  });
  const gripper::GraspTick& after_grasp = rig.grasp_tick();
  result.tilt_after_grasp_rad = std::acos(std::clamp(world.T_world_body("bottle").linear()(2, 2), -1.0, 1.0));
  if (after_grasp.phase != gripper::GraspPhase::kHolding) {
    result.failure = after_grasp.phase == gripper::GraspPhase::kFailed ? std::string(gripper::to_string(after_grasp.failure)) : "grasp_timeout";
    return result;
  }
  result.time_to_stable_s = world.time_s() - grasp_start_s;
  result.enveloping = after_grasp.enveloping;
  result.belt_travel_mm = after_grasp.belt_travel_mm;

  // Lift and hold: the bottle must come along with the palm.
  const double z_bottle_before = world.T_world_body("bottle").translation().z();
  const double z_palm_before = rig.T_base_palm().translation().z();
  Eigen::Isometry3d T_lift = rig.T_base_palm();
  T_lift.translation().z() += config.lift_m;
  (void)rig.move_palm(T_lift, move, 0.01, config.approach_timeout_s);  // judged by the rises below
  rig.hold(config.hold_s, [](const gripper::GraspTick& t) { return t.phase == gripper::GraspPhase::kFailed; });
  const double palm_rise = rig.T_base_palm().translation().z() - z_palm_before;
  const double bottle_rise = world.T_world_body("bottle").translation().z() - z_bottle_before;
  if (rig.grasp_tick().phase != gripper::GraspPhase::kHolding) {
    result.failure = std::string(gripper::to_string(rig.grasp_tick().failure));
  } else if (palm_rise < config.min_lift_m) {
    result.failure = "lift_not_reached";
  } else if (palm_rise - bottle_rise > config.max_slide_m) {
    result.failure = "slid_in_hand";
  } else {
    result.success = true;
  }
  return result;
}

}  // namespace apple::mission
