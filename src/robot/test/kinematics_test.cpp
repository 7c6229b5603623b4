#include "apple/robot/kinematics.hpp"

#include <gtest/gtest.h>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacsolver.hpp>

#include <fstream>
#include <random>
#include <sstream>

#include "apple/testing/allocation_counter.hpp"
#include "apple/robot/kdl_chain.hpp"
#include "apple/testing/kinematics_fixtures.hpp"

namespace apple::robot {
namespace {

const std::string kUrdfPath = std::string(APPLE_SOURCE_ROOT) + "/models/apple/apple_iiwa14.urdf";
constexpr unsigned kSeed = 20261212;

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

class Kinematics : public ::testing::Test {
 protected:
  Model model = Model::from_urdf_file(kUrdfPath);
  KinematicsData data{model};
};

TEST_F(Kinematics, FlangeIs1306mmAlongTheBaseAxisAtZero) {
  forward_kinematics(model, JointVector::Zero(7), data);
  const auto& T_root_base = data.T_root_link[static_cast<std::size_t>(model.link_index("iiwa_link_0"))];
  const auto& T_root_flange = data.T_root_link[static_cast<std::size_t>(model.link_index("iiwa_flange"))];
  const Eigen::Vector3d p_base_flange = (T_root_base.inverse() * T_root_flange).translation();
  EXPECT_NEAR(p_base_flange.z(), 1.306, 1e-12);
  EXPECT_NEAR(p_base_flange.head<2>().norm(), 0.0, 1e-12);
}

TEST_F(Kinematics, MountMatchesTheFacts) {
  forward_kinematics(model, JointVector::Zero(7), data);
  const auto& T = data.T_root_link[static_cast<std::size_t>(model.link_index("iiwa_link_0"))];
  EXPECT_TRUE(T.translation().isApprox(Eigen::Vector3d(0.114, -0.265, 0.595), 1e-12));
  // rpy (0, pi/2, -pi/4): the arm axis lies horizontal, at -45 deg in the truck's x-y plane.
  EXPECT_TRUE(T.linear().col(2).isApprox(Eigen::Vector3d(std::sqrt(0.5), -std::sqrt(0.5), 0.0), 1e-12));
}

/// Jacobians of the palm frame and of an arbitrary point on link 4 against central differences.
TEST_F(Kinematics, JacobiansMatchFiniteDifferences) {
  std::mt19937 rng(kSeed);
  SCOPED_TRACE("seed " + std::to_string(kSeed));
  const int palm = model.link_index("palm");
  const int link4 = model.link_index("iiwa_link_4");
  const Eigen::Vector3d p_link4(0.03, -0.02, 0.1);
  constexpr double h = 1e-6;
  Jacobian J, J_point;
  double worst = 0.0;
  for (int trial = 0; trial < 1000; ++trial) {
    const JointVector q = apple::testing::random_configuration(model, rng);
    forward_kinematics(model, q, data);
    frame_jacobian(model, data, palm, J);
    point_jacobian(model, data, link4, p_link4, J_point);
    worst = std::max(worst, (apple::testing::finite_difference_frame_jacobian(model, q, palm, h) - J).cwiseAbs().maxCoeff());
    const Jacobian fd_point = apple::testing::finite_difference_point_jacobian(model, q, link4, p_link4, h);
    worst = std::max(worst, (fd_point.topRows<3>() - J_point.topRows<3>()).cwiseAbs().maxCoeff());
  }
  EXPECT_LE(worst, 1e-6);
}

/// Poses of every chain link and the palm Jacobian agree with orocos-kdl built from the same URDF.
TEST_F(Kinematics, AgreesWithKdl) {
  const KDL::Chain chain = kdl_chain_from_urdf(read_file(kUrdfPath), "truck_base", "palm");
  ASSERT_EQ(chain.getNrOfJoints(), 7U);
  KDL::ChainFkSolverPos_recursive fk(chain);
  KDL::ChainJntToJacSolver jacobian_solver(chain);
  std::mt19937 rng(kSeed + 1);
  SCOPED_TRACE("seed " + std::to_string(kSeed + 1));
  const int palm = model.link_index("palm");
  Jacobian J;
  double worst_pose = 0.0;
  double worst_jacobian = 0.0;
  for (int trial = 0; trial < 1000; ++trial) {
    const JointVector q = apple::testing::random_configuration(model, rng);
    forward_kinematics(model, q, data);
    frame_jacobian(model, data, palm, J);
    KDL::JntArray q_kdl(7);
    for (int j = 0; j < 7; ++j) q_kdl(static_cast<unsigned>(j)) = q[j];
    for (unsigned s = 0; s < chain.getNrOfSegments(); ++s) {
      KDL::Frame frame;
      ASSERT_GE(fk.JntToCart(q_kdl, frame, static_cast<int>(s) + 1), 0);
      const auto& T = data.T_root_link[static_cast<std::size_t>(model.link_index(chain.getSegment(s).getName()))];
      for (int r = 0; r < 3; ++r) {
        worst_pose = std::max(worst_pose, std::abs(frame.p(r) - T.translation()[r]));
        for (int c = 0; c < 3; ++c) worst_pose = std::max(worst_pose, std::abs(frame.M(r, c) - T.linear()(r, c)));
      }
    }
    KDL::Jacobian J_kdl(7);
    ASSERT_GE(jacobian_solver.JntToJac(q_kdl, J_kdl), 0);
    for (int r = 0; r < 6; ++r) {
      for (int c = 0; c < 7; ++c) {
        worst_jacobian = std::max(worst_jacobian, std::abs(J_kdl(static_cast<unsigned>(r), static_cast<unsigned>(c)) - J(r, c)));
      }
    }
  }
  EXPECT_LE(worst_pose, 1e-9);
  EXPECT_LE(worst_jacobian, 1e-9);
}

TEST_F(Kinematics, CapsulesMoveWithTheirLinks) {
  std::mt19937 rng(kSeed + 2);
  const JointVector q = apple::testing::random_configuration(model, rng);
  forward_kinematics(model, q, data);
  for (int i = 0; i < static_cast<int>(model.capsules().size()); ++i) {
    const auto& capsule = model.capsules()[static_cast<std::size_t>(i)];
    const Capsule in_root = capsule_in_root(model, data, i);
    // The segment keeps its length and lies where the link pose puts it.
    EXPECT_NEAR((in_root.b - in_root.a).norm(), (capsule.b_link - capsule.a_link).norm(), 1e-12);
    const auto& T = data.T_root_link[static_cast<std::size_t>(capsule.link)];
    EXPECT_LE((T.inverse() * in_root.a - capsule.a_link).norm(), 1e-12);
  }
}

TEST_F(Kinematics, TickAllocatesNothing) {
  const int palm = model.link_index("palm");
  const JointVector q = JointVector::Constant(7, 0.3);
  Jacobian J;
  forward_kinematics(model, q, data);  // warm-up outside the counted window
  const auto before = apple::testing::allocation_count();
  for (int i = 0; i < 100; ++i) {
    forward_kinematics(model, q, data);
    frame_jacobian(model, data, palm, J);
    point_jacobian(model, data, palm, Eigen::Vector3d(0.1, 0, 0), J);
    (void)capsule_in_root(model, data, 3);
  }
  EXPECT_EQ(apple::testing::allocation_count(), before);
}

}  // namespace
}  // namespace apple::robot
