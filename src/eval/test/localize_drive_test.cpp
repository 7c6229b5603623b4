// The localization evaluation on a short drive in a small generated warehouse: the hall mapped
// along the first stretch of the route, a pallet moved, racks restocked and people added, the same
// stretch recorded again; every method replayed on the recording stays near the truth, and
// NDT-MCL given a wrong pose mid-drive notices and recovers.

#include "apple/eval/localize_drive.hpp"

#include <fmt/core.h>
#include <gtest/gtest.h>

#include <cmath>

#include "apple/eval/mapping_drive.hpp"
#include "apple/sim/warehouse.hpp"
#include "small_warehouse.hpp"

namespace apple::eval {
namespace {

TEST(LocalizeDrive, EveryMethodStaysNearTheTruthAndNdtMclRecoversFromAKidnap) {
  const sim::Scenario hall = small_warehouse(3);
  const std::vector<Eigen::Vector2d> route = sim::survey_route(hall);
  sim::World mapping_world(hall);
  MappingDriveConfig mapping;
  mapping.mapper = mapper_config_for(hall);
  mapping.max_duration_s = 25.0;
  nav::NdtMapper mapper(mapping.mapper, hall.truck);
  (void)run_mapping_drive(mapping_world, route, mapper, mapping);

  const HallChanges changes = change_hall(hall, 0.25, 3, 3);
  EXPECT_EQ(changes.moved_pallets, 1);
  EXPECT_GT(changes.restocked_slots, 0);
  EXPECT_EQ(changes.scenario.people.size(), 3U);
  LocalizeDriveConfig config;
  config.max_duration_s = 15.0;  // within the mapped stretch
  const LocalizeRecording recording = record_localize_drive(changes.scenario, route, config);
  ASSERT_GT(recording.scans.size(), 100U);
  LocalizeDriveConfig static_only = config;
  static_only.mcl.short_term.enabled = false;
  for (const auto& [name, samples] : {std::pair{"ndt_mcl_dual_timescale", replay_ndt_mcl(recording, mapper.map(), config, 3)},
                                      std::pair{"ndt_mcl_static_map", replay_ndt_mcl(recording, mapper.map(), static_only, 3)},
                                      std::pair{"likelihood_field", replay_likelihood_field_mcl(recording, mapper.map(), config, 3)}}) {
    ASSERT_EQ(samples.size(), recording.scans.size()) << name;
    const TrajectoryError e = localize_figures(samples).error;
    EXPECT_LT(e.position_rmse_m, 0.1) << name;
    EXPECT_LT(e.position_max_m, 0.3) << name;
    EXPECT_LT(e.heading_max_rad, 0.05) << name;
  }

  // Given the pose of 5 s earlier mid-drive, NDT-MCL notices within 2 s and tracks again soon after.
  const Kidnap kidnap = kidnap_in(recording, 5.0);
  EXPECT_GT(std::hypot(kidnap.wrong_pose.x_m - recording.scans[recording.scans.size() / 2].truth.x_m,
                       kidnap.wrong_pose.y_m - recording.scans[recording.scans.size() / 2].truth.y_m),
            2.0);
  const KidnapFigures recovery = kidnap_figures(replay_ndt_mcl(recording, mapper.map(), config, 3, kidnap), kidnap);
  ASSERT_TRUE(recovery.detected);
  EXPECT_LE(recovery.detected_after_s, 2.0);
  ASSERT_TRUE(recovery.recovered);
  EXPECT_LE(recovery.recovered_after_s, 4.0);
}

// The kidnap figures of hand-made samples: lost at 1.2 s, within 5 cm from 1.5 s for 10 scans.
TEST(LocalizeDrive, KidnapFiguresCountFromTheKidnap) {
  std::vector<LocalizeSample> samples;
  for (int k = 0; k < 40; ++k) {
    const double t = 0.1 * k;
    LocalizeSample s{.t_s = t, .truth = {t, 0.0, 0.0}, .estimate = {t, 0.0, 0.0}};
    if (t >= 1.0 - 1e-9 && t < 1.5 - 1e-9) s.estimate.y_m = 3.0;  // wrong since the kidnap at 1.0 s
    s.lost = t >= 1.2 - 1e-9 && t < 1.5 - 1e-9;
    if (t >= 1.9 - 1e-9 && t < 2.0 - 1e-9) s.estimate.y_m = 0.2;  // one bad scan: the count restarts
    samples.push_back(s);
  }
  const KidnapFigures f = kidnap_figures(samples, {.at_s = 1.0, .wrong_pose = {}});
  EXPECT_TRUE(f.detected);
  EXPECT_NEAR(f.detected_after_s, 0.2, 1e-9);
  EXPECT_TRUE(f.recovered);
  EXPECT_NEAR(f.recovered_after_s, 1.0, 1e-9);  // the run from 2.0 s, not the one from 1.5 s
  samples.resize(25);                          // ends at 2.4 s: no run of 10 after 2.0 s
  EXPECT_FALSE(kidnap_figures(samples, {.at_s = 1.0, .wrong_pose = {}}).recovered);
}

}  // namespace
}  // namespace apple::eval
