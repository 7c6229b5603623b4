// Every task's Jacobian against central finite differences of its own task function through the
// kinematics, at seeded random configurations and random task geometry.

#include "apple/control/task_library.hpp"

#include <gtest/gtest.h>

#include <functional>
#include <memory>
#include <random>

#include "apple/core/se3.hpp"

namespace apple::control {
namespace {

const std::string kUrdfPath = std::string(APPLE_SOURCE_ROOT) + "/models/apple/apple_iiwa14.urdf";
constexpr unsigned kSeed = 4242;

class TaskJacobians : public ::testing::Test {
 protected:
  robot::Model model = robot::Model::from_urdf_file(kUrdfPath);
  int palm = model.link_index("palm");
  int link4 = model.link_index("iiwa_link_4");
  std::mt19937 rng{kSeed};

  double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); }
  Eigen::Vector3d random_vector(double scale) { return {uniform(-scale, scale), uniform(-scale, scale), uniform(-scale, scale)}; }
  Eigen::Vector3d random_unit() { return random_vector(1.0).normalized(); }
  JointVector random_q() {
    JointVector q(model.dof());
    for (int j = 0; j < model.dof(); ++j) q[j] = uniform(model.limits(j).lower, model.limits(j).upper);
    return q;
  }
  /// A point in the arm's reach, in the root frame.
  Eigen::Vector3d reachable_point() { return Eigen::Vector3d(0.6, -0.6, 0.6) + random_vector(0.4); }

  struct Evaluation {
    Eigen::VectorXd e, lower, upper;
    Eigen::MatrixXd J;
  };
  Evaluation evaluate(const Task& task, const JointVector& q) {
    robot::KinematicsData data(model);
    robot::forward_kinematics(model, q, data);
    Evaluation out{Eigen::VectorXd::Zero(task.rows()), Eigen::VectorXd::Zero(task.rows()),
                   Eigen::VectorXd::Zero(task.rows()), Eigen::MatrixXd::Zero(task.rows(), model.dof())};
    TaskRows rows{out.e, out.J, out.lower, out.upper};
    task.evaluate(TaskContext{model, data, q}, rows);
    return out;
  }
  Eigen::MatrixXd finite_difference(const Task& task, const JointVector& q, double h) {
    Eigen::MatrixXd J(task.rows(), model.dof());
    for (int j = 0; j < model.dof(); ++j) {
      JointVector plus = q, minus = q;
      plus[j] += h;
      minus[j] -= h;
      J.col(j) = (evaluate(task, plus).e - evaluate(task, minus).e) / (2 * h);
    }
    return J;
  }

  /// Checks the Jacobian of tasks made by `make` at `trials` random configurations. Where the task
  /// function is not smooth (a distance whose witness point jumps), central differences at h and
  /// h/4 disagree; those samples are skipped and counted, and must stay rare.
  void check(const std::function<std::unique_ptr<Task>()>& make, int trials = 300) {
    SCOPED_TRACE("seed " + std::to_string(kSeed));
    int checked = 0;
    for (int trial = 0; trial < trials; ++trial) {
      const auto task = make();
      const JointVector q = random_q();
      const Evaluation at = evaluate(*task, q);
      ASSERT_TRUE(at.e.allFinite() && at.J.allFinite()) << task->name() << " trial " << trial;
      const Eigen::MatrixXd fd = finite_difference(*task, q, 1e-6);
      const Eigen::MatrixXd fd_fine = finite_difference(*task, q, 2.5e-7);
      if ((fd - fd_fine).cwiseAbs().maxCoeff() > 1e-6) continue;  // non-smooth here
      ++checked;
      EXPECT_LE((fd - at.J).cwiseAbs().maxCoeff(), 1e-6) << task->name() << " trial " << trial << "\nJ\n"
                                                         << at.J << "\nfd\n" << fd;
    }
    EXPECT_GE(checked, trials * 9 / 10) << "too many non-smooth samples for " << make()->name();
  }
};

TEST_F(TaskJacobians, PointPosition) {
  check([&] { return std::make_unique<PointPosition>(LinkPoint{palm, random_vector(0.1)}, reachable_point()); });
}

TEST_F(TaskJacobians, FrameOrientation) {
  check([&] {
    return std::make_unique<FrameOrientation>(palm, rotation_from_rpy(uniform(-3, 3), uniform(-1.5, 1.5), uniform(-3, 3)));
  });
}

TEST_F(TaskJacobians, Posture) {
  check([&] { return std::make_unique<Posture>(random_q()); });
}

TEST_F(TaskJacobians, PointPlane) {
  check([&] {
    return std::make_unique<PointPlane>(LinkPoint{link4, random_vector(0.1)}, Plane::through(reachable_point(), random_unit()),
                                        PlaneRelation::kAbove, 0.02);
  });
}

TEST_F(TaskJacobians, PointBetweenPlanes) {
  check([&] { return std::make_unique<PointBetweenPlanes>(LinkPoint{palm, random_vector(0.1)}, random_unit(), -0.1, 0.2); });
}

TEST_F(TaskJacobians, PointCylinder) {
  check([&] {
    return std::make_unique<PointCylinder>(
        LinkPoint{palm, random_vector(0.1)},
        Cylinder{.base = reachable_point(), .axis = random_unit(), .radius = 0.15, .height = 0.3}, CylinderRelation::kOutside);
  });
}

TEST_F(TaskJacobians, PointSphere) {
  check([&] {
    return std::make_unique<PointSphere>(LinkPoint{palm, random_vector(0.1)}, Sphere{reachable_point(), 0.12},
                                         SphereRelation::kInside);
  });
}

TEST_F(TaskJacobians, AxisInCone) {
  check([&] { return std::make_unique<AxisInCone>(LinkAxis{palm, random_unit()}, random_unit(), 0.05); });
}

TEST_F(TaskJacobians, AxisTowardsLine) {
  check([&] {
    return std::make_unique<AxisTowardsLine>(LinkAxis{palm, Eigen::Vector3d::UnitX()}, LinkPoint{palm, Eigen::Vector3d::Zero()},
                                             Line{reachable_point(), random_unit()}, 0.05);
  });
  // Axis and point on different links.
  check([&] {
    return std::make_unique<AxisTowardsLine>(LinkAxis{palm, random_unit()}, LinkPoint{link4, random_vector(0.1)},
                                             Line{reachable_point(), random_unit()}, 0.3);
  });
}

TEST_F(TaskJacobians, AxisTowardsPoint) {
  check([&] {
    return std::make_unique<AxisTowardsPoint>(LinkAxis{palm, random_unit()}, LinkPoint{palm, random_vector(0.1)},
                                              reachable_point(), 0.1);
  });
}

TEST_F(TaskJacobians, AxisCoplanarWithLine) {
  check([&] {
    return std::make_unique<AxisCoplanarWithLine>(LinkAxis{palm, random_unit()}, LinkPoint{palm, random_vector(0.1)},
                                                  Line{reachable_point(), random_unit()});
  });
}

TEST_F(TaskJacobians, ObstacleDistanceForEverySupportedPair) {
  const auto obstacle_plane = [&] { return Obstacle{Plane::through(reachable_point(), random_unit())}; };
  const auto obstacle_sphere = [&] { return Obstacle{Sphere{reachable_point(), 0.05}}; };
  const auto obstacle_capsule = [&] {
    const Eigen::Vector3d a = reachable_point();
    return Obstacle{Capsule{a, a + random_vector(0.2), 0.04}};
  };
  const auto obstacle_box = [&] {
    Box box;
    box.T_frame_box.linear() = rotation_from_rpy(uniform(-3, 3), uniform(-1.5, 1.5), uniform(-3, 3));
    box.T_frame_box.translation() = reachable_point();
    box.half_extents = Eigen::Vector3d(0.1, 0.05, 0.2);
    return Obstacle{box};
  };
  const auto point = [&] { return RobotPrimitive{LinkPoint{palm, random_vector(0.1)}}; };
  const auto sphere = [&] { return RobotPrimitive{LinkSphere{link4, random_vector(0.1), 0.06}}; };
  const auto capsule = [&] { return RobotPrimitive{ModelCapsule{std::uniform_int_distribution<int>(1, 8)(rng)}}; };
  using Pair = std::pair<std::function<RobotPrimitive()>, std::function<Obstacle()>>;
  for (const auto& [robot, obstacle] : {Pair{point, obstacle_plane}, Pair{sphere, obstacle_plane}, Pair{sphere, obstacle_sphere},
                                        Pair{sphere, obstacle_box}, Pair{sphere, obstacle_capsule}, Pair{capsule, obstacle_plane},
                                        Pair{capsule, obstacle_sphere}, Pair{capsule, obstacle_capsule}}) {
    check([&] { return std::make_unique<ObstacleDistance>(robot(), obstacle(), 0.05); }, 200);
  }
}

TEST_F(TaskJacobians, HeldObjectCapsuleDistance) {
  // A bottle held in the palm (a capsule the model does not carry) against a placed bottle and a plane.
  const robot::LinkCapsule held{.link = palm, .a_link = {0.18, 0.0, -0.12}, .b_link = {0.18, 0.0, 0.12}, .radius = 0.035};
  check([&] { return std::make_unique<ObstacleDistance>(held, Capsule{.a = {0.9, 0.1, 0.14}, .b = {0.9, 0.1, 0.39}, .radius = 0.04}, 0.02); });
  check([&] { return std::make_unique<ObstacleDistance>(held, Plane::through({1.14, 0.0, 0.0}, -Eigen::Vector3d::UnitX()), 0.03); });
}

TEST_F(TaskJacobians, UnsupportedObstaclePairIsRejected) {
  EXPECT_THROW(ObstacleDistance(LinkPoint{palm}, Sphere{}, 0.1), std::invalid_argument);
}

TEST_F(TaskJacobians, CapsuleSeparation) {
  check([&] { return std::make_unique<CapsuleSeparation>(ModelCapsule{2}, ModelCapsule{8}, 0.02); });
  check([&] { return std::make_unique<CapsuleSeparation>(ModelCapsule{0}, ModelCapsule{5}, 0.02); });
  // A held object in the palm against the shoulder's capsule.
  const robot::LinkCapsule held{.link = palm, .a_link = {0.18, 0.0, -0.12}, .b_link = {0.18, 0.0, 0.12}, .radius = 0.035};
  check([&] { return std::make_unique<CapsuleSeparation>(held, ModelCapsule{1}, 0.02); });
}

TEST(TaskDynamics, EqualityFollowsTheExponentialAndSaturates) {
  const auto [lower, upper] = velocity_bounds(0.3, 0.1, 0.1, {.gain = 2.0});
  EXPECT_DOUBLE_EQ(lower, -0.4);
  EXPECT_DOUBLE_EQ(upper, -0.4);
  const auto [slow_lower, slow_upper] = velocity_bounds(0.3, 0.1, 0.1, {.gain = 2.0, .max_rate = 0.25});
  EXPECT_DOUBLE_EQ(slow_lower, -0.25);
  EXPECT_DOUBLE_EQ(slow_upper, -0.25);
}

TEST(TaskDynamics, InequalityIsFreeInsideAndPulledBackOutside) {
  // e >= 0.1: inside, may decrease at most at the rate that stops it at the boundary.
  const auto [inside_lower, inside_upper] = velocity_bounds(0.3, 0.1, kInf, {.gain = 2.0});
  EXPECT_DOUBLE_EQ(inside_lower, -0.4);
  EXPECT_EQ(inside_upper, kInf);
  // Outside, pulled back, and the cap limits only the pull-back.
  const auto [outside_lower, outside_upper] = velocity_bounds(-0.4, 0.1, kInf, {.gain = 2.0, .max_rate = 0.5});
  EXPECT_DOUBLE_EQ(outside_lower, 0.5);
  EXPECT_EQ(outside_upper, kInf);
  const auto [far_inside_lower, ignored] = velocity_bounds(5.0, 0.1, kInf, {.gain = 2.0, .max_rate = 0.5});
  EXPECT_DOUBLE_EQ(far_inside_lower, -9.8);
}

TEST_F(TaskJacobians, JointPositionLimitsTightenNearTheLimit) {
  const JointPositionLimits limits(0.05, 10.0);
  robot::KinematicsData data(model);
  JointVector q = JointVector::Zero(7);
  Eigen::VectorXd lower(7), upper(7);
  const double dt = 0.001;
  limits.evaluate(TaskContext{model, data, q}, dt, lower, upper);
  // Far from the limits only the velocity limits bind.
  EXPECT_DOUBLE_EQ(upper[0], model.limits(0).velocity);
  q[0] = model.limits(0).upper - 0.06;  // 1 cm before the margin
  limits.evaluate(TaskContext{model, data, q}, dt, lower, upper);
  EXPECT_NEAR(upper[0], 10.0 * 0.01, 1e-12);
  q[0] = model.limits(0).upper - 0.01;  // inside the margin: pulled back
  limits.evaluate(TaskContext{model, data, q}, dt, lower, upper);
  EXPECT_LT(upper[0], 0.0);
  EXPECT_LE(lower[0], upper[0]);
}

}  // namespace
}  // namespace apple::control
