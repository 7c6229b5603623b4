#pragma once
// The docking evaluation of `apple eval dock` (docs/nav.md, "Docking"): in a mapped hall the EUR
// half pallet stands at a nominal place of the loading zone moved by a seeded random offset; the
// truck starts where it would look for the pallet at the nominal place (its approach pose, farther
// on) with a drive's end errors, and then runs skills::DockSkill on its own sensors (look, plan and
// drive to the approach pose, insert while re-measuring, lift) and skills::DropSkill (lowered
// again, driven forwards out of the pallet: the reverse, at a target) through executive::TruckLoop.
// Measured against the simulator's truth: where the pallet sits on the forks, whether anything
// pushed it, and the times.

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "apple/core/pose2.hpp"
#include "apple/eval/localized_truck.hpp"
#include "apple/nav/ndt_map.hpp"
#include "apple/sim/scenario.hpp"
#include "apple/skills/dock.hpp"
#include "apple/skills/drive_planner.hpp"
#include "apple/skills/drop.hpp"

namespace apple::eval {

struct DockTrialConfig {
  skills::DockConfig dock;
  skills::DropConfig drop;
  skills::DrivePlannerConfig planner;
  LocalizationConfig localization;
  double settle_s = 1.5;             // standing at the start: the localization settles, the forks go down
  double dock_timeout_s = 300.0;     // the dock skill is given up after this
  double drop_timeout_s = 60.0;
  // The placement: the pallet's offset from its nominal place (uniform in the square and the yaw
  // range), the truck's start look_back_m beyond the nominal pallet's approach pose, off its axis
  // (uniform).
  double max_pallet_offset_m = 0.2;
  double max_pallet_yaw_rad = 0.2;
  double look_back_m = 1.0;
  double max_start_lateral_m = 0.4;  // uniform, across the nominal axis
  double max_start_yaw_rad = 0.15;
};

using DockOutcome = skills::DockOutcome;

/// One control tick of the insertion.
struct DockSample {
  int trial = 0;
  double t_s = 0.0;                 // since the insertion began
  double remaining_m = 0.0;         // the docking's view: to the docked pose
  double lateral_m = 0.0;           // the docking's view: of the truck from its estimate of the axis
  double true_lateral_m = 0.0;      // the truth: of the truck from the pallet's true axis
  double true_heading_rad = 0.0;
  double speed_m_s = 0.0;
};

struct DockTrial {
  std::uint64_t seed = 0;
  DockOutcome outcome = DockOutcome::kPalletNotFound;
  std::string reason;                // a sentence for anything but kDocked
  Pose2 pallet{};                    // the truth: centre, theta the direction the forks enter
  Pose2 start{};
  double first_detection_error_m = 0.0;   // at the look pose, of the centre
  double first_detection_error_rad = 0.0;
  bool planned = false;              // the approach was planned and driven (outside the capture region)
  bool smoothed = false;             // and its path smoothed (else the lattice path)
  double approach_error_m = 0.0;     // the truth where the insertion began: off the pallet's true axis
  double approach_error_rad = 0.0;   // and turned from it
  int attempts = 0;
  int measurements = 0, rejected = 0;
  // Docked and lifted (the truth: the pallet in the truck frame against the docked pose's):
  double lateral_m = 0.0;
  double yaw_rad = 0.0;
  double along_m = 0.0;              // positive: short of fully in
  double pushed_m = 0.0;             // how far the pallet moved before the lift
  double load_kg = 0.0;              // the lift's reading
  double drop_shift_m = 0.0;         // how far it moved when lowered and driven out of
  double dock_s = 0.0;               // from the start to lifted
  double insertion_s = 0.0;          // the last insertion alone
};

struct DockTrialsResult {
  std::vector<DockTrial> trials;
  std::vector<DockSample> samples;   // the insertions, every tick
};

/// The trials' world, planner and detector, built once: trials at any placement.
class DockTrialRunner {
 public:
  /// Throws std::invalid_argument for a hall without a loading zone or a catalogue without an
  /// eur_half pallet.
  DockTrialRunner(const sim::Scenario& hall, const nav::NdtMap& map, const DockTrialConfig& config);
  ~DockTrialRunner();
  DockTrialRunner(const DockTrialRunner&) = delete;
  DockTrialRunner& operator=(const DockTrialRunner&) = delete;

  /// The pallet's nominal place (centre; theta the direction the forks enter) near the loading
  /// zone's west end, and where the truck looks for it there.
  [[nodiscard]] Pose2 nominal_pallet() const;
  [[nodiscard]] Pose2 look_pose() const;
  /// One trial: the half pallet at `pallet`, the truck starting at `start`, sensor noise and the
  /// localization seeded by `seed`; the insertion's ticks appended to `samples` (as trial `index`).
  [[nodiscard]] DockTrial run(const Pose2& pallet, const Pose2& start, int index, std::uint64_t seed, std::vector<DockSample>& samples);

  class Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

/// `trials` seeded trials (trial k: seed + k, from k = first_trial: any trial of a run can be run
/// again alone) in a World of `hall` (a generated warehouse, its loading zone free) localized in
/// `map` (the hall's frame). `progress` gets a line per trial. Throws std::invalid_argument for a
/// hall without a loading zone or a catalogue without eur_half.
[[nodiscard]] DockTrialsResult run_dock_trials(const sim::Scenario& hall, const nav::NdtMap& map, const DockTrialConfig& config, int trials,
                                               std::uint64_t seed, const std::function<void(const std::string&)>& progress = {},
                                               int first_trial = 0);

}  // namespace apple::eval
