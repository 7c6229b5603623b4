// Docking in a small generated warehouse: mapped, then seeded trials in which the truck finds the
// half pallet with its fork camera, drives to the approach pose on its localization, backs its
// forks into the pockets while re-measuring, lifts, lowers and drives out; measured against the
// simulator's truth.

#include "apple/eval/dock_trials.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "apple/eval/mapping_drive.hpp"
#include "apple/sim/warehouse.hpp"
#include "apple/sim/world.hpp"
#include "small_warehouse.hpp"

namespace apple::eval {
namespace {

TEST(DockTrials, TheForksGoInCentredAndThePalletComesOutWhereItWasLowered) {
  const sim::Scenario hall = small_warehouse(4);
  sim::World mapping_world(hall);
  MappingDriveConfig mapping;
  mapping.mapper = mapper_config_for(hall);
  nav::NdtMapper mapper(mapping.mapper, hall.truck);
  (void)run_mapping_drive(mapping_world, sim::survey_route(hall), mapper, mapping);

  const DockTrialsResult result = run_dock_trials(hall, mapper.map(), DockTrialConfig{}, 4, 11,
                                                  [](const std::string& line) { std::printf("%s\n", line.c_str()); });
  ASSERT_EQ(result.trials.size(), 4U);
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

}  // namespace
}  // namespace apple::eval
