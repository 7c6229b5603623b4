#pragma once
// DockSkill: picks up a pallet with the forks (docs/nav.md, "Docking"), on the truck's own sensors:
//   lower    the forks to their lowest;
//   look     fork camera frames (the truck's own forks masked) -> perception::detect_pallet, as a
//            job, until the pallet's short side is found (look_frames frames); the insertion's
//            line checked free in the planner's grid, the pallet left out;
//   approach the pallet put into the planner's grid (taken out again once it is on the forks; a
//            failed dock leaves it there, where it still stands); near its axis already (the capture region)
//            the truck stays, else DriveToSkill takes it to the approach pose in front of it;
//   insert   nav::PalletDocking backwards along the pallet's axis at the docking speed, re-measured
//            by the fork camera every camera_period_s (jumps rejected), in the odometry frame, to
//            the docked pose; a pocket it would miss stops it short, and it drives out to the
//            approach pose and tries again (attempts);
//   lift     the forks to the carrying height, the load felt by the lift (averaged over a settle).
// Ends kSucceeded with the pallet lifted, or kFailed with an outcome and a reason.

#include <cstdint>
#include <optional>
#include <string>

#include "apple/catalog/catalog.hpp"
#include "apple/core/point_cloud.hpp"
#include "apple/core/pose2.hpp"
#include "apple/nav/pallet_docking.hpp"
#include "apple/perception/pallet_detector.hpp"
#include "apple/runtime/jobs.hpp"
#include "apple/skills/drive_planner.hpp"
#include "apple/skills/drive_to.hpp"
#include "apple/skills/line_drive.hpp"
#include "apple/skills/truck_skill.hpp"

namespace apple::skills {

struct DockConfig {
  nav::DockingConfig docking;
  DriveToConfig approach;            // the planned drive to the approach pose
  perception::PalletDetectorConfig detector;
  std::string pallet = "eur_half";   // the catalogue's pallet docked, by its short side
  double camera_period_s = 0.2;      // fork camera frames while looking and inserting
  int look_frames = 5;               // frames tried before the pallet counts as not found
  // Within this of the docking line (and not past the approach pose by more than behind_m, 0.5 m
  // before the fork tips meet the face), the insertion's line follower takes the truck from where
  // it stands; farther off, the approach pose is planned for.
  GoalRegion capture{.lateral_m = 0.25, .heading_rad = 0.25, .behind_m = 0.2};
  double insert_timeout_s = 60.0;
  int attempts = 2;                  // insertions, the retries after a pocket it would have missed
  double retreat_speed_m_s = 0.2;    // out to the approach pose for the next attempt
  double stop_s = 0.5;               // standing after an insertion
  double fork_tolerance_m = 0.005;   // the forks count as at their height within this,
  double fork_margin_s = 2.0;        // and must get there this long after the lift speed would
  double lift_settle_s = 0.5;        // standing with the forks up, the load averaged over it
  double min_load_fraction = 0.8;    // of the pallet's mass the lift must feel
};

enum class DockOutcome : std::uint8_t {
  kDocked,          ///< inserted and lifted
  kPalletNotFound,  ///< the fork camera did not find it (look_frames frames)
  kNoPlan,          ///< no path to the approach pose
  kDriveFailed,     ///< the approach drive did not arrive
  kMisaligned,      ///< every attempt stopped short of a pocket it would have missed
  kTimeout,         ///< the insertion did not end in insert_timeout_s
  kNotLifted,       ///< the lift did not feel the pallet
  kForkFault,       ///< the forks did not reach a commanded height in time
  kObstructed,      ///< the truck's outline, driven in to the docked pose, would meet an obstacle of the
                    ///< grid (the fork tips, longer than the pallet, reach past it: a wall behind it)
};
[[nodiscard]] const char* to_string(DockOutcome outcome);

struct DockReport {
  DockOutcome outcome = DockOutcome::kPalletNotFound;
  std::string reason;              // for anything but kDocked
  bool found = false;              // the fork camera found the pallet
  Pose2 pallet_map{};              // the first detection, in the map (centre; theta the direction the forks enter)
  bool planned = false;            // the approach was planned and driven (outside the capture region)
  bool smoothed = false;           // and its path smoothed (else the lattice path)
  int attempts = 0;
  int measurements = 0, rejected = 0;
  double insertion_s = 0.0;        // the last insertion
  double load_kg = 0.0;            // the lift's reading, lifted
};

/// The docking geometry of `pallet`'s short side on the catalogue's truck (its pockets between
/// three 100 mm stringers).
[[nodiscard]] nav::DockingGeometry docking_geometry(const catalog::TruckGeometry& truck, const catalog::PalletGeometry& pallet);

class DockSkill final : public TruckSkill {
 public:
  /// `planner`, `jobs` and `catalog` must outlive the skill. Throws std::invalid_argument for a
  /// pallet the catalogue does not have.
  DockSkill(DrivePlanner& planner, runtime::JobRunner& jobs, const catalog::Catalog& catalog, const interfaces::TruckInfo& truck,
            const DockConfig& config = {});
  ~DockSkill() override;
  DockSkill(const DockSkill&) = delete;
  DockSkill& operator=(const DockSkill&) = delete;

  /// Docks the pallet in view of the fork camera; the skill runs from its next tick.
  void start();
  [[nodiscard]] const DockReport& report() const { return report_; }
  [[nodiscard]] const nav::DockingGeometry& geometry() const { return geometry_; }
  /// The insertion's estimate and last command (odometry frame).
  [[nodiscard]] const nav::PalletDocking& docking() const { return docking_; }
  [[nodiscard]] const nav::DockCommand& last_command() const { return command_; }
  /// Whether the truck is driving the forks into the pallet now.
  [[nodiscard]] bool inserting() const { return phase_ == Phase::kInserting; }
  /// Whether the forks are going up under the docked pallet now.
  [[nodiscard]] bool lifting() const { return phase_ == Phase::kLifting; }

  [[nodiscard]] const char* name() const override { return "dock"; }
  [[nodiscard]] const TruckSkillOutput& tick(const TruckSkillInput& input) override;
  [[nodiscard]] const char* phase_name() const override;
  [[nodiscard]] const std::string& event() const override { return event_; }

 private:
  enum class Phase : std::uint8_t { kIdle, kLowering, kLooking, kApproaching, kLookingAgain, kInserting, kStopping, kRetreating, kLifting, kDone };
  void set_phase(Phase phase, std::string event);
  void finish(DockOutcome outcome, std::string reason);
  void cancel_detection();
  // Looking: a frame every camera period, detected as a job. True on the tick a detection ended
  // (found_ holds the pallet in the base frame, or nothing).
  bool look(const TruckSkillInput& input);
  // Whether the forks, commanded to `height_m` when the phase began, are past their time.
  bool forks_late(const TruckSkillInput& input, double height_m);
  void begin_look(Phase phase, const TruckSkillInput& input, std::string event);
  // The first pose from the approach pose in to the docked pose of `pallet_map` at which the
  // planner's outline meets its grid, if any (the pallet itself must not be blocked).
  [[nodiscard]] std::optional<Pose2> insertion_obstructed_at(const Pose2& pallet_map) const;
  void begin_insertion(const TruckSkillInput& input);
  void after_insertion(const TruckSkillInput& input);

  DrivePlanner& planner_;
  runtime::JobRunner& jobs_;
  const catalog::Catalog& catalog_;
  const catalog::PalletGeometry& pallet_;
  DockConfig config_;
  nav::DockingGeometry geometry_;
  DriveToSkill drive_;
  LineDriveSkill retreat_;
  nav::PalletDocking docking_;
  Phase phase_ = Phase::kIdle;
  DockReport report_;
  Pose2 approach_{};
  DrivePlanner::BlockId pallet_block_ = 0;  // the pallet in the planner's grid
  // Looking.
  int frames_tried_ = 0;
  double next_frame_s_ = 0.0;
  bool frame_requested_ = false;
  std::optional<runtime::JobId> job_;
  PointCloud cloud_;                     // the frame's cloud, the forks masked (the job's)
  Eigen::Isometry3d T_base_camera_ = Eigen::Isometry3d::Identity();
  double fork_height_m_ = 0.0;
  Pose2 odometry_at_frame_{}, map_at_frame_{};
  perception::PalletDetectorWorkspace workspace_;
  std::optional<Pose2> found_;           // the job's result: the pallet in the base frame
  // Inserting, lifting.
  double phase_until_s_ = 0.0;
  double fork_deadline_s_ = -1.0;
  double load_sum_kg_ = 0.0;   // the lift's readings over the settle
  int load_samples_ = 0;
  double inserting_since_s_ = 0.0;
  nav::DockCommand command_;
  TruckSkillOutput out_;
  std::string event_;
};

}  // namespace apple::skills
