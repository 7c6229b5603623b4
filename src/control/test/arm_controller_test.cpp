#include "apple/control/arm_controller.hpp"

#include <gtest/gtest.h>

#include <random>

#include "apple/testing/allocation_counter.hpp"
#include "apple/control/task_library.hpp"

namespace apple::control {
namespace {

const std::string kUrdfPath = std::string(APPLE_SOURCE_ROOT) + "/models/apple/apple_iiwa14.urdf";

class Controller : public ::testing::Test {
 protected:
  robot::Model model = robot::Model::from_urdf_file(kUrdfPath);
  int palm = model.link_index("palm");
  JointVector q_home = (JointVector(7) << 0.0, 0.6, 0.0, -1.2, 0.0, 0.8, 0.0).finished();

  Eigen::Vector3d palm_position(const JointVector& q) {
    robot::KinematicsData data(model);
    robot::forward_kinematics(model, q, data);
    return data.T_root_link[static_cast<std::size_t>(palm)].translation();
  }
};

/// Integrates qdot for `seconds` at the controller's period; returns the final q.
JointVector integrate(ArmController& controller, JointVector q, double seconds, double dt) {
  for (int step = 0; step < static_cast<int>(seconds / dt); ++step) {
    const auto& result = controller.tick(q);
    EXPECT_NE(result.status, TickStatus::kBadTask);
    q += result.qdot * dt;
  }
  return q;
}

TEST_F(Controller, ReachesAPositionTargetWithinLimits) {
  ArmController controller(model, {.period = 0.002});
  controller.add(std::make_unique<JointPositionLimits>(), 0);
  controller.add(std::make_unique<JointVelocityLimits>(), 0);
  const Eigen::Vector3d target = palm_position(q_home) + Eigen::Vector3d(0.1, -0.1, 0.05);
  controller.add(std::make_unique<PointPosition>(LinkPoint{palm}, target), 1, {.gain = 2.0});
  controller.add(std::make_unique<Posture>(q_home), 2, {.gain = 0.5});
  const auto q = integrate(controller, q_home, 5.0, 0.002);
  EXPECT_LE((palm_position(q) - target).norm(), 1e-3);
  EXPECT_EQ(controller.levels(), 3);
}

TEST_F(Controller, TasksCanBeAddedRemovedAndReprioritised) {
  ArmController controller(model);
  const auto limits = controller.add(std::make_unique<JointVelocityLimits>(), 0);
  const auto position = controller.add(std::make_unique<PointPosition>(LinkPoint{palm}, palm_position(q_home)), 5);
  EXPECT_EQ(controller.tick(q_home).status, TickStatus::kOk);
  EXPECT_EQ(controller.levels(), 2);
  const auto posture = controller.add(std::make_unique<Posture>(q_home), 7);
  (void)controller.tick(q_home);
  EXPECT_EQ(controller.levels(), 3);
  controller.set_level(posture, 5);  // share a level with the position task
  (void)controller.tick(q_home);
  EXPECT_EQ(controller.levels(), 2);
  EXPECT_EQ(controller.stack().levels[1].general_rows(), 3 + 7);
  controller.remove(position);
  (void)controller.tick(q_home);
  EXPECT_EQ(controller.stack().levels[1].general_rows(), 7);
  controller.get<PointPosition>(controller.add(std::make_unique<PointPosition>(LinkPoint{palm}, Eigen::Vector3d::Zero()), 1))
      .set_target(palm_position(q_home));
  EXPECT_EQ(controller.name(limits), "joint velocity limits");
  EXPECT_THROW(controller.remove(position), std::out_of_range);
}

TEST_F(Controller, AnUnchangedTickAllocatesNothing) {
  ArmController controller(model);
  controller.add(std::make_unique<JointPositionLimits>(), 0);
  controller.add(std::make_unique<JointVelocityLimits>(), 0);
  controller.add(std::make_unique<ObstacleDistance>(ModelCapsule{5}, Plane::through(Eigen::Vector3d(0, 0, 0.1), Eigen::Vector3d::UnitZ()), 0.05), 0);
  controller.add(std::make_unique<PointPosition>(LinkPoint{palm}, palm_position(q_home) + Eigen::Vector3d(0.1, 0, 0)), 1);
  controller.add(std::make_unique<Posture>(q_home), 2);
  (void)controller.tick(q_home);  // lays out the stack: allocates
  const auto before = apple::testing::allocation_count();
  JointVector q = q_home;
  for (int i = 0; i < 50; ++i) q += controller.tick(q).qdot * 0.001;
  EXPECT_EQ(apple::testing::allocation_count(), before);
}

TEST_F(Controller, ANanTargetIsReportedWithItsTask) {
  ArmController controller(model);
  controller.add(std::make_unique<JointVelocityLimits>(), 0);
  const auto bad = controller.add(std::make_unique<PointPosition>(LinkPoint{palm}, Eigen::Vector3d::Constant(NAN)), 1);
  const auto& result = controller.tick(q_home);
  EXPECT_EQ(result.status, TickStatus::kBadTask);
  EXPECT_EQ(result.bad_task, bad);
  EXPECT_TRUE(result.qdot.isZero());
}

TEST_F(Controller, DumpedStackReplaysToTheSameSolution) {
  ArmController controller(model);
  controller.add(std::make_unique<JointPositionLimits>(), 0);
  controller.add(std::make_unique<JointVelocityLimits>(), 0);
  controller.add(std::make_unique<PointPosition>(LinkPoint{palm}, palm_position(q_home) + Eigen::Vector3d(0.2, 0, 0)), 3);
  controller.add(std::make_unique<Posture>(q_home), 9);
  const JointVector qdot = controller.tick(q_home).qdot;

  const hqp::StackFile replayed = hqp::parse_stack_json(hqp::to_stack_json(controller.stack_file()));
  EXPECT_EQ(replayed.variable_names[3], "iiwa_joint_4");
  EXPECT_EQ(replayed.level_names[1], "priority 3");
  EXPECT_EQ(replayed.row_names[1][2], "point position[2]");
  EXPECT_EQ(replayed.row_names[0][7], "joint velocity limits[0]");  // bounds follow general rows
  hqp::HqpWorkspace workspace(7, 20, 3);
  const hqp::HqpResult& result = hqp::solve(replayed.stack, workspace);
  ASSERT_EQ(result.status, hqp::HqpStatus::kSolved);
  for (int j = 0; j < 7; ++j) EXPECT_NEAR(result.x[static_cast<std::size_t>(j)], qdot[j], 1e-12);
}

}  // namespace
}  // namespace apple::control
