#include "apple/eval/dock_trials.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>

#include "apple/core/se3.hpp"
#include "apple/eval/plan_queries.hpp"
#include "apple/sim/world.hpp"

namespace apple::eval {
namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;

double distance(const Pose2& a, const Pose2& b) { return std::hypot(a.x_m - b.x_m, a.y_m - b.y_m); }

// The half pallet's truth as docking sees a pallet: its centre, theta the direction the forks
// enter it. The truck docks on the pallet body's +x side, so the forks enter along its -x.
Pose2 pallet_truth(const sim::World& world) {
  const Pose2 body = planar_pose(world.T_world_body("half_pallet"));
  return {body.x_m, body.y_m, body.theta_rad + std::numbers::pi};
}

}  // namespace

// What one trial needs besides the world: the planning chain for the approach, built once for all
// trials.
class DockTrialRunner::Impl {
 public:
  Impl(const sim::Scenario& hall, const nav::NdtMap& map, const DockTrialConfig& config)
      : hall_(hall), map_(map), config_(config), planner_(hall_drive_planner(hall, config.planner)) {
    const catalog::PalletGeometry& half = hall.catalog.pallet(config.dock.pallet);
    const nav::DockingGeometry geometry = skills::docking_geometry(hall.catalog.truck, half);
    // The nominal place: near the loading zone's west end, the forks entering from the east, with
    // room behind the pallet for the fork tips, which reach past it.
    const auto loading = std::find_if(hall.zones.begin(), hall.zones.end(), [](const sim::ZoneSpec& z) { return z.name == "loading"; });
    if (loading == hall.zones.end()) throw std::invalid_argument(fmt::format("dock trials: scenario '{}' has no loading zone", hall.name));
    const double tips_past_pallet_m = nav::fork_tips_past_pallet_m(geometry, config.dock.docking);
    nominal_ = {loading->min_m.x() + 0.5 * half.length_m + config.max_pallet_offset_m + tips_past_pallet_m + config.planner.clearance_m + 0.3,
                0.5 * (loading->min_m.y() + loading->max_m.y()), std::numbers::pi};
    look_pose_ = compose(nav::approach_pose(nominal_, geometry, config.dock.docking), {config.look_back_m, 0.0, 0.0});
  }

  Pose2 nominal_, look_pose_;

  DockTrial run(const Pose2& pallet, const Pose2& start, int index, std::uint64_t seed, std::vector<DockSample>& samples);

 private:
  // Steps `skill` until it ends or `timeout_s` passes, calling `watch` after every step with the
  // truth at that step's tick.
  static executive::LoopStatus run_skill(LocalizedTruck& truck, skills::TruckSkill& skill, double timeout_s,
                                         const std::function<void(const Pose2&)>& watch);

  const sim::Scenario& hall_;
  const nav::NdtMap& map_;
  const DockTrialConfig& config_;
  skills::DrivePlanner planner_;  // the hall's grid; the dock skill puts the pallet it saw into it
};

executive::LoopStatus DockTrialRunner::Impl::run_skill(LocalizedTruck& truck, skills::TruckSkill& skill, double timeout_s,
                                                       const std::function<void(const Pose2&)>& watch) {
  const double until = truck.time_s() + timeout_s;
  executive::LoopStatus status = executive::LoopStatus::kRunning;
  while (status == executive::LoopStatus::kRunning && truck.time_s() < until) {
    const Pose2 truth = truck.truth();
    status = truck.loop().step(skill);
    watch(truth);
  }
  if (status == executive::LoopStatus::kDriverFault) throw std::runtime_error(fmt::format("dock trial: {}", truck.loop().error()));
  return status;
}

DockTrial DockTrialRunner::Impl::run(const Pose2& pallet, const Pose2& start, int index, std::uint64_t seed, std::vector<DockSample>& samples) {
  DockTrial trial;
  trial.seed = seed;
  trial.pallet = pallet;
  trial.start = start;
  sim::Scenario scenario = hall_;
  scenario.seed = seed;
  scenario.truck = start;
  scenario.half_pallet_on_forks = false;
  scenario.half_pallet_on_floor = Pose2{pallet.x_m, pallet.y_m, pallet.theta_rad - std::numbers::pi};
  sim::World world(scenario);
  LocalizedTruck truck(world, map_, config_.localization, seed);
  planner_.reset_grid();  // the hall as built: the last trial's pallet stood elsewhere
  const catalog::TruckGeometry& forks = hall_.catalog.truck;
  const interfaces::TruckInfo info = world.truck().info();
  (void)truck.loop().command_forks(forks.fork_lowest_z_m);
  truck.hold(config_.settle_s);
  const double began = truck.time_s();

  // Dock, watching the insertion against the truth.
  skills::DockSkill dock(planner_, truck.jobs(), hall_.catalog, info, config_.dock);
  dock.start();
  const nav::DockingGeometry& geometry = dock.geometry();
  const Pose2 true_docked = nav::docked_pose(pallet, geometry, config_.dock.docking);
  Pose2 before{};
  bool was_inserting = false, lifting_seen = false;
  int attempt_seen = 0;
  double inserting_since = 0.0;
  const executive::LoopStatus docked = run_skill(truck, dock, config_.dock_timeout_s, [&](const Pose2& truth) {
    if (dock.inserting() && dock.report().attempts != attempt_seen) {
      attempt_seen = dock.report().attempts;
      inserting_since = truck.time_s();
      if (attempt_seen == 1) {
        const Pose2 off_line = relative_pose(nav::approach_pose(pallet, geometry, config_.dock.docking), truth);
        trial.approach_error_m = off_line.y_m;
        trial.approach_error_rad = wrap_angle(off_line.theta_rad);
        before = pallet_truth(world);
      }
    }
    if (dock.inserting() || was_inserting) {
      const nav::DockCommand& c = dock.last_command();
      const Pose2 truth_error = relative_pose(true_docked, truth);
      samples.push_back({.trial = index, .t_s = truck.time_s() - inserting_since, .remaining_m = c.remaining_m, .lateral_m = c.lateral_m,
                         .true_lateral_m = truth_error.y_m, .true_heading_rad = wrap_angle(truth_error.theta_rad),
                         .speed_m_s = truck.state().speed_m_s});
    }
    was_inserting = dock.inserting();
    if (dock.lifting() && !lifting_seen) {
      lifting_seen = true;
      trial.pushed_m = distance(pallet_truth(world), before);
    }
  });
  const skills::DockReport& report = dock.report();
  trial.outcome = report.outcome;
  trial.reason = report.reason;
  if (docked == executive::LoopStatus::kRunning) {
    trial.outcome = DockOutcome::kTimeout;
    trial.reason = fmt::format("the dock skill did not end in {:.0f} s (it was {})", config_.dock_timeout_s, dock.phase_name());
  }
  if (report.found) {
    trial.first_detection_error_m = distance(report.pallet_map, pallet);
    trial.first_detection_error_rad = wrap_angle(report.pallet_map.theta_rad - pallet.theta_rad);
  }
  trial.planned = report.planned;
  trial.smoothed = report.smoothed;
  trial.attempts = report.attempts;
  trial.measurements = report.measurements;
  trial.rejected = report.rejected;
  trial.insertion_s = report.insertion_s;
  trial.load_kg = report.load_kg;
  trial.dock_s = truck.time_s() - began;
  if (lifting_seen) {
    // Where the pallet sits on the forks.
    const Pose2 on_forks = relative_pose(truck.truth(), pallet_truth(world));
    const Pose2 docked_in_base = relative_pose(true_docked, pallet);
    trial.lateral_m = on_forks.y_m;
    trial.yaw_rad = wrap_angle(on_forks.theta_rad - docked_in_base.theta_rad);
    trial.along_m = docked_in_base.x_m - on_forks.x_m;
  }
  if (trial.outcome != DockOutcome::kDocked) return trial;

  // The reverse: lower, and drive forwards out of the pallet.
  skills::DropSkill drop(info.geometry, forks, config_.drop);
  drop.start();
  Pose2 lowered = pallet_truth(world);
  bool lowered_seen = false;
  (void)run_skill(truck, drop, config_.drop_timeout_s, [&](const Pose2&) {
    if (drop.driving_out() && !lowered_seen) {
      lowered_seen = true;
      lowered = pallet_truth(world);
    }
  });
  trial.drop_shift_m = distance(pallet_truth(world), lowered);
  return trial;
}

DockTrialRunner::DockTrialRunner(const sim::Scenario& hall, const nav::NdtMap& map, const DockTrialConfig& config)
    : impl_(std::make_unique<Impl>(hall, map, config)) {}
DockTrialRunner::~DockTrialRunner() = default;
Pose2 DockTrialRunner::nominal_pallet() const { return impl_->nominal_; }
Pose2 DockTrialRunner::look_pose() const { return impl_->look_pose_; }
DockTrial DockTrialRunner::run(const Pose2& pallet, const Pose2& start, int index, std::uint64_t seed, std::vector<DockSample>& samples) {
  return impl_->run(pallet, start, index, seed, samples);
}

DockTrialsResult run_dock_trials(const sim::Scenario& hall, const nav::NdtMap& map, const DockTrialConfig& config, int trials, std::uint64_t seed,
                                 const std::function<void(const std::string&)>& progress, int first_trial) {
  DockTrialRunner runner(hall, map, config);
  DockTrialsResult result;
  for (int i = first_trial; i < first_trial + trials; ++i) {
    const std::uint64_t trial_seed = seed + static_cast<std::uint64_t>(i);
    std::mt19937_64 rng(trial_seed);
    std::uniform_real_distribution<double> offset(-config.max_pallet_offset_m, config.max_pallet_offset_m);
    std::uniform_real_distribution<double> yaw(-config.max_pallet_yaw_rad, config.max_pallet_yaw_rad);
    std::uniform_real_distribution<double> start_lateral(-config.max_start_lateral_m, config.max_start_lateral_m);
    std::uniform_real_distribution<double> start_yaw(-config.max_start_yaw_rad, config.max_start_yaw_rad);
    const Pose2 nominal = runner.nominal_pallet();
    const Pose2 pallet{nominal.x_m + offset(rng), nominal.y_m + offset(rng), nominal.theta_rad + yaw(rng)};
    const Pose2 start = compose(runner.look_pose(), {0.0, start_lateral(rng), start_yaw(rng)});
    DockTrial trial = runner.run(pallet, start, i, trial_seed, result.samples);
    if (progress) {
      if (trial.outcome == DockOutcome::kDocked) {
        progress(fmt::format("trial {} (seed {}): docked in {:.0f} s ({}, {} attempt(s), {} measurements, {} rejected): lateral {:.1f} mm, "
                             "yaw {:.2f} deg, {:.1f} mm short, pushed {:.1f} mm; dropped, moved {:.1f} mm",
                             i, trial_seed, trial.dock_s, trial.planned ? "approach planned" : "from where it stood", trial.attempts,
                             trial.measurements, trial.rejected, 1e3 * trial.lateral_m, kDeg * trial.yaw_rad, 1e3 * trial.along_m,
                             1e3 * trial.pushed_m, 1e3 * trial.drop_shift_m));
      } else {
        progress(fmt::format("trial {} (seed {}): {}: {}", i, trial_seed, to_string(trial.outcome), trial.reason));
      }
    }
    result.trials.push_back(std::move(trial));
  }
  return result;
}

}  // namespace apple::eval
