#include "apple/eval/dock_trials.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>
#include <random>
#include <stdexcept>

#include "apple/core/se3.hpp"
#include "apple/perception/fork_mask.hpp"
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

// What one trial needs besides the world: the planning chain for the approach and the fork
// camera's detector, built once for all trials.
class DockTrialRunner::Impl {
 public:
  Impl(const sim::Scenario& hall, const nav::NdtMap& map, const DockTrialConfig& config)
      : hall_(hall), map_(map), config_(config), planner_(hall, config.moves) {
    const catalog::TruckGeometry& truck = hall.catalog.truck;
    const catalog::PalletGeometry& half = hall.catalog.pallet("eur_half");
    // The short side's pockets: three 100 mm stringers across 0.6 m leave 150 mm for a 100 mm fork.
    const double pocket_width = 0.5 * (half.width_m - 3.0 * 0.1);
    geometry_ = {.backrest_x_m = truck.mast_front_x_m, .fork_length_m = truck.fork_length_m, .pallet_depth_m = half.length_m,
                 .pocket_clearance_m = 0.5 * (pocket_width - truck.fork_width_m)};
    // The nominal place: near the loading zone's west end, the forks entering from the east.
    const auto loading = std::find_if(hall.zones.begin(), hall.zones.end(), [](const sim::ZoneSpec& z) { return z.name == "loading"; });
    if (loading == hall.zones.end()) throw std::invalid_argument(fmt::format("dock trials: scenario '{}' has no loading zone", hall.name));
    nominal_ = {loading->min_m.x() + 0.5 * half.length_m + config.max_pallet_offset_m + 0.4, 0.5 * (loading->min_m.y() + loading->max_m.y()),
                std::numbers::pi};
    look_pose_ = compose(nav::approach_pose(nominal_, geometry_, config.docking), {config.look_back_m, 0.0, 0.0});
  }

  Pose2 nominal_, look_pose_;

  DockTrial run(const Pose2& pallet, const Pose2& start, int index, std::uint64_t seed, std::vector<DockSample>& samples);

 private:
  // The pallet in the truck's base frame from one fork camera frame, or nothing (not found, not
  // the half pallet's short side, the camera failed).
  std::optional<Pose2> measure(sim::World& world, double fork_height_m);
  // Whether the line follower can take the truck at `pose` onto the docking line of `approach`
  // from here: near the line, and not much past the approach pose (a lattice path's end, snapped
  // to the lattice, can lie 0.1-0.2 m beyond it).
  [[nodiscard]] bool in_capture(const Pose2& pose, const Pose2& approach) const {
    const Pose2 error = relative_pose(approach, pose);
    return std::abs(error.y_m) <= config_.capture_lateral_m && std::abs(wrap_angle(error.theta_rad)) <= config_.capture_heading_rad &&
           error.x_m >= -config_.capture_behind_m;
  }

  const sim::Scenario& hall_;
  const nav::NdtMap& map_;
  const DockTrialConfig& config_;
  HallPlanner planner_;  // the hall's grid, with the pallet the camera saw
  nav::DockingGeometry geometry_;
  perception::PalletDetectorWorkspace detector_workspace_;
  interfaces::DepthFrame frame_;
};

std::optional<Pose2> DockTrialRunner::Impl::measure(sim::World& world, double fork_height_m) {
  if (world.fork_camera().capture(frame_) != interfaces::DepthCameraStatus::kOk) return std::nullopt;
  (void)perception::mask_forks(frame_.cloud, frame_.T_base_camera, hall_.catalog.truck, fork_height_m);
  // The base frame has its floor at z = 0, as the detector wants its world frame.
  const perception::PalletDetection d =
      perception::detect_pallet(frame_.cloud, frame_.T_base_camera, hall_.catalog.pallets, config_.detector, detector_workspace_);
  if (d.status != perception::PalletStatus::kFound || d.model.pallet != "eur_half" || d.model.long_side) return std::nullopt;
  return Pose2{d.center_xy.x(), d.center_xy.y(), d.pose.yaw};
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
  LocalizedTruck localized(world, map_, config_.localization, seed);
  interfaces::TruckDriver& truck = world.truck();
  const catalog::TruckGeometry& forks = hall_.catalog.truck;
  (void)truck.command_forks(forks.fork_lowest_z_m);
  localized.step_for(config_.settle_s);
  const double began = localized.time_s();
  auto fail = [&](DockOutcome outcome, std::string reason) {
    trial.outcome = outcome;
    trial.reason = std::move(reason);
    (void)truck.command({});
    return trial;
  };
  // Up to look_frames frames, a camera period apart: the first in which the pallet is found.
  auto look = [&]() -> std::optional<Pose2> {
    for (int f = 0; f < config_.look_frames; ++f) {
      if (std::optional<Pose2> seen = measure(world, localized.state().fork_height_m)) return seen;
      localized.step_for(config_.camera_period_s);
    }
    return std::nullopt;
  };

  // Look, and drive to the approach pose in front of what the camera saw.
  const std::optional<Pose2> seen = look();
  if (!seen) return fail(DockOutcome::kPalletNotFound, fmt::format("the fork camera did not find the half pallet in {} frames", config_.look_frames));
  const Pose2 pallet_map = compose(localized.estimate(), *seen);
  trial.first_detection_error_m = distance(pallet_map, pallet);
  trial.first_detection_error_rad = wrap_angle(pallet_map.theta_rad - pallet.theta_rad);
  const catalog::PalletGeometry& half = hall_.catalog.pallet("eur_half");
  planner_.reset_grid();
  planner_.block(pallet_map, Eigen::Vector2d(0.5 * half.length_m, 0.5 * half.width_m));
  // Near the pallet's axis the insertion's line follower takes the truck from where it stands; else
  // the approach pose is planned, smoothed and driven to first.
  const Pose2 approach = nav::approach_pose(pallet_map, geometry_, config_.docking);
  // A drive that stalls, leaves its path or ends beside a lattice path's end outside the capture
  // region is planned again from where it stopped.
  const DriveResult drive = drive_to(localized, planner_, approach, [&](nav::TrackStatus) { return in_capture(localized.estimate(), approach); },
                                     config_.docking.line, config_.moves);
  if (drive.plan != nav::PlanStatus::kFound) {
    return fail(DockOutcome::kNoPlan, fmt::format("no path to the approach pose: {}", nav::to_string(drive.plan)));
  }
  trial.planned = drive.drives > 0;
  trial.smoothed = drive.smooth == nav::SmoothStatus::kSmoothed;
  if (!in_capture(localized.estimate(), approach)) {
    return fail(DockOutcome::kDriveFailed, fmt::format("{} approach drives ended ({} the last) outside the line follower's reach of the "
                                                       "approach pose", config_.moves.drives, nav::to_string(drive.end)));
  }
  const Pose2 off_line = relative_pose(nav::approach_pose(pallet, geometry_, config_.docking), localized.truth());
  trial.approach_error_m = off_line.y_m;
  trial.approach_error_rad = wrap_angle(off_line.theta_rad);

  // Insert, re-measuring; a pocket it would miss: out to the approach pose, and again.
  nav::PalletDocking docking(truck.info().geometry, geometry_, config_.docking);
  const Pose2 before = pallet_truth(world);
  nav::DockCommand c;
  double inserting_since = 0.0;
  for (trial.attempts = 1; trial.attempts <= config_.attempts; ++trial.attempts) {
    docking.reset();
    const std::optional<Pose2> again = look();
    if (!again || !docking.observe(compose(localized.odometry(), *again))) {
      return fail(DockOutcome::kPalletNotFound, "the fork camera lost the half pallet at the approach pose");
    }
    ++trial.measurements;
    inserting_since = localized.time_s();
    double next_control = inserting_since, next_frame = inserting_since + config_.camera_period_s;
    const double control_period = config_.moves.control_period_s;
    while (localized.time_s() < inserting_since + config_.insert_timeout_s) {
      if (localized.time_s() + 1e-9 >= next_control) {
        next_control += control_period;
        if (localized.time_s() + 1e-9 >= next_frame) {
          next_frame += config_.camera_period_s;
          if (const std::optional<Pose2> m = measure(world, localized.state().fork_height_m)) {
            if (docking.observe(compose(localized.odometry(), *m))) {
              ++trial.measurements;
            } else {
              ++trial.rejected;
            }
          }
        }
        c = docking.command(localized.odometry());
        const Pose2 truth_error = relative_pose(nav::docked_pose(pallet, geometry_, config_.docking), localized.truth());
        samples.push_back({.trial = index, .t_s = localized.time_s() - inserting_since, .remaining_m = c.remaining_m, .lateral_m = c.lateral_m,
                           .true_lateral_m = truth_error.y_m, .true_heading_rad = wrap_angle(truth_error.theta_rad),
                           .speed_m_s = localized.state().speed_m_s});
        if (c.status != nav::DockStatus::kInserting) break;
        (void)truck.command(c.drive);
      }
      localized.step();
    }
    stop_truck(localized, 0.5);
    if (c.status != nav::DockStatus::kMisaligned) break;
    if (trial.attempts == config_.attempts) break;
    nav::LineFollowerConfig out = config_.docking.line;
    out.speed_m_s = 0.2;
    (void)follow_line(localized, nav::approach_pose(*docking.pallet(), geometry_, config_.docking), true, LineFrame::kOdometry, out, config_.moves);
  }
  trial.attempts = std::min(trial.attempts, config_.attempts);
  trial.insertion_s = localized.time_s() - inserting_since;
  if (c.status == nav::DockStatus::kMisaligned) {
    return fail(DockOutcome::kMisaligned, fmt::format("the fork tips were {:.1f} cm off the pockets' centres (clearance {:.1f} cm) in {} attempts",
                                                      100.0 * std::abs(c.tip_offset_m), 100.0 * geometry_.pocket_clearance_m, config_.attempts));
  }
  if (c.status != nav::DockStatus::kDocked) {
    return fail(DockOutcome::kTimeout, fmt::format("the insertion ended {} after {:.0f} s", nav::to_string(c.status), trial.insertion_s));
  }
  trial.pushed_m = distance(pallet_truth(world), before);

  // Lift, and measure where the pallet sits on the forks.
  (void)truck.command_forks(forks.fork_top_z_m);
  localized.step_for((forks.fork_top_z_m - forks.fork_lowest_z_m) / forks.fork_lift_speed_m_s + 0.5);
  trial.load_kg = localized.state().fork_load_kg;
  const Pose2 on_forks = relative_pose(localized.truth(), pallet_truth(world));
  const Pose2 docked_in_base = relative_pose(nav::docked_pose(pallet, geometry_, config_.docking), pallet);
  trial.lateral_m = on_forks.y_m;
  trial.yaw_rad = wrap_angle(on_forks.theta_rad - docked_in_base.theta_rad);
  trial.along_m = docked_in_base.x_m - on_forks.x_m;
  trial.dock_s = localized.time_s() - began;
  if (trial.load_kg < 0.8 * half.mass_kg) {
    return fail(DockOutcome::kNotLifted, fmt::format("the lift felt {:.1f} kg of the pallet's {:.1f} kg", trial.load_kg, half.mass_kg));
  }

  // The reverse: lower, and drive forwards out of the pallet.
  (void)truck.command_forks(forks.fork_lowest_z_m);
  localized.step_for((forks.fork_top_z_m - forks.fork_lowest_z_m) / forks.fork_lift_speed_m_s + 0.5);
  const Pose2 lowered = pallet_truth(world);
  nav::LineFollowerConfig out = config_.docking.line;
  out.speed_m_s = 0.3;
  (void)follow_line(localized, compose(localized.odometry(), {config_.drop_out_m, 0.0, 0.0}), true, LineFrame::kOdometry, out, config_.moves);
  trial.drop_shift_m = distance(pallet_truth(world), lowered);
  trial.outcome = DockOutcome::kDocked;
  (void)truck.command({});
  return trial;
}

const char* to_string(DockOutcome outcome) {
  switch (outcome) {
    case DockOutcome::kDocked: return "docked";
    case DockOutcome::kPalletNotFound: return "pallet_not_found";
    case DockOutcome::kNoPlan: return "no_plan";
    case DockOutcome::kDriveFailed: return "drive_failed";
    case DockOutcome::kMisaligned: return "misaligned";
    case DockOutcome::kTimeout: return "timeout";
    case DockOutcome::kNotLifted: return "not_lifted";
  }
  return "unknown";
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
                                 const std::function<void(const std::string&)>& progress) {
  DockTrialRunner runner(hall, map, config);
  DockTrialsResult result;
  for (int i = 0; i < trials; ++i) {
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
