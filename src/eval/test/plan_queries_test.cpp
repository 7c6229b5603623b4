// The planner's evaluation halls: the collision grid blocks what the scenario holds and nothing in
// its aisles, the queries are free, apart and seeded, and the planner finds paths in them.

#include "apple/eval/plan_queries.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "apple/robot/kinematics.hpp"
#include "apple/sim/scenario.hpp"

namespace apple::eval {
namespace {

/// A generated 30 x 20 m warehouse, from the shipped scenario's robot and truck.
sim::Scenario warehouse(std::uint64_t seed) {
  const std::string root = APPLE_SOURCE_ROOT;
  return generated_hall(sim::load_scenario_file(root + "/scenarios/warehouse.yaml", root), seed, {30.0, 20.0});
}

bool blocked_at(const nav::CollisionGrid& grid, double x, double y) {
  return grid.is_blocked(static_cast<int>(std::floor((x - grid.origin_m.x()) / grid.cell_m)),
                         static_cast<int>(std::floor((y - grid.origin_m.y()) / grid.cell_m)));
}

TEST(PlanQueries, TheRobotsFootprintHoldsTheTruckAndEveryArmLinkSeenFromAbove) {
  const sim::Scenario hall = warehouse(1);
  const nav::Footprint footprint = robot_footprint(hall);
  ASSERT_EQ(footprint.parts.size(), 2U);
  const nav::Rectangle truck = nav::unloaded_footprint().parts.front();
  EXPECT_EQ(footprint.parts[0].y_min_m, truck.y_min_m);
  EXPECT_EQ(footprint.parts[0].x_max_m, truck.x_max_m);
  const nav::Rectangle& arm = footprint.parts[1];
  EXPECT_LT(arm.y_min_m, -0.5) << "the arm stands out to the right, beyond the truck's 0.3 m";
  const robot::Model model = robot::Model::from_urdf_file(hall.urdf);
  robot::KinematicsData data(model);
  robot::forward_kinematics(model, hall.initial_q, data);
  for (const robot::LinkCapsule& c : model.capsules()) {
    const Eigen::Isometry3d& T = data.T_root_link[static_cast<std::size_t>(c.link)];
    for (const Eigen::Vector3d& p : {Eigen::Vector3d(T * c.a_link), Eigen::Vector3d(T * c.b_link)}) {
      EXPECT_GE(p.x() - c.radius, arm.x_min_m - 1e-12);
      EXPECT_LE(p.x() + c.radius, arm.x_max_m + 1e-12);
      EXPECT_GE(p.y() - c.radius, arm.y_min_m - 1e-12);
      EXPECT_LE(p.y() + c.radius, arm.y_max_m + 1e-12);
    }
  }
}

TEST(PlanQueries, TheGridBlocksRacksColumnsAndPalletsAndTheirMargin) {
  const sim::Scenario hall = warehouse(3);
  const nav::CollisionGrid grid = hall_collision_grid(hall, 0.1, 0.1);
  EXPECT_EQ(grid.width, 300);
  EXPECT_EQ(grid.height, 200);
  ASSERT_FALSE(hall.racks.empty());
  for (const sim::RackSpec& rack : hall.racks) {
    EXPECT_TRUE(blocked_at(grid, rack.pose.x_m, rack.pose.y_m));
    // Just beyond the rack's long side, within the margin: blocked; 0.3 m out: free unless
    // something else stands there.
    const double c = std::cos(rack.pose.theta_rad);
    const double s = std::sin(rack.pose.theta_rad);
    const double edge = 0.5 * rack.size_m.y() + 0.05;
    EXPECT_TRUE(blocked_at(grid, rack.pose.x_m - s * edge, rack.pose.y_m + c * edge));
  }
  for (const Eigen::Vector2d& pillar : hall.pillars) EXPECT_TRUE(blocked_at(grid, pillar.x(), pillar.y()));
  for (const sim::PalletSpec& pallet : hall.pallets) EXPECT_TRUE(blocked_at(grid, pallet.pose.x_m, pallet.pose.y_m));
  // The walls' margin, and a free cell in the middle of the loading zone where the truck starts.
  EXPECT_TRUE(blocked_at(grid, -14.95, 0.0));
  EXPECT_FALSE(blocked_at(grid, hall.truck.x_m, hall.truck.y_m));
  EXPECT_THROW((void)hall_collision_grid(hall, 0.0), std::invalid_argument);
  EXPECT_THROW((void)hall_collision_grid(hall, 0.1, -1.0), std::invalid_argument);
}

TEST(PlanQueries, QueriesAreFreeApartSeededAndPlannable) {
  const sim::Scenario hall = warehouse(4);
  const nav::PrimitiveSet set = nav::generate_primitives({}, {}, {}, {nav::unloaded_footprint()});
  const nav::CollisionGrid grid = hall_collision_grid(hall, set.collision_cell_m(), 0.1);
  // A budget no run reaches: every ARA* round completes, so the outcome does not depend on the clock.
  nav::LatticePlanner planner(set, grid, {.time_budget_s = 600.0});
  const std::vector<PlanQuery> queries = random_plan_queries(planner, grid, 12, 5.0, 9);
  ASSERT_EQ(queries.size(), 12u);
  const std::vector<PlanQuery> again = random_plan_queries(planner, grid, 12, 5.0, 9);
  int found = 0;
  for (std::size_t i = 0; i < queries.size(); ++i) {
    const PlanQuery& q = queries[i];
    EXPECT_DOUBLE_EQ(q.start.x_m, again[i].start.x_m);
    EXPECT_DOUBLE_EQ(q.goal.theta_rad, again[i].goal.theta_rad);
    EXPECT_GE(std::hypot(q.goal.x_m - q.start.x_m, q.goal.y_m - q.start.y_m), 5.0);
    EXPECT_FALSE(planner.is_blocked(planner.snap(q.start)));
    EXPECT_FALSE(planner.is_blocked(planner.snap(q.goal)));
    const nav::PlannedPath path = planner.plan(q.start, q.goal);
    if (path.status == nav::PlanStatus::kFound) ++found;
  }
  // Free states of one hall are connected unless boxed in by pallets: nearly all queries succeed.
  EXPECT_GE(found, 11);
}

}  // namespace
}  // namespace apple::eval
