#include "apple/skills/dock.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "apple/perception/fork_mask.hpp"

namespace apple::skills {
namespace {

constexpr double kStringerWidth_m = 0.1;  // EUR pallets: three stringers under a short side

const catalog::PalletGeometry& find_pallet(const catalog::Catalog& catalog, const std::string& name) {
  for (const catalog::PalletGeometry& pallet : catalog.pallets) {
    if (pallet.name == name) return pallet;
  }
  throw std::invalid_argument(fmt::format("dock: the catalogue has no pallet '{}'", name));
}

}  // namespace

const char* to_string(DockOutcome outcome) {
  switch (outcome) {
    case DockOutcome::kDocked: return "docked";
    case DockOutcome::kPalletNotFound: return "pallet_not_found";
    case DockOutcome::kNoPlan: return "no_plan";
    case DockOutcome::kDriveFailed: return "drive_failed";
    case DockOutcome::kMisaligned: return "misaligned";
    case DockOutcome::kTimeout: return "timeout";
    case DockOutcome::kNotLifted: return "not_lifted";
    case DockOutcome::kForkFault: return "fork_fault";
    case DockOutcome::kObstructed: return "obstructed";
  }
  return "unknown";
}

nav::DockingGeometry docking_geometry(const catalog::TruckGeometry& truck, const catalog::PalletGeometry& pallet) {
  const double pocket_width = 0.5 * (pallet.width_m - 3.0 * kStringerWidth_m);
  return {.backrest_x_m = truck.mast_front_x_m, .fork_length_m = truck.fork_length_m, .pallet_depth_m = pallet.length_m,
          .pocket_clearance_m = 0.5 * (pocket_width - truck.fork_width_m)};
}

DockSkill::DockSkill(DrivePlanner& planner, runtime::JobRunner& jobs, const catalog::Catalog& catalog, const interfaces::TruckInfo& truck,
                     const DockConfig& config)
    : planner_(planner),
      jobs_(jobs),
      catalog_(catalog),
      pallet_(find_pallet(catalog, config.pallet)),
      config_(config),
      geometry_(docking_geometry(catalog.truck, pallet_)),
      drive_(planner, jobs, truck.geometry, truck.limits, config.approach),
      retreat_(truck.geometry),
      docking_(truck.geometry, geometry_, config.docking) {}

DockSkill::~DockSkill() { cancel_detection(); }

void DockSkill::cancel_detection() {
  if (!job_) return;
  jobs_.cancel_and_release(*job_);
  job_.reset();
}

void DockSkill::start() {
  cancel_detection();
  report_ = {};
  command_ = {};
  phase_until_s_ = -1.0;
  fork_deadline_s_ = -1.0;
  set_phase(Phase::kLowering, "lowering the forks");
}

void DockSkill::set_phase(Phase phase, std::string event) {
  phase_ = phase;
  event_ = std::move(event);
  out_.phase_changed = true;
}

void DockSkill::finish(DockOutcome outcome, std::string reason) {
  cancel_detection();
  report_.outcome = outcome;
  report_.reason = outcome == DockOutcome::kDocked ? std::string() : reason;
  set_phase(Phase::kDone, std::move(reason));
}

bool DockSkill::forks_late(const TruckSkillInput& input, double height_m) {
  if (fork_deadline_s_ < 0.0) {
    fork_deadline_s_ = input.now_s + std::abs(input.truck.fork_height_m - height_m) / catalog_.truck.fork_lift_speed_m_s + config_.fork_margin_s;
  }
  return input.now_s > fork_deadline_s_;
}

void DockSkill::begin_look(Phase phase, const TruckSkillInput& input, std::string event) {
  frames_tried_ = 0;
  frame_requested_ = false;
  next_frame_s_ = input.now_s;
  set_phase(phase, std::move(event));
}

bool DockSkill::look(const TruckSkillInput& input) {
  if (job_) {
    const runtime::JobState state = jobs_.poll(*job_);
    if (state != runtime::JobState::kDone && state != runtime::JobState::kCancelled) return false;
    jobs_.release(*job_);
    job_.reset();
    return true;
  }
  if (frame_requested_ && input.fork_frame != nullptr) {
    frame_requested_ = false;
    ++frames_tried_;
    cloud_ = input.fork_frame->cloud;
    T_base_camera_ = input.fork_frame->T_base_camera;
    fork_height_m_ = input.truck.fork_height_m;
    odometry_at_frame_ = input.odometry;
    map_at_frame_ = input.T_map_base;
    job_ = jobs_.start("detect_pallet", [this](const runtime::CancelToken&) {
      (void)perception::mask_forks(cloud_, T_base_camera_, catalog_.truck, fork_height_m_);
      // The base frame has its floor at z = 0, as the detector wants its world frame.
      const perception::PalletDetection d = perception::detect_pallet(cloud_, T_base_camera_, catalog_.pallets, config_.detector, workspace_);
      found_.reset();
      if (d.status == perception::PalletStatus::kFound && d.model.pallet == config_.pallet && !d.model.long_side) {
        found_ = Pose2{d.center_xy.x(), d.center_xy.y(), d.pose.yaw};
      }
    });
    return false;
  }
  if (!frame_requested_ && input.now_s + 1e-9 >= next_frame_s_) {
    frame_requested_ = true;
    next_frame_s_ = input.now_s + config_.camera_period_s;
    out_.request_fork_frame = true;
  }
  return false;
}

std::optional<Pose2> DockSkill::insertion_obstructed_at(const Pose2& pallet_map) const {
  const Pose2 approach = nav::approach_pose(pallet_map, geometry_, config_.docking);
  const Pose2 docked = nav::docked_pose(pallet_map, geometry_, config_.docking);
  constexpr double kStep_m = 0.05;
  const double length_m = std::hypot(docked.x_m - approach.x_m, docked.y_m - approach.y_m);
  const int steps = static_cast<int>(std::ceil(length_m / kStep_m));
  for (int i = 0; i <= steps; ++i) {
    const double s = steps == 0 ? 1.0 : static_cast<double>(i) / steps;
    const Pose2 pose{approach.x_m + s * (docked.x_m - approach.x_m), approach.y_m + s * (docked.y_m - approach.y_m), docked.theta_rad};
    if (!planner_.free(pose)) return pose;
  }
  return std::nullopt;
}

void DockSkill::begin_insertion(const TruckSkillInput& input) {
  ++report_.attempts;
  ++report_.measurements;
  inserting_since_s_ = input.now_s;
  frames_tried_ = 0;
  frame_requested_ = false;
  next_frame_s_ = input.now_s + config_.camera_period_s;
  set_phase(Phase::kInserting, fmt::format("inserting the forks, attempt {} of {}", report_.attempts, config_.attempts));
}

void DockSkill::after_insertion(const TruckSkillInput& input) {
  report_.insertion_s = input.now_s - inserting_since_s_;
  if (command_.status == nav::DockStatus::kMisaligned) {
    if (report_.attempts < config_.attempts) {
      LineDriveConfig out{.line = config_.docking.line};
      out.line.speed_m_s = config_.retreat_speed_m_s;
      retreat_.start(nav::approach_pose(*docking_.pallet(), geometry_, config_.docking), true, LineFrame::kOdometry, out);
      return set_phase(Phase::kRetreating, fmt::format("the fork tips were {:.1f} cm off the pockets: out to the approach pose",
                                                       100.0 * std::abs(command_.tip_offset_m)));
    }
    return finish(DockOutcome::kMisaligned, fmt::format("the fork tips were {:.1f} cm off the pockets' centres (clearance {:.1f} cm) in {} attempts",
                                                        100.0 * std::abs(command_.tip_offset_m), 100.0 * geometry_.pocket_clearance_m,
                                                        report_.attempts));
  }
  if (command_.status != nav::DockStatus::kDocked) {
    return finish(DockOutcome::kTimeout, fmt::format("the insertion ended {} after {:.0f} s", nav::to_string(command_.status), report_.insertion_s));
  }
  phase_until_s_ = -1.0;
  fork_deadline_s_ = -1.0;
  set_phase(Phase::kLifting, "docked: lifting");
}

const TruckSkillOutput& DockSkill::tick(const TruckSkillInput& input) {
  out_.phase_changed = false;
  out_.request_fork_frame = false;
  out_.fork_height_m.reset();
  out_.drive = stop_command(input.truck);
  out_.status = SkillStatus::kRunning;
  const catalog::TruckGeometry& forks = catalog_.truck;
  switch (phase_) {
    case Phase::kIdle: out_.status = SkillStatus::kFailed; return out_;
    case Phase::kLowering:
      out_.fork_height_m = forks.fork_lowest_z_m;
      if (std::abs(input.truck.fork_height_m - forks.fork_lowest_z_m) <= config_.fork_tolerance_m) {
        begin_look(Phase::kLooking, input, "looking for the pallet");
      } else if (forks_late(input, forks.fork_lowest_z_m)) {
        finish(DockOutcome::kForkFault, fmt::format("the forks stayed at {:.3f} m, commanded down to {:.3f} m", input.truck.fork_height_m,
                                                    forks.fork_lowest_z_m));
      }
      break;
    case Phase::kLooking:
      if (!look(input)) break;
      if (found_) {
        report_.found = true;
        report_.pallet_map = compose(map_at_frame_, *found_);
        planner_.unblock(pallet_block_);
        pallet_block_ = 0;
        if (const std::optional<Pose2> stuck = insertion_obstructed_at(report_.pallet_map)) {
          const Pose2 docked = nav::docked_pose(report_.pallet_map, geometry_, config_.docking);
          const double short_m = std::hypot(stuck->x_m - docked.x_m, stuck->y_m - docked.y_m);
          const double tips_past_m = nav::fork_tips_past_pallet_m(geometry_, config_.docking);
          finish(DockOutcome::kObstructed,
                 fmt::format("found at ({:.2f}, {:.2f}) m, but driven in, {:.2f} m short of docked, the truck would meet an obstacle "
                             "of the grid (within its {:.2f} m clearance); its fork tips reach {:.2f} m past the pallet",
                             report_.pallet_map.x_m, report_.pallet_map.y_m, short_m, planner_.clearance_m(), tips_past_m));
          break;
        }
        pallet_block_ = planner_.block(report_.pallet_map, Eigen::Vector2d(0.5 * pallet_.length_m, 0.5 * pallet_.width_m));
        approach_ = nav::approach_pose(report_.pallet_map, geometry_, config_.docking);
        drive_.start(approach_, config_.capture);
        set_phase(Phase::kApproaching, fmt::format("found at ({:.2f}, {:.2f}) m: to its approach pose", report_.pallet_map.x_m, report_.pallet_map.y_m));
      } else if (frames_tried_ >= config_.look_frames) {
        finish(DockOutcome::kPalletNotFound, fmt::format("the fork camera did not find the {} in {} frames", config_.pallet, config_.look_frames));
      }
      break;
    case Phase::kApproaching: {
      const TruckSkillOutput& drive = drive_.tick(input);
      out_.drive = drive.drive;
      if (drive.status == SkillStatus::kRunning) break;
      const DriveToResult& result = drive_.result();
      report_.planned = result.drives > 0;
      report_.smoothed = result.smooth == nav::SmoothStatus::kSmoothed;
      out_.drive = stop_command(input.truck);
      if (result.plan != nav::PlanStatus::kFound) {
        finish(DockOutcome::kNoPlan, fmt::format("no path to the approach pose: {}", result.reason));
      } else if (!config_.capture.contains(approach_, input.T_map_base)) {
        finish(DockOutcome::kDriveFailed, fmt::format("the approach ended outside the line follower's reach of the approach pose: {}",
                                                      drive.status == SkillStatus::kFailed ? result.reason : "arrived beside it"));
      } else {
        begin_look(Phase::kLookingAgain, input, "at the approach pose: measuring the pallet");
      }
      break;
    }
    case Phase::kLookingAgain:
      if (!look(input)) break;
      if (found_) {
        docking_.reset();
        if (docking_.observe(compose(odometry_at_frame_, *found_))) {
          begin_insertion(input);
          break;
        }
      }
      if (found_ || frames_tried_ >= config_.look_frames) finish(DockOutcome::kPalletNotFound, "the fork camera lost the pallet at the approach pose");
      break;
    case Phase::kInserting:
      if (look(input) && found_) {
        if (docking_.observe(compose(odometry_at_frame_, *found_))) {
          ++report_.measurements;
        } else {
          ++report_.rejected;
        }
      }
      command_ = docking_.command(input.odometry);
      if (command_.status == nav::DockStatus::kInserting && input.now_s < inserting_since_s_ + config_.insert_timeout_s) {
        out_.drive = command_.drive;
        break;
      }
      cancel_detection();
      out_.request_fork_frame = false;
      phase_until_s_ = input.now_s + config_.stop_s;
      set_phase(Phase::kStopping, fmt::format("the insertion ended {}", nav::to_string(command_.status)));
      break;
    case Phase::kStopping:
      if (input.now_s + 1e-9 >= phase_until_s_) after_insertion(input);
      break;
    case Phase::kRetreating: {
      const TruckSkillOutput& line = retreat_.tick(input);
      out_.drive = line.drive;
      if (line.status != SkillStatus::kRunning) begin_look(Phase::kLookingAgain, input, "back at the approach pose: measuring the pallet");
      break;
    }
    case Phase::kLifting:
      out_.fork_height_m = forks.fork_top_z_m;
      if (phase_until_s_ < 0.0) {
        if (std::abs(input.truck.fork_height_m - forks.fork_top_z_m) <= config_.fork_tolerance_m) {
          phase_until_s_ = input.now_s + config_.lift_settle_s;
          load_sum_kg_ = 0.0;
          load_samples_ = 0;
        } else if (forks_late(input, forks.fork_top_z_m)) {
          finish(DockOutcome::kForkFault, fmt::format("the forks stayed at {:.3f} m, commanded up to {:.3f} m", input.truck.fork_height_m,
                                                      forks.fork_top_z_m));
        }
      } else {
        // The load averaged over the settle: the pallet bounces on the forks as they stop, and
        // one reading can fall into a bounce (0 kg while it is in the air).
        load_sum_kg_ += input.truck.fork_load_kg;
        ++load_samples_;
        if (input.now_s + 1e-9 < phase_until_s_) break;
        report_.load_kg = load_sum_kg_ / static_cast<double>(load_samples_);
        if (report_.load_kg < config_.min_load_fraction * pallet_.mass_kg) {
          finish(DockOutcome::kNotLifted, fmt::format("the lift felt {:.1f} kg of the pallet's {:.1f} kg", report_.load_kg, pallet_.mass_kg));
        } else {
          planner_.unblock(pallet_block_);
          pallet_block_ = 0;
          finish(DockOutcome::kDocked, fmt::format("lifted, {:.1f} kg on the forks", report_.load_kg));
        }
      }
      break;
    case Phase::kDone: break;
  }
  if (phase_ == Phase::kDone) out_.status = report_.outcome == DockOutcome::kDocked ? SkillStatus::kSucceeded : SkillStatus::kFailed;
  return out_;
}

const char* DockSkill::phase_name() const {
  switch (phase_) {
    case Phase::kIdle: return "idle";
    case Phase::kLowering: return "lowering";
    case Phase::kLooking: return "looking";
    case Phase::kApproaching: return "approaching";
    case Phase::kLookingAgain: return "measuring";
    case Phase::kInserting: return "inserting";
    case Phase::kStopping: return "stopping";
    case Phase::kRetreating: return "retreating";
    case Phase::kLifting: return "lifting";
    case Phase::kDone: return "done";
  }
  return "unknown";
}

}  // namespace apple::skills
