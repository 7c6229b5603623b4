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
#include "apple/core/distance.hpp"

namespace apple::control {
namespace {

const std::string kUrdfPath = std::string(APPLE_SOURCE_ROOT) + "/models/apple/apple_iiwa14.urdf";
constexpr unsigned kSeed = 777;
constexpr int kStarts = 200;
constexpr double kDt = 0.002;       // s: 500 Hz
constexpr double kSeconds = 6.0;

// A 0.5 l bottle (FACTS.md) standing on the storage pallet beside the truck, in the truck frame.
const Eigen::Vector3d kBottleBase(0.75, -1.0, 0.144);
constexpr double kBottleRadius = 0.033;
constexpr double kBottleHeight = 0.25;
// Grasp interval of the demo: inner radius 3·sqrt(λ₂) + 0.07 m with λ₂ = r²/2 for points on the
// bottle's surface, outer radius 0.04 m more; cones of 0.05 rad.
const double kInnerRadius = 3.0 * kBottleRadius / std::sqrt(2.0) + 0.07;
const double kOuterRadius = kInnerRadius + 0.04;
constexpr double kConeHalfAngle = 0.05;
const double kPlaneLow = kBottleBase.z() + 0.3 * kBottleHeight;
const double kPlaneHigh = kBottleBase.z() + 0.7 * kBottleHeight;
// The controller aims this far inside the interval, so exponential convergence ends inside it.
constexpr double kAimInside = 0.004;     // m
constexpr double kAimInsideAngle = 0.01;  // rad
// A neighbouring bottle, and the pallet top.
const Capsule kNeighbour{.a = kBottleBase + Eigen::Vector3d(0.0, -0.16, 0.0),
                         .b = kBottleBase + Eigen::Vector3d(0.0, -0.16, kBottleHeight),
                         .radius = kBottleRadius};
constexpr double kObstacleMargin = 0.02;
const Plane kPalletTop = Plane::through(kBottleBase, Eigen::Vector3d::UnitZ());

class GraspClosedLoop : public ::testing::Test {
 protected:
  robot::Model model = robot::Model::from_urdf_file(kUrdfPath);
  int palm = model.link_index("palm");
  robot::JointVector q_nominal = (robot::JointVector(7) << -0.375, 1.12, -2.42, -1.17, -1.49, 1.83, -1.36).finished();
  Cylinder axis_of_bottle{.base = kBottleBase, .axis = Eigen::Vector3d::UnitZ(), .radius = 0.0, .height = kBottleHeight};

  /// The arm capsules that can reach the obstacles (links 3 to 7 and the gripper body).
  std::vector<int> guarded_capsules() const { return {3, 4, 5, 6, 7, 8}; }

  void add_interval(ArmController& controller, int level) {
    const LinkPoint origin{palm, Eigen::Vector3d::Zero()};
    const TaskDynamics dynamics{.gain = 2.0, .max_rate = 1.0};
    Cylinder inner = axis_of_bottle, outer = axis_of_bottle;
    inner.radius = kInnerRadius + kAimInside;
    outer.radius = kOuterRadius - kAimInside;
    controller.add(std::make_unique<PointCylinder>(origin, inner, CylinderRelation::kOutside), level, dynamics);
    controller.add(std::make_unique<PointCylinder>(origin, outer, CylinderRelation::kInside), level, dynamics);
    controller.add(std::make_unique<PointBetweenPlanes>(origin, Eigen::Vector3d::UnitZ(), kPlaneLow + kAimInside,
                                                        kPlaneHigh - kAimInside),
                   level, dynamics);
    controller.add(std::make_unique<AxisTowardsLine>(LinkAxis{palm, Eigen::Vector3d::UnitX()}, origin,
                                                     Line{kBottleBase, Eigen::Vector3d::UnitZ()},
                                                     kConeHalfAngle - kAimInsideAngle),
                   level, dynamics);
    controller.add(std::make_unique<AxisInCone>(LinkAxis{palm, Eigen::Vector3d::UnitZ()}, Eigen::Vector3d::UnitZ(),
                                                kConeHalfAngle - kAimInsideAngle),
                   level, dynamics);
  }

  void add_safety(ArmController& controller, int level) {
    controller.add(std::make_unique<JointPositionLimits>(), level);
    controller.add(std::make_unique<JointVelocityLimits>(), level);
    for (int capsule : guarded_capsules()) {
      controller.add(std::make_unique<ObstacleDistance>(ModelCapsule{capsule}, kNeighbour, kObstacleMargin), level,
                     TaskDynamics{.gain = 20.0});
      controller.add(std::make_unique<ObstacleDistance>(ModelCapsule{capsule}, kPalletTop, kObstacleMargin), level,
                     TaskDynamics{.gain = 20.0});
    }
  }

  double closest_obstacle(const robot::KinematicsData& data) const {
    double closest = INFINITY;
    for (int capsule : guarded_capsules()) {
      const Capsule c = robot::capsule_in_root(model, data, capsule);
      closest = std::min({closest, distance(c, kNeighbour).value, distance(c, kPalletTop).value});
    }
    return closest;
  }

  /// True when the palm pose lies in the real (not the aimed-at) interval.
  bool inside_interval(const robot::KinematicsData& data, std::string& why) const {
    const auto& T = data.T_root_link[static_cast<std::size_t>(palm)];
    const Eigen::Vector3d o = T.translation();
    const Eigen::Vector3d radial = (o - kBottleBase) - (o - kBottleBase).dot(Eigen::Vector3d::UnitZ()) * Eigen::Vector3d::UnitZ();
    const double rho = radial.norm();
    const double approach_angle = std::acos(std::clamp(T.linear().col(0).dot(-radial / rho), -1.0, 1.0));
    const double vertical_angle = std::acos(std::clamp(T.linear().col(2).z(), -1.0, 1.0));
    why = "rho " + std::to_string(rho) + " z " + std::to_string(o.z()) + " approach " + std::to_string(approach_angle) +
          " vertical " + std::to_string(vertical_angle);
    return rho >= kInnerRadius && rho <= kOuterRadius && o.z() >= kPlaneLow && o.z() <= kPlaneHigh &&
           approach_angle <= kConeHalfAngle && vertical_angle <= kConeHalfAngle;
  }
};

TEST_F(GraspClosedLoop, ConvergesIntoTheIntervalFromRandomStarts) {
  std::mt19937 rng(kSeed);
  SCOPED_TRACE("seed " + std::to_string(kSeed));
  ArmController controller(model, {.period = kDt});
  add_safety(controller, 0);
  add_interval(controller, 1);
  controller.add(std::make_unique<Posture>(q_nominal), 2, {.gain = 0.5});

  // The same stack without the posture level: its solution must keep the same violations on the
  // levels above.
  ArmController without_posture(model, {.period = kDt});
  add_safety(without_posture, 0);
  add_interval(without_posture, 1);

  robot::KinematicsData data(model);
  int converged = 0;
  int starts = 0;
  while (starts < kStarts) {
    robot::JointVector q = q_nominal;
    for (int j = 0; j < 7; ++j) {
      // Starts within the joint limits and outside the limit task's 0.05 rad margin.
      q[j] = std::clamp(q[j] + std::uniform_real_distribution<double>(-0.5, 0.5)(rng), model.limits(j).lower + 0.06,
                        model.limits(j).upper - 0.06);
    }
    robot::forward_kinematics(model, q, data);
    if (closest_obstacle(data) < kObstacleMargin + 0.01) continue;  // a start already in collision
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
      closest = std::min(closest, closest_obstacle(data));
      for (int j = 0; j < 7; ++j) limits_held = limits_held && q[j] >= model.limits(j).lower && q[j] <= model.limits(j).upper;
    }
    std::string why;
    const bool inside = inside_interval(data, why);
    converged += inside ? 1 : 0;
    EXPECT_TRUE(inside) << "start " << starts << ": " << why;
    EXPECT_TRUE(limits_held) << "start " << starts;
    EXPECT_GE(closest, kObstacleMargin - 1e-3) << "start " << starts;
    EXPECT_LE(worst_degradation, 1e-7) << "start " << starts;
  }
  EXPECT_EQ(converged, kStarts);
}

}  // namespace
}  // namespace apple::control
