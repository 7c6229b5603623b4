#include "apple/robot/model.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>

namespace apple::robot {
namespace {

const std::string kUrdfPath = std::string(APPLE_SOURCE_ROOT) + "/models/apple/apple_iiwa14.urdf";

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

std::string replace_once(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << "fixture text '" << from << "' not in the URDF";
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

/// Expects loading `xml` to throw a ModelError whose message contains every one of `needles`.
void expect_model_error(const std::string& xml, std::initializer_list<std::string> needles,
                        const ModelOptions& options = {}) {
  try {
    (void)Model::from_urdf_string(xml, "test.urdf", options);
    FAIL() << "expected a ModelError";
  } catch (const ModelError& e) {
    for (const auto& needle : needles) EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(Model, LoadsTheIiwaWithTheFactsLimits) {
  const Model model = Model::from_urdf_file(kUrdfPath);
  ASSERT_EQ(model.dof(), 7);
  const double lower[] = {-2.967, -2.094, -2.967, -2.094, -2.967, -2.094, -3.054};
  const double velocity_deg[] = {85, 85, 100, 75, 130, 135, 135};
  for (int j = 0; j < 7; ++j) {
    EXPECT_EQ(model.joint_name(j), "iiwa_joint_" + std::to_string(j + 1));
    EXPECT_DOUBLE_EQ(model.limits(j).lower, lower[j]);
    EXPECT_DOUBLE_EQ(model.limits(j).upper, -lower[j]);
    EXPECT_NEAR(model.limits(j).velocity, velocity_deg[j] * std::numbers::pi / 180.0, 1e-12);
  }
  for (const char* frame : {"truck_base", "iiwa_link_0", "iiwa_flange", "palm", "tcp", "palm_camera"}) {
    EXPECT_TRUE(model.find_link(frame).has_value()) << frame;
  }
  EXPECT_EQ(model.link(0).name, "truck_base");
  // A capsule for each of link 0 to 7 and the gripper body.
  EXPECT_EQ(model.capsules().size(), 9U);
}

TEST(Model, AncestorMasksFollowTheChain) {
  const Model model = Model::from_urdf_file(kUrdfPath);
  EXPECT_EQ(model.ancestor_joint_mask(model.link_index("iiwa_link_0")), 0U);
  EXPECT_EQ(model.ancestor_joint_mask(model.link_index("iiwa_link_3")), 0b0000111U);
  EXPECT_EQ(model.ancestor_joint_mask(model.link_index("palm_camera")), 0b1111111U);
}

TEST(Model, UnknownFrameNamesItself) {
  const Model model = Model::from_urdf_file(kUrdfPath);
  try {
    (void)model.link_index("wrist_cam");
    FAIL();
  } catch (const ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("wrist_cam"), std::string::npos);
  }
}

TEST(Model, MalformedXmlIsRejected) {
  expect_model_error("<robot name='x'><link name='a'></robot>", {"test.urdf", "malformed URDF"});
  expect_model_error("", {"test.urdf"});
}

TEST(Model, MissingFileIsNamed) {
  EXPECT_THROW((void)Model::from_urdf_file("/nonexistent/arm.urdf"), ModelError);
}

TEST(Model, InvertedLimitNamesTheJoint) {
  const auto xml = replace_once(read_file(kUrdfPath), "lower=\"-2.094\" upper=\"2.094\"",
                                "lower=\"2.094\" upper=\"-2.094\"");
  expect_model_error(xml, {"iiwa_joint_2", "lower"});
}

TEST(Model, NanLimitNamesTheJoint) {
  const auto xml = replace_once(read_file(kUrdfPath), "lower=\"-2.967\" upper=\"2.967\"",
                                "lower=\"nan\" upper=\"2.967\"");
  expect_model_error(xml, {"iiwa_joint_1", "lower"});
}

TEST(Model, ZeroVelocityLimitIsRejected) {
  const auto xml = replace_once(read_file(kUrdfPath), "velocity=\"1.3089969389957472\"", "velocity=\"0\"");
  expect_model_error(xml, {"iiwa_joint_4", "velocity"});
}

TEST(Model, MissingExpectedJointIsNamed) {
  ModelOptions options;
  for (int j = 1; j <= 7; ++j) options.expected_joints.push_back("iiwa_joint_" + std::to_string(j));
  EXPECT_NO_THROW((void)Model::from_urdf_file(kUrdfPath, options));
  options.expected_joints.push_back("iiwa_joint_8");
  expect_model_error(read_file(kUrdfPath), {"missing joint 'iiwa_joint_8'"}, options);
  options.expected_joints = {"iiwa_joint_1", "elbow"};
  expect_model_error(read_file(kUrdfPath), {"elbow", "iiwa_joint_2"}, options);
}

}  // namespace
}  // namespace apple::robot
