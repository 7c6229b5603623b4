#pragma once
// The stand evaluation of `apple eval stands` (docs/pick_place.md, "Stands"): in a mapped hall a
// EUR storage pallet of bottles (a seeded grid, the pallet moved and turned at random) stands in
// the loading zone; the stands that cover its goods are chosen (skills::choose_stands on the reach
// map of the pick skill), and the truck drives to each in turn with skills::StandDriveSkill on its
// localization, through executive::TruckLoop: to the first stand of a side by a planned drive
// (lattice, smoother, MPC) to a point on the stand's line before it and then along the line, to the
// next stand on the same side along the side. Measured against the simulator's truth: how far from
// each stand the truck stopped, and
// whether the goods the stand is for are still in the arm's reach from where it really stands.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "apple/core/pose2.hpp"
#include "apple/eval/localized_truck.hpp"
#include "apple/nav/ndt_map.hpp"
#include "apple/sim/scenario.hpp"
#include "apple/skills/drive_planner.hpp"
#include "apple/skills/stand_drive.hpp"
#include "apple/skills/stands.hpp"

namespace apple::eval {

struct StandTrialConfig {
  skills::StandConfig stands;
  skills::StandDriveConfig drive;
  skills::DrivePlannerConfig planner;
  LocalizationConfig localization;
  double settle_s = 1.5;
  double stand_timeout_s = 300.0;   // a move to a stand is given up after this
  // The layout: the pallet moved (uniform) from its place in the loading zone and turned; a grid of
  // rows x columns bottles at a pitch (uniform in the ranges), clipped to the deck.
  double max_pallet_offset_m = 0.3;
  double max_pallet_yaw_rad = 0.3;
  int min_rows = 2, max_rows = 5;
  int min_columns = 3, max_columns = 7;
  double min_pitch_m = 0.07, max_pitch_m = 0.17;
};

struct StandVisit {
  Pose2 stand{};
  int side = 0;
  int goods = 0;                // the goods it is for
  bool planned = false;         // entered by a planned drive (else along the side from the last stand)
  bool arrived = false;
  std::string reason;           // when not arrived
  double along_m = 0.0;         // the truth in the stand's frame: ahead of it
  double lateral_m = 0.0;       // left of it
  double heading_rad = 0.0;
  int reachable = 0;            // of its goods, those the arm reaches from the true pose (no margin)
};

struct StandTrial {
  std::uint64_t seed = 0;
  Pose2 pallet{};
  int goods = 0;
  std::vector<Eigen::Vector2d> goods_xy;  // their axes (map frame)
  int unreachable = 0;          // goods no stand reaches
  std::vector<StandVisit> visits;
  double duration_s = 0.0;      // from the start to the last stand
};

struct StandTrialsResult {
  std::vector<StandTrial> trials;
};

/// `trials` seeded trials (seeds seed, seed + 1, ...) in a World of `hall` (a generated warehouse)
/// localized in `map`. `progress` gets a line per stand. Throws std::invalid_argument for a hall
/// without a loading zone.
[[nodiscard]] StandTrialsResult run_stand_trials(const sim::Scenario& hall, const nav::NdtMap& map, const StandTrialConfig& config, int trials,
                                                 std::uint64_t seed, const std::function<void(const std::string&)>& progress = {});

}  // namespace apple::eval
