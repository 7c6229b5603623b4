// Docking in a small generated warehouse: mapped, then seeded trials in which the truck finds the
// half pallet with its fork camera, drives to the approach pose on its localization, backs its
// forks into the pockets while re-measuring, lifts, lowers and drives out; measured against the
// simulator's truth.

#include "apple/eval/dock_trials.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "apple/core/pose2.hpp"
#include "small_warehouse.hpp"

namespace apple::eval {
namespace {

// The hall and its map, made once for the tests.
const MappedSmallWarehouse& mapped_hall() {
  static const MappedSmallWarehouse mapped(4);
  return mapped;
}

TEST(DockTrials, TheForksGoInCentredAndThePalletComesOutWhereItWasLowered) {
  const sim::Scenario& hall = mapped_hall().hall;
  // Two trials: under the sanitizers a dock takes about two minutes (apple eval dock runs 100).
  const DockTrialsResult result = run_dock_trials(hall, mapped_hall().map(), DockTrialConfig{}, 2, 11,
                                                  [](const std::string& line) { std::printf("%s\n", line.c_str()); });
  ASSERT_EQ(result.trials.size(), 2U);
  for (const DockTrial& t : result.trials) {
    ASSERT_EQ(t.outcome, DockOutcome::kDocked) << to_string(t.outcome) << ": " << t.reason;
    EXPECT_LT(std::abs(t.lateral_m), 0.02) << "seed " << t.seed;
    EXPECT_LT(std::abs(t.yaw_rad), std::numbers::pi / 180.0) << "seed " << t.seed;
    EXPECT_LT(std::abs(t.along_m), 0.03) << "seed " << t.seed;
    EXPECT_LT(t.pushed_m, 0.01) << "seed " << t.seed;
    EXPECT_GT(t.load_kg, 0.8 * hall.catalog.pallet("eur_half").mass_kg) << "seed " << t.seed;
    EXPECT_LT(t.drop_shift_m, 0.01) << "seed " << t.seed;
    EXPECT_GT(t.measurements, 20) << "seed " << t.seed;  // re-measured while inserting
  }
  EXPECT_FALSE(result.samples.empty());
}

// Far off the pallet's axis the approach is planned and driven first; looking away from it, the
// truck gives up after its frames with a reason; with the hall's wall closer behind the pallet than
// the fork tips reach past it, it does not drive in.
TEST(DockTrials, PlansAnApproachFromOffTheAxisAndGivesUpOnAPalletItCannotSeeOrCannotEnter) {
  const DockTrialConfig config;
  DockTrialRunner runner(mapped_hall().hall, mapped_hall().map(), config);
  std::vector<DockSample> samples;
  const Pose2 pallet = runner.nominal_pallet();
  const DockTrial planned = runner.run(pallet, compose(runner.look_pose(), {0.3, 0.6, 0.1}), 0, 21, samples);
  EXPECT_TRUE(planned.planned);
  ASSERT_EQ(planned.outcome, DockOutcome::kDocked) << to_string(planned.outcome) << ": " << planned.reason;
  EXPECT_LT(std::abs(planned.lateral_m), 0.02);
  EXPECT_LT(std::abs(planned.yaw_rad), std::numbers::pi / 180.0);

  const DockTrial blind = runner.run(pallet, compose(runner.look_pose(), {0.0, 0.0, 1.2}), 1, 22, samples);
  EXPECT_EQ(blind.outcome, DockOutcome::kPalletNotFound);
  EXPECT_NE(blind.reason.find("did not find"), std::string::npos) << blind.reason;
  EXPECT_EQ(blind.attempts, 0);

  const sim::Scenario& hall = mapped_hall().hall;
  const auto loading = std::find_if(hall.zones.begin(), hall.zones.end(), [](const sim::ZoneSpec& z) { return z.name == "loading"; });
  ASSERT_NE(loading, hall.zones.end());
  const double length_m = hall.catalog.pallet(config.dock.pallet).length_m;
  const Pose2 at_wall{loading->min_m.x() + 0.5 * length_m + 0.1, pallet.y_m, pallet.theta_rad};  // its far edge 0.2 m from the wall
  const double closer_m = pallet.x_m - at_wall.x_m;
  const DockTrial walled = runner.run(at_wall, compose(runner.look_pose(), {-closer_m, 0.0, 0.0}), 2, 23, samples);
  EXPECT_EQ(walled.outcome, DockOutcome::kObstructed) << to_string(walled.outcome) << ": " << walled.reason;
  EXPECT_NE(walled.reason.find("fork tips"), std::string::npos) << walled.reason;
  EXPECT_EQ(walled.attempts, 0);
}

}  // namespace
}  // namespace apple::eval
