#include "apple/eval/plan_queries.hpp"

#include <fmt/core.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>
#include <random>
#include <stdexcept>
#include <utility>

#include "apple/nav/lattice.hpp"
#include "apple/robot/kinematics.hpp"
#include "apple/sim/warehouse.hpp"

namespace apple::eval {
namespace {

/// Blocks every cell of `grid` that the rectangle (centre, half extents, heading) grown by
/// `margin` covers in part.
void block_rectangle(nav::CollisionGrid& grid, const Eigen::Vector2d& centre, const Eigen::Vector2d& half, double theta, double margin) {
  (void)nav::for_each_covered_cell(grid.cell_m, centre - grid.origin_m, half + Eigen::Vector2d::Constant(margin), theta, [&](int x, int y) {
    if (x >= 0 && y >= 0 && x < grid.width && y < grid.height) {
      grid.blocked[static_cast<std::size_t>(x) + static_cast<std::size_t>(grid.width) * static_cast<std::size_t>(y)] = 1;
    }
    return true;
  });
}

}  // namespace

sim::Scenario generated_hall(const sim::Scenario& base, std::uint64_t seed, const Eigen::Vector2d& size_m) {
  sim::Scenario hall = base;
  hall.pillars.clear();
  hall.racks.clear();
  hall.pallets.clear();
  hall.zones.clear();
  hall.people.clear();
  hall.goods.clear();
  sim::generate_warehouse({.seed = seed, .size_m = size_m, .people = 0}, hall);
  return hall;
}

nav::CollisionGrid hall_collision_grid(const sim::Scenario& scenario, double cell_m, double margin_m) {
  if (!(cell_m > 0.0) || !(margin_m >= 0.0)) {
    throw std::invalid_argument(fmt::format("hall_collision_grid: expected a cell > 0 and a margin >= 0, got {} m and {} m", cell_m, margin_m));
  }
  const Eigen::Vector2d size = scenario.hall_size_m;
  nav::CollisionGrid grid{.cell_m = cell_m,
                          .origin_m = -0.5 * size,
                          .width = static_cast<int>(std::ceil(size.x() / cell_m - 1e-9)),
                          .height = static_cast<int>(std::ceil(size.y() / cell_m - 1e-9)),
                          .blocked = {}};
  grid.blocked.assign(static_cast<std::size_t>(grid.width) * static_cast<std::size_t>(grid.height), 0);
  // The walls: a band of the margin inside the hall (outside it is blocked by the grid's edge).
  if (margin_m > 0.0) {
    block_rectangle(grid, {0.0, 0.5 * size.y()}, {0.5 * size.x(), 0.0}, 0.0, margin_m);
    block_rectangle(grid, {0.0, -0.5 * size.y()}, {0.5 * size.x(), 0.0}, 0.0, margin_m);
    block_rectangle(grid, {0.5 * size.x(), 0.0}, {0.0, 0.5 * size.y()}, 0.0, margin_m);
    block_rectangle(grid, {-0.5 * size.x(), 0.0}, {0.0, 0.5 * size.y()}, 0.0, margin_m);
  }
  for (const Eigen::Vector2d& pillar : scenario.pillars) block_rectangle(grid, pillar, {0.2, 0.2}, 0.0, margin_m);
  for (const sim::RackSpec& rack : scenario.racks) {
    block_rectangle(grid, {rack.pose.x_m, rack.pose.y_m}, 0.5 * rack.size_m.head<2>(), rack.pose.theta_rad, margin_m);
  }
  for (const sim::PalletSpec& pallet : scenario.pallets) {
    block_rectangle(grid, {pallet.pose.x_m, pallet.pose.y_m}, {0.5 * pallet.geometry.length_m, 0.5 * pallet.geometry.width_m},
                    pallet.pose.theta_rad, margin_m);
  }
  return grid;
}

std::vector<PlanQuery> random_plan_queries(const nav::LatticePlanner& planner, const nav::CollisionGrid& grid, int count,
                                           double min_distance_m, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> x(grid.origin_m.x(), grid.origin_m.x() + grid.width * grid.cell_m);
  std::uniform_real_distribution<double> y(grid.origin_m.y(), grid.origin_m.y() + grid.height * grid.cell_m);
  std::uniform_real_distribution<double> heading(-std::numbers::pi, std::numbers::pi);
  // A random pose snapped to the lattice, kept if the footprint is free there.
  auto draw = [&](int& attempts) {
    while (attempts-- > 0) {
      const nav::LatticeState s = planner.snap({.x_m = x(rng), .y_m = y(rng), .theta_rad = heading(rng)});
      if (!planner.is_blocked(s)) return std::optional<Pose2>(planner.pose_of(s));
    }
    return std::optional<Pose2>();
  };
  std::vector<PlanQuery> queries;
  int attempts = 100000;
  while (static_cast<int>(queries.size()) < count) {
    const std::optional<Pose2> a = draw(attempts);
    const std::optional<Pose2> b = draw(attempts);
    if (!a || !b) throw std::invalid_argument(fmt::format("random_plan_queries: no free pair {} m apart found in 100,000 draws", min_distance_m));
    if (std::hypot(a->x_m - b->x_m, a->y_m - b->y_m) >= min_distance_m) queries.push_back({*a, *b});
  }
  return queries;
}

nav::Footprint robot_footprint(const sim::Scenario& scenario) {
  const robot::Model model = robot::Model::from_urdf_file(scenario.urdf);
  robot::KinematicsData data(model);
  robot::forward_kinematics(model, scenario.initial_q, data);
  Eigen::AlignedBox2d arm;
  for (const robot::LinkCapsule& c : model.capsules()) {
    const Eigen::Isometry3d& T = data.T_root_link[static_cast<std::size_t>(c.link)];
    for (const Eigen::Vector3d& end : {Eigen::Vector3d(T * c.a_link), Eigen::Vector3d(T * c.b_link)}) {
      arm.extend(end.head<2>() - Eigen::Vector2d::Constant(c.radius));
      arm.extend(end.head<2>() + Eigen::Vector2d::Constant(c.radius));
    }
  }
  nav::Footprint footprint = nav::unloaded_footprint();
  footprint.name = "unloaded, with the arm";
  if (!arm.isEmpty()) {
    footprint.parts.push_back({.x_min_m = arm.min().x(), .x_max_m = arm.max().x(), .y_min_m = arm.min().y(), .y_max_m = arm.max().y()});
  }
  return footprint;
}

skills::DrivePlanner hall_drive_planner(const sim::Scenario& scenario, const skills::DrivePlannerConfig& config) {
  const interfaces::TricycleGeometry geometry{.wheelbase_m = scenario.catalog.truck.wheelbase_m,
                                              .drive_wheel_radius_m = 0.5 * scenario.catalog.truck.drive_wheel_diameter_m};
  const nav::Footprint footprint = robot_footprint(scenario);
  nav::PrimitiveSet set = nav::generate_primitives({}, geometry, interfaces::TricycleLimits{}, {footprint});
  nav::CollisionGrid grid = hall_collision_grid(scenario, set.collision_cell_m(), config.clearance_m);
  return skills::DrivePlanner(std::move(set), std::move(grid), footprint, geometry, interfaces::TricycleLimits{}, config);
}

}  // namespace apple::eval
