// Grasp intervals: check() and the interval's control tasks agree on which palm poses are inside.
// A pose is inside the tasks' set exactly when zero joint velocity violates none of their rows
// (each row asks e to move back towards its allowed set only when e is outside it).

#include "apple/grasp/interval.hpp"

#include <gtest/gtest.h>

#include <functional>
#include <random>
#include <string>

#include "apple/control/arm_controller.hpp"
#include "apple/core/se3.hpp"
#include "apple/hqp/solver.hpp"

namespace apple::grasp {
namespace {

const std::string kUrdfPath = std::string(APPLE_SOURCE_ROOT) + "/models/apple/apple_iiwa14.urdf";
constexpr unsigned kSeed = 99;

class Intervals : public ::testing::Test {
 protected:
  robot::Model model = robot::Model::from_urdf_file(kUrdfPath);
  Palm palm{.link = model.link_index("palm")};
  std::mt19937 rng{kSeed};

  double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); }
  Eigen::Matrix3d small_rotation(double max_angle) {
    const Eigen::Vector3d axis = Eigen::Vector3d(uniform(-1, 1), uniform(-1, 1), uniform(-1, 1)).normalized();
    return Eigen::AngleAxisd(uniform(0, max_angle), axis).toRotationMatrix();
  }

  /// Compares check() with the tasks' verdict over random configurations; `make` builds an
  /// interval around the palm pose it is given.
  void compare(const std::function<Interval(const Eigen::Isometry3d&)>& make, int trials = 400) {
    SCOPED_TRACE("seed " + std::to_string(kSeed));
    robot::KinematicsData data(model);
    int inside = 0, outside = 0;
    for (int trial = 0; trial < trials; ++trial) {
      JointVector q(7);
      for (int j = 0; j < 7; ++j) q[j] = uniform(model.limits(j).lower, model.limits(j).upper);
      robot::forward_kinematics(model, q, data);
      const Eigen::Isometry3d& T = data.T_root_link[static_cast<std::size_t>(palm.link)];
      const Interval interval = make(T);
      const Membership membership = check(interval, palm, T);
      if (std::abs(membership.worst_margin) < 1e-6) continue;  // on a boundary

      control::ArmController controller(model);
      controller.load(interval_tasks(interval, palm, 0, {.gain = 1.0}, Aim{.inside = 0.0, .inside_angle = 0.0}));
      (void)controller.tick(q);
      const double violation = hqp::level_violations(controller.stack(), Eigen::VectorXd::Zero(7))[0];
      EXPECT_EQ(membership.inside, violation == 0.0)
          << "trial " << trial << ": worst '" << membership.worst << "' margin " << membership.worst_margin
          << ", task violation at rest " << violation;
      (membership.inside ? inside : outside) += 1;
    }
    EXPECT_GE(inside, trials / 5) << "too few poses inside to be a test";
    EXPECT_GE(outside, trials / 5) << "too few poses outside to be a test";
  }
};

TEST_F(Intervals, CylinderMatchesFactsDefaults) {
  const Cylinder bottle{.base = Eigen::Vector3d(1, 0, 0.144), .axis = Eigen::Vector3d::UnitZ(), .radius = 0.033, .height = 0.25};
  const double lambda2 = 0.033 * 0.033 / 2;
  const CylinderInterval interval = make_cylinder_interval(bottle, lambda2);
  EXPECT_NEAR(interval.inner_radius, 3 * std::sqrt(lambda2) + 0.07, 1e-12);
  EXPECT_NEAR(interval.outer_radius - interval.inner_radius, 0.04, 1e-12);
  EXPECT_DOUBLE_EQ(interval.approach_half_angle, 0.05);
  EXPECT_DOUBLE_EQ(interval.vertical_half_angle, 0.05);
}

TEST_F(Intervals, BadCylinderInputsAreNamed) {
  Cylinder bottle{.base = Eigen::Vector3d::Zero(), .axis = Eigen::Vector3d(0, 0, 2), .radius = 0.03, .height = 0.25};
  EXPECT_THROW((void)make_cylinder_interval(bottle, 1e-4), std::invalid_argument);
  bottle.axis = Eigen::Vector3d::UnitZ();
  bottle.height = 0.0;
  EXPECT_THROW((void)make_cylinder_interval(bottle, 1e-4), std::invalid_argument);
  bottle.height = 0.25;
  EXPECT_THROW((void)make_cylinder_interval(bottle, NAN), std::invalid_argument);
  EXPECT_THROW((void)make_cylinder_interval(bottle, 1e-4, {.low_fraction = 0.8, .high_fraction = 0.2, .sector = {}}), std::invalid_argument);
}

TEST_F(Intervals, CylinderTasksAgreeWithCheck) {
  compare([&](const Eigen::Isometry3d& T) -> Interval {
    // An upright-ish bottle in front of the palm, at a distance and height around the shell's.
    const Eigen::Vector3d axis = small_rotation(0.08) * (T.linear() * palm.vertical_axis);
    const Eigen::Vector3d forward = small_rotation(0.08) * (T.linear() * palm.approach_axis);
    const Eigen::Vector3d base = T.translation() + uniform(0.12, 0.2) * forward - uniform(0.05, 0.2) * axis;
    CylinderIntervalConfig config;
    if (uniform(0, 1) < 0.5) config.sector = Sector{.direction = -forward + 0.5 * small_rotation(1.0).col(0), .half_angle = uniform(0.3, 1.5)};
    return make_cylinder_interval({.base = base, .axis = axis.normalized(), .radius = 0.033, .height = 0.25},
                                  0.033 * 0.033 / 2, config);
  });
}

TEST_F(Intervals, SphereTasksAgreeWithCheck) {
  compare([&](const Eigen::Isometry3d& T) -> Interval {
    const Eigen::Vector3d forward = small_rotation(0.1) * (T.linear() * palm.approach_axis);
    return SphereInterval{.object = {T.translation() + uniform(0.1, 0.2) * forward, 0.04},
                          .inner_radius = 0.13,
                          .outer_radius = 0.17,
                          .approach_half_angle = 0.06};
  });
}

TEST_F(Intervals, BoxTasksAgreeWithCheck) {
  compare([&](const Eigen::Isometry3d& T) -> Interval {
    // Box x axis towards the palm (the face approached), z along the palm's vertical axis.
    Box box;
    box.T_frame_box.linear() = small_rotation(0.08) * T.linear() * rotation_from_rpy(0, 0, M_PI);
    box.half_extents = Eigen::Vector3d(0.04, 0.05, 0.1);
    // The box's +x face looks back at the palm: its centre lies ahead of the palm along -x of the box.
    box.T_frame_box.translation() =
        T.translation() + box.T_frame_box.linear() * Eigen::Vector3d(-uniform(0.14, 0.22), uniform(-0.03, 0.03), uniform(-0.03, 0.03));
    return BoxInterval{.object = box, .face_axis = 0, .vertical_box_axis = 2, .near = 0.1, .far = 0.16, .lateral_slack = 0.02};
  });
}

TEST_F(Intervals, PlacementTasksAgreeWithCheck) {
  compare([&](const Eigen::Isometry3d& T) -> Interval {
    PlacementInterval placement;
    placement.object_base_in_palm = Eigen::Vector3d(0.16, 0, -0.1);
    placement.object_axis_in_palm = Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d base = T * placement.object_base_in_palm;
    placement.up = (small_rotation(0.08) * (T.linear() * placement.object_axis_in_palm)).normalized();
    placement.slot = base - uniform(0.0, 0.04) * placement.up + small_rotation(M_PI).col(0).cross(placement.up) * uniform(0, 0.015);
    return placement;
  });
}

TEST(IntervalConfig, WrittenConfigReadsBackExactly) {
  CylinderIntervalConfig changed;
  changed.clearance = 0.095;
  changed.low_fraction = 0.25;
  changed.high_fraction = 0.65;
  changed.sector = Sector{.direction = Eigen::Vector3d(0.6, -0.8, 0.0), .half_angle = 0.1};
  CylinderIntervalConfig no_sector;
  no_sector.shell_width = 0.05;
  for (const auto& config : {changed, no_sector}) {  // with and without a sector
    const std::string text = write_config(config);
    ASSERT_NE(text, write_config(CylinderIntervalConfig{})) << "the changes must show";
    CylinderIntervalConfig read;
    read.sector = Sector{};  // `sector: null` must empty it
    read_config(ConfigNode::parse(text, "written.yaml"), read);
    EXPECT_EQ(read.clearance, config.clearance);
    EXPECT_EQ(read.shell_width, config.shell_width);
    EXPECT_EQ(read.low_fraction, config.low_fraction);
    EXPECT_EQ(read.high_fraction, config.high_fraction);
    ASSERT_EQ(read.sector.has_value(), config.sector.has_value());
    if (config.sector) {
      EXPECT_EQ(read.sector->direction, config.sector->direction);
      EXPECT_EQ(read.sector->half_angle, config.sector->half_angle);
    }
    EXPECT_EQ(write_config(read), text) << "every other field too";
  }

  const Aim aim{.inside = 0.018, .inside_angle = 0.02};
  Aim read_aim;
  read_config(ConfigNode::parse(write_config(aim), "aim.yaml"), read_aim);
  EXPECT_EQ(read_aim.inside, aim.inside);
  EXPECT_EQ(read_aim.inside_angle, aim.inside_angle);
}

std::string interval_config_error(const std::string& yaml) {
  CylinderIntervalConfig config;
  try {
    read_config(ConfigNode::parse(yaml, "interval.yaml"), config);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "no ConfigError";
}

TEST(IntervalConfig, RejectionsNameFileAndKey) {
  const std::string wide = interval_config_error("sector:\n  direction: [1, 0, 0]\n  half_angle: 1.6\n");
  EXPECT_NE(wide.find("interval.yaml:3"), std::string::npos) << wide;
  EXPECT_NE(wide.find("'sector.half_angle'"), std::string::npos) << wide;

  const std::string zero = interval_config_error("sector: {half_angle: 0}\n");
  EXPECT_NE(zero.find("'sector.half_angle'"), std::string::npos) << zero;

  const std::string direction = interval_config_error("sector: {direction: [1, 1, 0]}\n");
  EXPECT_NE(direction.find("'sector.direction'"), std::string::npos) << direction;
  EXPECT_NE(direction.find("a unit vector"), std::string::npos) << direction;

  const std::string inverted = interval_config_error("low_fraction: 0.7\nhigh_fraction: 0.3\n");
  EXPECT_NE(inverted.find("interval.yaml"), std::string::npos) << inverted;
  EXPECT_NE(inverted.find("low_fraction < high_fraction"), std::string::npos) << inverted;
}

}  // namespace
}  // namespace apple::grasp
