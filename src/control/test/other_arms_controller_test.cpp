// The same ArmController, unchanged, on two robots other than the APPLE arm: the 6-DoF arm of
// models/examples/arm6.urdf and the iiwa on a planar base of models/examples/iiwa14_on_base.urdf
// (10 DoF), integrated kinematically (q += qdot dt). A tool pose target taken from the forward
// kinematics of another random configuration is reached from seeded random starts while the joint
// position and velocity limits hold on every tick; on the base the base joints carry the tool where
// the arm alone cannot reach; on the 6-DoF arm a wall is never closer than its margin; a posture of
// the wrong size is reported.
//
// Which targets a reactive controller can be asked to reach: it follows the tool error downhill, so
// it converges to the target's inverse-kinematics branch only from inside that branch's basin. The
// 6-DoF arm has no redundancy to get around a joint limit or a singularity on the way, so its targets
// come from a configuration within 0.5 rad per joint of the start, both away from singularities;
// the 10-DoF robot's from anywhere within 1 rad per joint. From unrelated starts and targets
// (LimitsHoldForUnrelatedStartsAndTargets) convergence is not expected, but the limits still hold.

#include <gtest/gtest.h>

#include <Eigen/SVD>

#include <algorithm>
#include <cmath>
#include <exception>
#include <iostream>
#include <random>
#include <string>
#include <vector>

#include "apple/control/arm_controller.hpp"
#include "apple/control/task_library.hpp"
#include "apple/control/task_stack.hpp"
#include "apple/core/se3.hpp"
#include "apple/testing/kinematics_fixtures.hpp"

namespace apple::control {
namespace {

constexpr unsigned kSeed = 4242;
constexpr int kStarts = 50;
constexpr double kDt = 0.002;                   // s: ArmControllerConfig::period and the integration step
constexpr double kSeconds = 10.0;               // simulated time allowed to converge
constexpr double kPositionTolerance = 1e-3;     // m
constexpr double kOrientationTolerance = 0.01;  // rad
// Configurations the targets come from keep this far (rad or m) inside every limit: outside the
// 0.05 margin at which JointPositionLimits stops a joint.
constexpr double kInset = 0.1;
// |qdot| may exceed a velocity limit by this fraction: the solver's warm-started active set has been
// seen to leave a bound by ~4e-9 rad/s (reported; a cold solve of the same stack does not).
constexpr double kSpeedTolerance = 1e-8;

std::string model_path(const std::string& file) { return std::string(APPLE_SOURCE_ROOT) + "/models/" + file; }

/// Uniform in [lower + inset, upper - inset] per joint.
/// q plus a uniform perturbation of up to `spread` per joint, kept kInset inside the limits.
JointVector perturbed(const robot::Model& model, const JointVector& q, double spread, std::mt19937& rng) {
  std::uniform_real_distribution<double> delta(-spread, spread);
  JointVector out = q;
  for (int j = 0; j < model.dof(); ++j) {
    out[j] = std::clamp(q[j] + delta(rng), model.limits(j).lower + kInset, model.limits(j).upper - kInset);
  }
  return out;
}

/// Smallest singular value of the tool's frame Jacobian (6 x dof) at q: how far q is from a
/// configuration where the tool pose loses a direction (m and rad rows mixed, as the tasks see them).
double tool_conditioning(const robot::Model& model, int tool, const JointVector& q) {
  robot::KinematicsData data(model);
  robot::forward_kinematics(model, q, data);
  robot::Jacobian J;
  robot::frame_jacobian(model, data, tool, J);
  const Eigen::MatrixXd J_dense = J;
  return Eigen::JacobiSVD<Eigen::MatrixXd>(J_dense).singularValues().minCoeff();
}

struct ToolPose {
  Eigen::Vector3d p;  // m, root frame
  Eigen::Matrix3d R;  // R_root_tool
};

ToolPose tool_pose(const robot::Model& model, int tool, const JointVector& q) {
  robot::KinematicsData data(model);
  robot::forward_kinematics(model, q, data);
  const Eigen::Isometry3d& T = data.T_root_link[static_cast<std::size_t>(tool)];
  return {T.translation(), T.linear()};
}

/// Joint position and velocity limits at level 0, tool position and orientation at level 1, posture
/// at level 2. The same recipe for every robot: nothing in it knows the number of joints.
TaskStack reach_stack(int tool, const ToolPose& target, const JointVector& q_posture) {
  TaskStack stack;
  stack.add(std::make_unique<JointPositionLimits>(), 0);
  stack.add(std::make_unique<JointVelocityLimits>(), 0);
  stack.add(std::make_unique<PointPosition>(LinkPoint{tool}, target.p), 1, {.gain = 2.0, .max_rate = 0.5});
  stack.add(std::make_unique<FrameOrientation>(tool, target.R), 1, {.gain = 2.0, .max_rate = 1.0});
  stack.add(std::make_unique<Posture>(q_posture), 2, {.gain = 0.5});
  return stack;
}

/// What one closed-loop run did.
struct ReachRun {
  bool converged = false;
  double seconds = kSeconds;        // simulated time to reach both tolerances
  double position_error = 0.0;      // m, at the end
  double orientation_error = 0.0;   // rad, at the end
  double worst_limit_excess = 0.0;  // rad or m beyond a position limit, over every tick
  double worst_speed_ratio = 0.0;   // max |qdot_j| / velocity limit over every tick
  int bad_ticks = 0;                // ticks that were not kOk
  JointVector q;                    // final configuration
};

/// Ticks and integrates from q until the tool is within both tolerances of `target` or kSeconds
/// have passed (or, with `stop_at_target` false, for all of kSeconds). `on_tick(q)` sees every
/// configuration reached.
template <typename OnTick>
ReachRun run_to(ArmController& controller, const robot::Model& model, int tool, JointVector q, const ToolPose& target,
                OnTick on_tick, bool stop_at_target = true) {
  ReachRun run;
  robot::KinematicsData data(model);
  const int steps = static_cast<int>(std::lround(kSeconds / kDt));
  for (int step = 1; step <= steps; ++step) {
    const ArmTickResult& result = controller.tick(q);
    if (result.status != TickStatus::kOk) ++run.bad_ticks;
    for (int j = 0; j < model.dof(); ++j) {
      run.worst_speed_ratio = std::max(run.worst_speed_ratio, std::abs(result.qdot[j]) / model.limits(j).velocity);
    }
    q += result.qdot * kDt;
    for (int j = 0; j < model.dof(); ++j) {
      run.worst_limit_excess =
          std::max({run.worst_limit_excess, model.limits(j).lower - q[j], q[j] - model.limits(j).upper});
    }
    on_tick(q);
    robot::forward_kinematics(model, q, data);
    const Eigen::Isometry3d& T = data.T_root_link[static_cast<std::size_t>(tool)];
    run.position_error = (T.translation() - target.p).norm();
    run.orientation_error = rotation_log(T.linear() * target.R.transpose()).norm();
    if (!run.converged && run.position_error < kPositionTolerance && run.orientation_error < kOrientationTolerance) {
      run.converged = true;
      run.seconds = step * kDt;
      if (stop_at_target) break;
    }
  }
  run.q = q;
  return run;
}

/// Statistics over the starts, printed for the log.
struct Summary {
  int converged = 0;
  std::vector<double> seconds;
  double worst_limit_excess = 0.0;
  double worst_speed_ratio = 0.0;
  int bad_ticks = 0;

  void add(const ReachRun& run) {
    converged += run.converged ? 1 : 0;
    seconds.push_back(run.seconds);
    worst_limit_excess = std::max(worst_limit_excess, run.worst_limit_excess);
    worst_speed_ratio = std::max(worst_speed_ratio, run.worst_speed_ratio);
    bad_ticks += run.bad_ticks;
  }
  void print(const std::string& label) {
    std::sort(seconds.begin(), seconds.end());
    std::cout << label << ": " << converged << "/" << seconds.size() << " converged, time median "
              << seconds[seconds.size() / 2] << " s, max " << seconds.back() << " s; worst limit excess "
              << worst_limit_excess << ", worst |qdot|/limit - 1 " << worst_speed_ratio - 1.0 << ", ticks not ok "
              << bad_ticks << "\n";
  }
};

void expect_limits_held(const ReachRun& run, int start) {
  EXPECT_LE(run.worst_limit_excess, 0.0) << "start " << start;
  EXPECT_LE(run.worst_speed_ratio, 1.0 + kSpeedTolerance) << "start " << start;
  EXPECT_EQ(run.bad_ticks, 0) << "start " << start;
}

void expect_converged_within_limits(const ReachRun& run, int start) {
  EXPECT_TRUE(run.converged) << "start " << start << ": position error " << run.position_error
                             << " m, orientation error " << run.orientation_error << " rad";
  expect_limits_held(run, start);
}

/// Unrelated starts anywhere within the limits (inside JointPositionLimits' margin too) and targets
/// from unrelated configurations: whether the tool gets there is printed, not asserted; the joint
/// limits and velocity limits hold on every tick regardless.
void expect_limits_hold_for_unrelated_targets(const robot::Model& model, int tool, unsigned seed,
                                              const std::string& label) {
  std::mt19937 rng(seed);
  SCOPED_TRACE("seed " + std::to_string(seed));
  Summary summary;
  for (int start = 0; start < kStarts; ++start) {
    const JointVector q0 = apple::testing::random_configuration(model, rng);
    const ToolPose target = tool_pose(model, tool, apple::testing::random_configuration(model, rng, kInset));
    ArmController controller(model, {.period = kDt});
    controller.load(reach_stack(tool, target, q0));
    const ReachRun run = run_to(controller, model, tool, q0, target, [](const JointVector&) {}, false);
    expect_limits_held(run, start);
    summary.add(run);
  }
  summary.print(label + ", unrelated targets");
}

class Arm6Controller : public ::testing::Test {
 protected:
  robot::Model model = robot::Model::from_urdf_file(model_path("examples/arm6.urdf"));
  int tool = model.link_index("tool0");
  static constexpr double kSpread = 0.5;          // rad per joint between start and target configurations
  static constexpr double kMinConditioning = 0.1;  // of start and target, see tool_conditioning()
};

TEST_F(Arm6Controller, ReachesToolPosesFromRandomStartsWithinTheLimits) {
  ASSERT_EQ(model.dof(), 6);
  std::mt19937 rng(kSeed);
  SCOPED_TRACE("seed " + std::to_string(kSeed));
  Summary summary;
  for (int start = 0; start < kStarts; ++start) {
    JointVector q0, q_target;
    do {
      q0 = apple::testing::random_configuration(model, rng, kInset);
      q_target = perturbed(model, q0, kSpread, rng);
    } while (tool_conditioning(model, tool, q0) < kMinConditioning ||
             tool_conditioning(model, tool, q_target) < kMinConditioning);
    const ToolPose target = tool_pose(model, tool, q_target);
    ArmController controller(model, {.period = kDt});
    controller.load(reach_stack(tool, target, q0));
    const ReachRun run = run_to(controller, model, tool, q0, target, [](const JointVector&) {});
    ASSERT_EQ(controller.stack().n, 6);
    expect_converged_within_limits(run, start);
    summary.add(run);
  }
  summary.print("arm6 reach");
  EXPECT_EQ(summary.converged, kStarts);
}

TEST_F(Arm6Controller, LimitsHoldForUnrelatedStartsAndTargets) {
  expect_limits_hold_for_unrelated_targets(model, tool, kSeed + 1, "arm6");
}

/// A wall 0.45 m in front of the arm (the plane x = 0.45, the arm on the x < 0.45 side) and the tool
/// capsule kept 5 cm from it at level 0; the tool is sent 0.6 m along x, behind the wall. The capsule
/// never comes closer than the margin.
TEST_F(Arm6Controller, KeepsTheToolCapsuleOffAWall) {
  const Plane wall{.normal = -Eigen::Vector3d::UnitX(), .offset = -0.45};  // signed distance 0.45 - x
  constexpr double kMargin = 0.05;
  const int capsule = robot::capsules_on_links(model, {"wrist_3_link"}).front();
  robot::KinematicsData data(model);
  const auto wall_distance = [&](const JointVector& q) {
    robot::forward_kinematics(model, q, data);
    const Capsule c = robot::capsule_in_root(model, data, capsule);
    return std::min(wall.signed_distance(c.a), wall.signed_distance(c.b)) - c.radius;
  };
  std::mt19937 rng(kSeed + 2);
  SCOPED_TRACE("seed " + std::to_string(kSeed + 2));
  double closest = INFINITY;
  int pressed = 0;
  for (int start = 0; start < kStarts; ++start) {
    JointVector q0;
    do {
      q0 = apple::testing::random_configuration(model, rng, kInset);
    } while (tool_conditioning(model, tool, q0) < kMinConditioning || wall_distance(q0) < kMargin + 0.02 ||
             wall_distance(q0) > 0.3);
    const ToolPose start_pose = tool_pose(model, tool, q0);
    const ToolPose target{start_pose.p + Eigen::Vector3d(0.6, 0.0, 0.0), start_pose.R};
    ASSERT_LT(wall.signed_distance(target.p), 0.0) << "start " << start << ": the target is not behind the wall";

    ArmController controller(model, {.period = kDt});
    TaskStack stack = reach_stack(tool, target, q0);
    stack.add(std::make_unique<ObstacleDistance>(ModelCapsule{capsule}, wall, kMargin), 0, {.gain = 2.0});
    controller.load(std::move(stack));
    double run_closest = INFINITY;
    const ReachRun run = run_to(controller, model, tool, q0, target,
                                [&](const JointVector& q) { run_closest = std::min(run_closest, wall_distance(q)); });
    EXPECT_FALSE(run.converged) << "start " << start << ": the tool passed the wall";
    EXPECT_GE(run_closest, kMargin - 1e-3) << "start " << start;
    expect_limits_held(run, start);
    pressed += run_closest < kMargin + 5e-3 ? 1 : 0;  // the wall bound was reached, so it was tested
    closest = std::min(closest, run_closest);
  }
  std::cout << "arm6 wall: closest capsule distance " << closest << " m (margin " << kMargin << "), " << pressed
            << "/" << kStarts << " runs came within 5 mm of the margin\n";
  // The wall bound was active, so tested, in nearly every run; a run may instead stop short on a
  // joint limit's margin (a local minimum of the tool error: the arm has no redundancy to go around).
  EXPECT_GE(pressed, kStarts * 9 / 10);
}

/// A Posture written for the 7-DoF APPLE arm on the 6-DoF model: its rows do not match the model's
/// joints. The controller must say so (an exception naming both sizes when the task is added or
/// ticked, or kBadTask naming the posture), not read past the end of q.
TEST_F(Arm6Controller, APostureOfTheWrongSizeIsReported) {
  ArmController controller(model, {.period = kDt});
  controller.add(std::make_unique<JointVelocityLimits>(), 0);
  const JointVector q_ref7 = (JointVector(7) << 0.0, 0.6, 0.0, -1.2, 0.0, 0.8, 0.0).finished();
  try {
    controller.add(std::make_unique<Posture>(q_ref7), 1);
    FAIL() << "a 7-value posture was added to a 6-joint model";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("7 joint values"), std::string::npos) << what;
    EXPECT_NE(what.find("6 joints"), std::string::npos) << what;
  }
}

TEST_F(Arm6Controller, TheStackFileNeedsATickAfterTheTasksChanged) {
  ArmController controller(model, {.period = kDt});
  controller.add(std::make_unique<JointVelocityLimits>(), 0);
  EXPECT_THROW((void)controller.stack_file(), std::logic_error);
  (void)controller.tick(JointVector::Constant(6, 0.3));
  EXPECT_EQ(controller.stack_file().variable_names.size(), 6U);
}

class BaseArmController : public ::testing::Test {
 protected:
  robot::Model model = robot::Model::from_urdf_file(model_path("examples/iiwa14_on_base.urdf"));
  int tool = model.link_index("tcp");
  static constexpr int kBaseJoints = 3;  // x, y, yaw: joints 0 to 2
};

/// Targets from a configuration within 1 (m or rad) per joint of the start (at the base's
/// 1 m/s the whole body can get there in the time allowed).
TEST_F(BaseArmController, ReachesToolPosesFromRandomStartsWithinTheLimits) {
  ASSERT_EQ(model.dof(), 10);
  std::mt19937 rng(kSeed + 3);
  SCOPED_TRACE("seed " + std::to_string(kSeed + 3));
  Summary summary;
  double largest_base_motion = 0.0;
  for (int start = 0; start < kStarts; ++start) {
    const JointVector q0 = apple::testing::random_configuration(model, rng, kInset);
    const ToolPose target = tool_pose(model, tool, perturbed(model, q0, 1.0, rng));
    ArmController controller(model, {.period = kDt});
    controller.load(reach_stack(tool, target, q0));
    const ReachRun run = run_to(controller, model, tool, q0, target, [](const JointVector&) {});
    ASSERT_EQ(controller.stack().n, 10);
    expect_converged_within_limits(run, start);
    summary.add(run);
    largest_base_motion = std::max(largest_base_motion, (run.q - q0).head(kBaseJoints).cwiseAbs().maxCoeff());
  }
  summary.print("iiwa14 on base reach");
  std::cout << "iiwa14 on base reach: largest base joint motion " << largest_base_motion << "\n";
  EXPECT_EQ(summary.converged, kStarts);
}

TEST_F(BaseArmController, LimitsHoldForUnrelatedStartsAndTargets) {
  expect_limits_hold_for_unrelated_targets(model, tool, kSeed + 4, "iiwa14 on base");
}

/// The tool sent 2 m further along x, orientation kept, with the arm reaching forward. The iiwa's
/// shoulder (the origin of iiwa_link_2, on joint 1's axis, so fixed on the base) reaches at most the
/// summed link offsets from it to the tool (triangle inequality); the base must therefore carry the
/// shoulder at least |target - shoulder| - reach, which the arm joints cannot do.
TEST_F(BaseArmController, TheBaseCarriesTheToolBeyondTheArmsReach) {
  const int shoulder = model.link_index("iiwa_link_2");
  double reach = 0.0;
  for (int link = tool; link != shoulder; link = model.link(link).parent) {
    reach += model.link(link).T_parent_joint.translation().norm();
  }
  std::mt19937 rng(kSeed + 5);
  SCOPED_TRACE("seed " + std::to_string(kSeed + 5));
  std::uniform_real_distribution<double> base_x(-4.0, 2.0), base_y(-4.0, 4.0), base_yaw(-0.5, 0.5), arm(-0.3, 0.3);
  const double q_arm_forward[] = {0.0, 0.6, 0.0, -1.2, 0.0, 0.8, 0.0};
  robot::KinematicsData data(model);
  const auto shoulder_position = [&](const JointVector& q) {
    robot::forward_kinematics(model, q, data);
    return Eigen::Vector3d(data.T_root_link[static_cast<std::size_t>(shoulder)].translation());
  };
  Summary summary;
  constexpr int kRuns = 10;
  for (int start = 0; start < kRuns; ++start) {
    JointVector q0(model.dof());
    q0 << base_x(rng), base_y(rng), base_yaw(rng), 0, 0, 0, 0, 0, 0, 0;
    for (int j = 0; j < 7; ++j) q0[kBaseJoints + j] = q_arm_forward[j] + arm(rng);
    const ToolPose start_pose = tool_pose(model, tool, q0);
    const ToolPose target{start_pose.p + Eigen::Vector3d(2.0, 0.0, 0.0), start_pose.R};
    const Eigen::Vector3d shoulder_start = shoulder_position(q0);
    const double must_travel = (target.p - shoulder_start).norm() - reach;
    ASSERT_GT(must_travel, 0.5) << "start " << start << ": the arm alone could nearly reach the target";

    ArmController controller(model, {.period = kDt});
    controller.load(reach_stack(tool, target, q0));
    const ReachRun run = run_to(controller, model, tool, q0, target, [](const JointVector&) {});
    expect_converged_within_limits(run, start);
    summary.add(run);
    const double travelled = (shoulder_position(run.q) - shoulder_start).norm();
    EXPECT_GE(travelled, must_travel - kPositionTolerance) << "start " << start;
    std::cout << "start " << start << ": the base carried the shoulder " << travelled << " m (at least "
              << must_travel << " m needed), base x " << run.q[0] - q0[0] << " m\n";
  }
  summary.print("iiwa14 on base, tool 2 m away");
  EXPECT_EQ(summary.converged, kRuns);
}

}  // namespace
}  // namespace apple::control
