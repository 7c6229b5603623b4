// robot::Model and its kinematics on robots other than the APPLE arm: a 6-DoF spherical-wrist arm
// (models/examples/arm6.urdf) and the iiwa on a 3-DoF planar base (models/examples/iiwa14_on_base.urdf,
// 10 DoF). Each loads with its joints in chain order and its limits as written, its forward
// kinematics agree with orocos-kdl built from the same URDF, its Jacobians with central finite
// differences; a model with more actuated joints than JointVector's capacity is rejected.

#include <gtest/gtest.h>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacsolver.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iostream>
#include <numbers>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "apple/core/se3.hpp"
#include "apple/robot/kdl_chain.hpp"
#include "apple/robot/kinematics.hpp"
#include "apple/testing/kinematics_fixtures.hpp"

namespace apple::robot {
namespace {

constexpr unsigned kSeed = 20260611;
constexpr int kConfigurations = 500;

std::string model_path(const std::string& file) { return std::string(APPLE_SOURCE_ROOT) + "/models/" + file; }

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

double deg(double degrees) { return degrees * std::numbers::pi / 180.0; }

const Eigen::Isometry3d& pose(const Model& model, const KinematicsData& data, const std::string& link) {
  return data.T_root_link[static_cast<std::size_t>(model.link_index(link))];
}

/// One robot under test, with what its URDF says.
struct RobotCase {
  std::string label;    // test name suffix
  std::string file;     // under models/
  std::string root;     // root link: the KDL chain's base
  std::string tool;     // tool frame: the KDL chain's tip
  std::vector<std::string> joints;  // actuated joints in chain order
  std::vector<JointLimits> limits;  // as written in the URDF
  std::string point_link;           // a link carrying an arbitrary point for the point Jacobian
  Eigen::Vector3d p_link;           // that point, in its link frame
  std::size_t capsules = 0;         // collision cylinders in the URDF
};

void PrintTo(const RobotCase& robot, std::ostream* out) { *out << robot.label; }

RobotCase arm6() {
  const double lower_deg[] = {170, 120, 150, 175, 120, 350};
  const double velocity_deg[] = {150, 150, 180, 225, 225, 300};
  const double effort[] = {150, 150, 100, 28, 28, 12};
  RobotCase robot{.label = "Arm6",
                  .file = "examples/arm6.urdf",
                  .root = "base_link",
                  .tool = "tool0",
                  .joints = {"shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint", "wrist_1_joint",
                             "wrist_2_joint", "wrist_3_joint"},
                  .limits = {},
                  .point_link = "wrist_1_link",
                  .p_link = Eigen::Vector3d(0.04, -0.03, 0.12),
                  .capsules = 7};
  for (int j = 0; j < 6; ++j) {
    robot.limits.push_back({.lower = -deg(lower_deg[j]), .upper = deg(lower_deg[j]),
                            .velocity = deg(velocity_deg[j]), .effort = effort[j]});
  }
  return robot;
}

RobotCase iiwa14_on_base() {
  RobotCase robot{.label = "Iiwa14OnBase",
                  .file = "examples/iiwa14_on_base.urdf",
                  .root = "world",
                  .tool = "tcp",
                  .joints = {"base_x_joint", "base_y_joint", "base_yaw_joint"},
                  .limits = {{.lower = -5.0, .upper = 5.0, .velocity = 1.0, .effort = 500},
                             {.lower = -5.0, .upper = 5.0, .velocity = 1.0, .effort = 500},
                             {.lower = -deg(360), .upper = deg(360), .velocity = 1.5, .effort = 200}},
                  .point_link = "iiwa_link_4",
                  .p_link = Eigen::Vector3d(0.03, -0.02, 0.1),
                  .capsules = 10};  // the base, iiwa links 0 to 7 and the palm
  // The iiwa's numbers, as in models/apple/apple_iiwa14.urdf.
  const double lower[] = {-2.967, -2.094, -2.967, -2.094, -2.967, -2.094, -3.054};
  const double velocity_deg[] = {85, 85, 100, 75, 130, 135, 135};
  const double effort[] = {320, 320, 176, 176, 110, 40, 40};
  for (int j = 0; j < 7; ++j) {
    robot.joints.push_back("iiwa_joint_" + std::to_string(j + 1));
    robot.limits.push_back({.lower = lower[j], .upper = -lower[j], .velocity = deg(velocity_deg[j]), .effort = effort[j]});
  }
  return robot;
}

class OtherRobot : public ::testing::TestWithParam<RobotCase> {
 protected:
  const RobotCase& robot = GetParam();
  Model model = Model::from_urdf_file(model_path(robot.file));
  KinematicsData data{model};
};

TEST_P(OtherRobot, LoadsItsJointsInChainOrderWithTheLimitsAsWritten) {
  ASSERT_EQ(model.dof(), static_cast<int>(robot.joints.size()));
  EXPECT_NO_THROW((void)Model::from_urdf_file(model_path(robot.file), {.expected_joints = robot.joints}));
  EXPECT_EQ(model.link(0).name, robot.root);
  for (int j = 0; j < model.dof(); ++j) {
    SCOPED_TRACE(robot.joints[static_cast<std::size_t>(j)]);
    EXPECT_EQ(model.joint_name(j), robot.joints[static_cast<std::size_t>(j)]);
    const JointLimits& expected = robot.limits[static_cast<std::size_t>(j)];
    EXPECT_NEAR(model.limits(j).lower, expected.lower, 1e-12);
    EXPECT_NEAR(model.limits(j).upper, expected.upper, 1e-12);
    EXPECT_NEAR(model.limits(j).velocity, expected.velocity, 1e-12);
    EXPECT_DOUBLE_EQ(model.limits(j).effort, expected.effort);
    // A serial chain: joint j moves its own link and the tool, and no joint after it moves its link.
    EXPECT_TRUE(model.joint_moves_link(j, model.link_index(robot.tool)));
    EXPECT_EQ(model.ancestor_joint_mask(model.joint_link(j)), (2U << j) - 1U);
  }
  EXPECT_EQ(model.ancestor_joint_mask(model.link_index(robot.tool)), (1U << model.dof()) - 1U);
  EXPECT_EQ(model.capsules().size(), robot.capsules);
}

/// Every link pose of the chain from the root to the tool, and the tool's Jacobian, agree with
/// orocos-kdl built from the URDF text (not from our Model).
TEST_P(OtherRobot, ForwardKinematicsAndJacobianAgreeWithKdl) {
  const KDL::Chain chain = kdl_chain_from_urdf(read_file(model_path(robot.file)), robot.root, robot.tool);
  const auto dof = static_cast<unsigned>(model.dof());
  ASSERT_EQ(chain.getNrOfJoints(), dof);
  KDL::ChainFkSolverPos_recursive fk(chain);
  KDL::ChainJntToJacSolver jacobian_solver(chain);
  std::mt19937 rng(kSeed);
  SCOPED_TRACE("seed " + std::to_string(kSeed));
  const int tool = model.link_index(robot.tool);
  Jacobian J;
  double worst_pose = 0.0;
  double worst_jacobian = 0.0;
  for (int trial = 0; trial < kConfigurations; ++trial) {
    const JointVector q = apple::testing::random_configuration(model, rng);
    forward_kinematics(model, q, data);
    frame_jacobian(model, data, tool, J);
    KDL::JntArray q_kdl(dof);
    for (unsigned j = 0; j < dof; ++j) q_kdl(j) = q[static_cast<int>(j)];
    for (unsigned s = 0; s < chain.getNrOfSegments(); ++s) {
      KDL::Frame frame;
      ASSERT_GE(fk.JntToCart(q_kdl, frame, static_cast<int>(s) + 1), 0);
      const auto& T = pose(model, data, chain.getSegment(s).getName());
      for (int r = 0; r < 3; ++r) {
        worst_pose = std::max(worst_pose, std::abs(frame.p(r) - T.translation()[r]));
        for (int c = 0; c < 3; ++c) worst_pose = std::max(worst_pose, std::abs(frame.M(r, c) - T.linear()(r, c)));
      }
    }
    KDL::Jacobian J_kdl(dof);
    ASSERT_GE(jacobian_solver.JntToJac(q_kdl, J_kdl), 0);
    for (unsigned r = 0; r < 6; ++r) {
      for (unsigned c = 0; c < dof; ++c) {
        worst_jacobian = std::max(worst_jacobian, std::abs(J_kdl(r, c) - J(static_cast<int>(r), static_cast<int>(c))));
      }
    }
  }
  std::cout << robot.label << ": worst pose error vs KDL " << worst_pose << ", Jacobian " << worst_jacobian << "\n";
  EXPECT_LE(worst_pose, 1e-9);
  EXPECT_LE(worst_jacobian, 1e-9);
}

/// The tool's frame Jacobian and the point Jacobian of a point on an inner link against central
/// differences of forward kinematics, one joint at a time.
TEST_P(OtherRobot, JacobiansMatchFiniteDifferences) {
  std::mt19937 rng(kSeed + 1);
  SCOPED_TRACE("seed " + std::to_string(kSeed + 1));
  const int tool = model.link_index(robot.tool);
  const int inner = model.link_index(robot.point_link);
  constexpr double h = 1e-6;
  Jacobian J_frame, J_point;
  double worst_frame = 0.0;
  double worst_point = 0.0;
  for (int trial = 0; trial < kConfigurations; ++trial) {
    const JointVector q = apple::testing::random_configuration(model, rng);
    forward_kinematics(model, q, data);
    frame_jacobian(model, data, tool, J_frame);
    point_jacobian(model, data, inner, robot.p_link, J_point);
    ASSERT_EQ(J_frame.cols(), model.dof());
    const Jacobian fd_frame = apple::testing::finite_difference_frame_jacobian(model, q, tool, h);
    const Jacobian fd_point = apple::testing::finite_difference_point_jacobian(model, q, inner, robot.p_link, h);
    worst_frame = std::max(worst_frame, (fd_frame - J_frame).cwiseAbs().maxCoeff());
    worst_point = std::max(worst_point, (fd_point.topRows<3>() - J_point.topRows<3>()).cwiseAbs().maxCoeff());
  }
  std::cout << robot.label << ": worst Jacobian error vs finite differences: frame " << worst_frame << ", point "
            << worst_point << "\n";
  EXPECT_LE(worst_frame, 1e-6);
  EXPECT_LE(worst_point, 1e-6);
}

INSTANTIATE_TEST_SUITE_P(Robots, OtherRobot, ::testing::Values(arm6(), iiwa14_on_base()),
                         [](const ::testing::TestParamInfo<RobotCase>& robot_info) { return robot_info.param.label; });

TEST(Arm6, ToolIs1330mmAboveTheBaseAtZero) {
  const Model model = Model::from_urdf_file(model_path("examples/arm6.urdf"));
  KinematicsData data(model);
  forward_kinematics(model, JointVector::Zero(6), data);
  const Eigen::Isometry3d& T = pose(model, data, "tool0");
  EXPECT_TRUE(T.translation().isApprox(Eigen::Vector3d(0, 0, 1.33), 1e-12));
  // tool0 is wrist_3_link turned -90 deg about z.
  EXPECT_TRUE(T.linear().isApprox(rotation_from_rpy(0, 0, -std::numbers::pi / 2), 1e-12));
}

/// The three wrist axes meet in one point at every configuration, 0.08 m behind the flange.
TEST(Arm6, WristIsSpherical) {
  const Model model = Model::from_urdf_file(model_path("examples/arm6.urdf"));
  KinematicsData data(model);
  std::mt19937 rng(kSeed + 2);
  SCOPED_TRACE("seed " + std::to_string(kSeed + 2));
  double worst = 0.0;
  for (int trial = 0; trial < 100; ++trial) {
    forward_kinematics(model, apple::testing::random_configuration(model, rng), data);
    const Eigen::Isometry3d& T_tool = pose(model, data, "tool0");
    const Eigen::Vector3d centre = T_tool * Eigen::Vector3d(0, 0, -0.08);
    for (int j = 3; j < 6; ++j) {
      const auto joint = static_cast<std::size_t>(j);
      const Eigen::Vector3d offset = centre - data.origin_in_root[joint];
      worst = std::max(worst, offset.cross(data.axis_in_root[joint]).norm());  // distance to the axis
    }
  }
  EXPECT_LE(worst, 1e-12);
}

/// The base joints place base_link at (x, y, 0) turned by yaw about z, and the arm on it is the
/// APPLE model's arm: the same iiwa_link_0-to-tcp pose at the same arm joint values.
TEST(Iiwa14OnBase, BaseIsPlanarAndTheArmIsTheAppleArm) {
  const Model model = Model::from_urdf_file(model_path("examples/iiwa14_on_base.urdf"));
  const Model apple = Model::from_urdf_file(model_path("apple/apple_iiwa14.urdf"));
  ASSERT_EQ(apple.dof(), 7);
  KinematicsData data(model), apple_data(apple);
  std::mt19937 rng(kSeed + 3);
  SCOPED_TRACE("seed " + std::to_string(kSeed + 3));
  double worst_base = 0.0;
  double worst_arm = 0.0;
  for (int trial = 0; trial < 100; ++trial) {
    const JointVector q = apple::testing::random_configuration(model, rng);
    forward_kinematics(model, q, data);
    const JointVector q_arm = q.tail(7);
    forward_kinematics(apple, q_arm, apple_data);
    Eigen::Isometry3d T_world_base = Eigen::Isometry3d::Identity();
    T_world_base.translation() = Eigen::Vector3d(q[0], q[1], 0.0);
    T_world_base.linear() = Eigen::AngleAxisd(q[2], Eigen::Vector3d::UnitZ()).toRotationMatrix();
    worst_base = std::max(worst_base, (pose(model, data, "base_link").matrix() - T_world_base.matrix()).cwiseAbs().maxCoeff());
    const Eigen::Isometry3d T_link0_tcp = pose(model, data, "iiwa_link_0").inverse() * pose(model, data, "tcp");
    const Eigen::Isometry3d T_link0_tcp_apple =
        pose(apple, apple_data, "iiwa_link_0").inverse() * pose(apple, apple_data, "tcp");
    worst_arm = std::max(worst_arm, (T_link0_tcp.matrix() - T_link0_tcp_apple.matrix()).cwiseAbs().maxCoeff());
  }
  EXPECT_LE(worst_base, 1e-12);
  EXPECT_LE(worst_arm, 1e-12);
}

/// A serial chain of `joints` revolute joints named joint_1 ... joint_N.
std::string chain_urdf(int joints) {
  std::string xml = "<robot name='long_chain'><link name='link_0'/>";
  for (int j = 1; j <= joints; ++j) {
    const std::string n = std::to_string(j);
    xml += "<joint name='joint_" + n + "' type='revolute'><parent link='link_" + std::to_string(j - 1) +
           "'/><child link='link_" + n + "'/><origin xyz='0 0 0.1'/><axis xyz='0 1 0'/>" +
           "<limit lower='-1' upper='1' velocity='1' effort='10'/></joint><link name='link_" + n + "'/>";
  }
  return xml + "</robot>";
}

TEST(Capacity, AModelAtCapacityLoads) {
  const Model model = Model::from_urdf_string(chain_urdf(kMaxDof), "long_chain.urdf");
  EXPECT_EQ(model.dof(), kMaxDof);
  KinematicsData data(model);
  forward_kinematics(model, JointVector::Zero(kMaxDof), data);
  EXPECT_NEAR(pose(model, data, "link_" + std::to_string(kMaxDof)).translation().z(), 0.1 * kMaxDof, 1e-12);
}

TEST(Capacity, OneJointMoreThanCapacityIsRejectedNamingTheJoint) {
  const std::string first_too_many = "joint_" + std::to_string(kMaxDof + 1);
  try {
    (void)Model::from_urdf_string(chain_urdf(kMaxDof + 1), "long_chain.urdf");
    FAIL() << "expected a ModelError";
  } catch (const ModelError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("long_chain.urdf"), std::string::npos) << what;
    EXPECT_NE(what.find("'" + first_too_many + "'"), std::string::npos) << what;
    EXPECT_NE(what.find(std::to_string(kMaxDof)), std::string::npos) << what;
  }
}

}  // namespace
}  // namespace apple::robot
