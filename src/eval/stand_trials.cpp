#include "apple/eval/stand_trials.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>
#include <random>
#include <stdexcept>

#include "apple/eval/plan_queries.hpp"
#include "apple/robot/kinematics.hpp"
#include "apple/robot/model.hpp"
#include "apple/sim/world.hpp"
#include "apple/skills/pick_place_config.hpp"

namespace apple::eval {
namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;

// The reach map of the pick skill (its default configuration) for bottles on a EUR pallet.
skills::ReachMap bottle_reach(const sim::Scenario& hall) {
  const robot::Model model = robot::Model::from_urdf_file(hall.urdf);
  robot::KinematicsData kinematics(model);
  robot::forward_kinematics(model, JointVector::Zero(model.dof()), kinematics);
  const Eigen::Vector3d shoulder = kinematics.T_root_link[static_cast<std::size_t>(model.link_index(hall.catalog.arm.shoulder_link))].translation();
  const skills::PickPlaceConfig skill;
  return {shoulder, hall.catalog.goods_type("bottle"), hall.catalog.pallet("eur").height_m, skill.interval, hall.catalog.gripper.fingers,
          skill.target};
}

// How far the robot's outline stands out to its right (the arm's side).
double right_extent_m(const nav::Footprint& footprint) {
  double extent = 0.0;
  for (const nav::Rectangle& part : footprint.parts) extent = std::max(extent, -part.y_min_m);
  return extent;
}

}  // namespace

StandTrialsResult run_stand_trials(const sim::Scenario& hall, const nav::NdtMap& map, const StandTrialConfig& config, int trials, std::uint64_t seed,
                                   const std::function<void(const std::string&)>& progress) {
  const auto loading = std::find_if(hall.zones.begin(), hall.zones.end(), [](const sim::ZoneSpec& z) { return z.name == "loading"; });
  if (loading == hall.zones.end()) throw std::invalid_argument(fmt::format("stand trials: scenario '{}' has no loading zone", hall.name));
  const skills::ReachMap reach = bottle_reach(hall);
  skills::DrivePlanner planner = hall_drive_planner(hall, config.planner);
  const double right_extent = right_extent_m(planner.footprint());
  const catalog::PalletGeometry& eur = hall.catalog.pallet("eur");
  const catalog::GoodsGeometry& bottle = hall.catalog.goods_type("bottle");
  // North of the truck's start in the loading zone, with room round it for stands on every side.
  const Pose2 nominal{0.5 * (loading->min_m.x() + loading->max_m.x()) + 0.5, 0.5 * (loading->min_m.y() + loading->max_m.y()) + 2.0, 0.0};
  StandTrialsResult result;
  for (int t = 0; t < trials; ++t) {
    StandTrial trial;
    trial.seed = seed + static_cast<std::uint64_t>(t);
    std::mt19937_64 rng(trial.seed);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    const auto between = [&](double low, double high) { return low + (high - low) * unit(rng); };
    trial.pallet = {nominal.x_m + between(-1.0, 1.0) * config.max_pallet_offset_m, nominal.y_m + between(-1.0, 1.0) * config.max_pallet_offset_m,
                    between(-1.0, 1.0) * config.max_pallet_yaw_rad};
    const int rows = config.min_rows + static_cast<int>(unit(rng) * (config.max_rows - config.min_rows + 1));
    const int columns = config.min_columns + static_cast<int>(unit(rng) * (config.max_columns - config.min_columns + 1));
    const double pitch = between(config.min_pitch_m, config.max_pitch_m);

    // The scenario: the hall, the storage pallet and its bottles, standing on the deck.
    sim::Scenario scenario = hall;
    scenario.seed = trial.seed;
    scenario.pallets.push_back({.name = "storage", .geometry = eur, .pose = trial.pallet, .load_height_m = 0.0, .where = "stand trial"});
    std::vector<Eigen::Vector2d> goods;
    const double c = std::cos(trial.pallet.theta_rad), s = std::sin(trial.pallet.theta_rad);
    const double max_u = 0.5 * eur.length_m - bottle.radius_m - 0.01, max_v = 0.5 * eur.width_m - bottle.radius_m - 0.01;
    for (int r = 0; r < rows; ++r) {
      for (int k = 0; k < columns; ++k) {
        const double u = (k - 0.5 * (columns - 1)) * pitch, v = (r - 0.5 * (rows - 1)) * pitch;
        if (std::abs(u) > max_u || std::abs(v) > max_v) continue;
        const Eigen::Vector2d p(trial.pallet.x_m + c * u - s * v, trial.pallet.y_m + s * u + c * v);
        goods.push_back(p);
        scenario.goods.push_back({.name = fmt::format("storage_bottle_{:02d}", goods.size() - 1), .shape = bottle,
                                  .p_world_bottom = Eigen::Vector3d(p.x(), p.y(), eur.height_m), .where = "stand trial"});
      }
    }
    trial.goods = static_cast<int>(goods.size());
    trial.goods_xy = goods;

    // The stands, with the pallet in the planner's grid and every stand (and the point before it
    // on its line) free there.
    planner.reset_grid();
    planner.block(trial.pallet, Eigen::Vector2d(0.5 * eur.length_m, 0.5 * eur.width_m));
    const auto stand_free = [&](const Pose2& stand) { return planner.free(stand) && planner.free(compose(stand, {-config.drive.lead_m, 0.0, 0.0})); };
    const skills::StandPlan plan = skills::choose_stands(trial.pallet, eur, goods, reach, right_extent, config.stands, stand_free);
    trial.unreachable = static_cast<int>(plan.unreachable.size());

    sim::World world(scenario);
    LocalizedTruck truck(world, map, config.localization, trial.seed);
    truck.hold(config.settle_s);
    const double began = truck.time_s();
    const interfaces::TruckInfo info = world.truck().info();
    skills::StandDriveSkill drive(planner, truck.jobs(), info.geometry, info.limits, config.drive);
    const skills::Stand* last = nullptr;
    for (const skills::Stand& stand : plan.stands) {
      StandVisit visit;
      visit.stand = stand.pose;
      visit.side = stand.side;
      visit.goods = static_cast<int>(stand.goods.size());
      const bool same_side = last != nullptr && last->side == stand.side;
      drive.start(stand.pose, same_side ? std::optional<Pose2>(last->pose) : std::nullopt);
      const skills::SkillStatus status = truck.run(drive, config.stand_timeout_s);
      visit.planned = drive.planned();
      visit.arrived = status == skills::SkillStatus::kSucceeded;
      if (status == skills::SkillStatus::kRunning) {
        visit.reason = fmt::format("the move did not end in {:.0f} s (it was {})", config.stand_timeout_s, drive.phase_name());
      } else if (!visit.arrived) {
        visit.reason = drive.reason();
      }
      const Pose2 error = relative_pose(stand.pose, truck.truth());
      visit.along_m = error.x_m;
      visit.lateral_m = error.y_m;
      visit.heading_rad = wrap_angle(error.theta_rad);
      std::vector<Eigen::Vector2d> its_goods;
      for (const int g : stand.goods) its_goods.push_back(goods[static_cast<std::size_t>(g)]);
      visit.reachable = static_cast<int>(skills::covered_goods(truck.truth(), its_goods, reach, 0.0).size());
      if (progress) {
        progress(fmt::format("trial {} (seed {}), stand {} of {} (side {}, {}): {}; {:.1f} cm ahead, {:.1f} cm left, {:.2f} deg; {} of its {} "
                             "goods in reach",
                             t, trial.seed, trial.visits.size() + 1, plan.stands.size(), stand.side, visit.planned ? "planned" : "along the side",
                             visit.arrived ? "arrived" : visit.reason, 100.0 * visit.along_m, 100.0 * visit.lateral_m, kDeg * visit.heading_rad,
                             visit.reachable, visit.goods));
      }
      trial.visits.push_back(std::move(visit));
      last = &stand;
      if (!trial.visits.back().arrived) break;
    }
    trial.duration_s = truck.time_s() - began;
    if (progress && plan.stands.empty()) progress(fmt::format("trial {} (seed {}): no stand reaches any of its {} goods", t, trial.seed, trial.goods));
    result.trials.push_back(std::move(trial));
  }
  return result;
}

}  // namespace apple::eval
