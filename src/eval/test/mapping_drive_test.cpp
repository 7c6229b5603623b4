// The mapping drive on a small generated warehouse: the route is completed, registration keeps the
// estimate within centimetres of the truth while the odometry drifts by far more, and the map's
// Gaussians lie on the hall's surfaces.

#include "apple/eval/mapping_drive.hpp"

#include <fmt/core.h>
#include <gtest/gtest.h>

#include "apple/sim/scenario.hpp"
#include "apple/sim/warehouse.hpp"
#include "small_warehouse.hpp"

namespace apple::eval {
namespace {

TEST(MappingDrive, RegistrationKeepsTheTruckWhereItIsAndTheMapOnTheWalls) {
  for (const std::uint64_t seed : {2U, 5U}) {
    const sim::Scenario scenario = small_warehouse(seed);
    sim::World world(scenario);
    MappingDriveConfig config;
    config.mapper.map.origin_m = Eigen::Vector3d(-13.0, -9.5, -0.2);
    config.mapper.map.size_m = Eigen::Vector3d(26.0, 19.0, 5.0);
    nav::NdtMapper mapper(config.mapper, scenario.truck);
    const MappingDriveResult drive = run_mapping_drive(world, sim::survey_route(scenario), mapper, config);
    EXPECT_TRUE(drive.completed) << "seed " << seed;
    EXPECT_GT(drive.distance_m, 30.0) << "seed " << seed;
    const TrajectoryError mapping = trajectory_error(drive.samples);
    const TrajectoryError odometry = trajectory_error(drive.samples, true);
    EXPECT_LT(mapping.position_rmse_m, 0.1) << "seed " << seed;
    EXPECT_LT(mapping.position_max_m, 0.25) << "seed " << seed;
    EXPECT_LT(mapping.heading_max_rad, 0.02) << "seed " << seed;
    EXPECT_LT(2.0 * mapping.position_rmse_m, odometry.position_rmse_m) << "seed " << seed << ": registration did not help";
    const MapAgreement agreement = map_agreement(mapper.map(), world);
    EXPECT_GT(agreement.occupied, 1000U) << "seed " << seed;
    EXPECT_GT(agreement.fraction, 0.95) << "seed " << seed;
  }
}

TEST(MappingDrive, AHallWithoutAislesHasNoSurveyRoute) {
  const std::string text =
      "name: plain\nseed: 1\nrobot:\n  urdf: models/apple/apple_iiwa14.urdf\n  mjcf: models/apple/apple_iiwa14_vf2.xml\n"
      "  mjcf_actuation: models/apple/apple_iiwa14_vf2_actuation.xml\n  initial_joint_positions: [0, 0, 0, 0, 0, 0, 0]\n";
  const sim::Scenario plain = sim::load_scenario(ConfigNode::parse(text, "plain.yaml"), APPLE_SOURCE_ROOT);
  EXPECT_THROW((void)sim::survey_route(plain), std::invalid_argument);
}

}  // namespace
}  // namespace apple::eval
