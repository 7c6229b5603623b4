// Closed loop at the kinematic level: from 200 seeded random start configurations the palm origin
// of the iiwa converges into the cylindrical grasp interval of shared/FACTS.md (shell between two
// radii, two planes along the axis, approach-axis and vertical-axis cones), while the joint limits
// hold at every tick, a neighbouring bottle (a capsule obstacle) and the pallet plane are never
// closer than their margins, and the posture task at the lowest level never degrades the levels
// above it.

#include <gtest/gtest.h>

#include <random>

#include "apple/control/arm_controller.hpp"
#include "apple/control/task_library.hpp"
#include "apple/testing/grasp_scene.hpp"

namespace apple::control {
namespace {

const std::string kUrdfPath = std::string(APPLE_SOURCE_ROOT) + "/models/apple/apple_iiwa14.urdf";
constexpr unsigned kSeed = 777;
constexpr int kStarts = 200;
constexpr double kDt = 0.002;       // s: 500 Hz
constexpr double kSeconds = 6.0;

class GraspClosedLoop : public ::testing::Test {
 protected:
  robot::Model model = robot::Model::from_urdf_file(kUrdfPath);
  int palm = model.link_index("palm");
  apple::testing::GraspScene scene =
      apple::testing::grasp_scene(model, catalog::load_catalog(std::string(APPLE_SOURCE_ROOT) + "/models/apple/catalog.yaml"));

  /// True when the palm pose lies in the real (not the aimed-at) interval.
  bool inside_interval(const robot::KinematicsData& data, std::string& why) const {
    const auto& T = data.T_root_link[static_cast<std::size_t>(palm)];
    const Eigen::Vector3d o = T.translation();
    const Eigen::Vector3d d = o - scene.bottle_base;
    const Eigen::Vector3d radial = d - d.dot(Eigen::Vector3d::UnitZ()) * Eigen::Vector3d::UnitZ();
    const double rho = radial.norm();
    const double approach_angle = std::acos(std::clamp(T.linear().col(0).dot(-radial / rho), -1.0, 1.0));
    const double vertical_angle = std::acos(std::clamp(T.linear().col(2).z(), -1.0, 1.0));
    why = "rho " + std::to_string(rho) + " z " + std::to_string(o.z()) + " approach " + std::to_string(approach_angle) +
          " vertical " + std::to_string(vertical_angle);
    return rho >= scene.inner_radius && rho <= scene.outer_radius && o.z() >= scene.plane_low &&
           o.z() <= scene.plane_high && approach_angle <= scene.cone_half_angle && vertical_angle <= scene.cone_half_angle;
  }
};

TEST_F(GraspClosedLoop, ConvergesIntoTheIntervalFromRandomStarts) {
  std::mt19937 rng(kSeed);
  SCOPED_TRACE("seed " + std::to_string(kSeed));
  ArmController controller(model, {.period = kDt});
  apple::testing::add_scene_safety(controller, scene, 0);
  apple::testing::add_scene_interval(controller, scene, palm, 1);
  controller.add(std::make_unique<Posture>(scene.q_nominal), 2, {.gain = 0.5});

  // The same stack without the posture level: its solution must keep the same violations on the
  // levels above.
  ArmController without_posture(model, {.period = kDt});
  apple::testing::add_scene_safety(without_posture, scene, 0);
  apple::testing::add_scene_interval(without_posture, scene, palm, 1);

  robot::KinematicsData data(model);
  int converged = 0;
  int starts = 0;
  while (starts < kStarts) {
    JointVector q = apple::testing::random_start(model, scene, rng);
    ++starts;
    double closest = INFINITY;
    bool limits_held = true;
    double worst_degradation = 0.0;
    for (int step = 0; step < static_cast<int>(kSeconds / kDt); ++step) {
      const auto& result = controller.tick(q);
      ASSERT_EQ(result.status, TickStatus::kOk) << "start " << starts << " step " << step;
      if (step % 50 == 0) {
        const auto& reference = without_posture.tick(q);
        for (int level = 0; level < 2; ++level) {
          worst_degradation = std::max(worst_degradation, result.level_violation[static_cast<std::size_t>(level)] -
                                                              reference.level_violation[static_cast<std::size_t>(level)]);
        }
      }
      q += result.qdot * kDt;
      robot::forward_kinematics(model, q, data);
      closest = std::min(closest, apple::testing::closest_obstacle(model, data, scene));
      for (int j = 0; j < 7; ++j) limits_held = limits_held && q[j] >= model.limits(j).lower && q[j] <= model.limits(j).upper;
    }
    std::string why;
    const bool inside = inside_interval(data, why);
    converged += inside ? 1 : 0;
    EXPECT_TRUE(inside) << "start " << starts << ": " << why;
    EXPECT_TRUE(limits_held) << "start " << starts;
    EXPECT_GE(closest, scene.obstacle_margin - 1e-3) << "start " << starts;
    EXPECT_LE(worst_degradation, 1e-7) << "start " << starts;
  }
  EXPECT_EQ(converged, kStarts);
}

}  // namespace
}  // namespace apple::control
