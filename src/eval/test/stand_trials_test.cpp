// Stands in a small generated warehouse: mapped, then seeded storage pallets of bottles in the
// loading zone; the truck drives to each chosen stand on its localization and stops within the
// issue's 2 cm and 1 deg of it, where the goods the stand is for are still in the arm's reach.

#include "apple/eval/stand_trials.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "small_warehouse.hpp"

namespace apple::eval {
namespace {

TEST(StandTrials, TheTruckStopsAtEveryStandWithItsGoodsInReach) {
  const MappedSmallWarehouse mapped(4);

  const StandTrialsResult result =
      run_stand_trials(mapped.hall, mapped.map(), StandTrialConfig{}, 2, 5, [](const std::string& line) { std::printf("%s\n", line.c_str()); });
  ASSERT_EQ(result.trials.size(), 2U);
  int stands = 0;
  for (const StandTrial& trial : result.trials) {
    EXPECT_EQ(trial.unreachable, 0) << "seed " << trial.seed;
    int goods = 0;
    for (const StandVisit& visit : trial.visits) {
      ++stands;
      ASSERT_TRUE(visit.arrived) << visit.reason;
      EXPECT_LE(std::hypot(visit.along_m, visit.lateral_m), 0.02) << "seed " << trial.seed;
      EXPECT_LE(std::abs(visit.heading_rad), std::numbers::pi / 180.0) << "seed " << trial.seed;
      EXPECT_EQ(visit.reachable, visit.goods) << "seed " << trial.seed;
      goods += visit.goods;
    }
    EXPECT_EQ(goods, trial.goods) << "seed " << trial.seed;
  }
  EXPECT_GE(stands, 3) << "the layouts need the truck to move between stands";
}

}  // namespace
}  // namespace apple::eval
