// Scenario loading: the default scenario's contents, and bad scenarios fail with file, line and key.

#include "apple/sim/scenario.hpp"

#include <gtest/gtest.h>

#include <string>

#include "test_scenarios.hpp"

namespace apple::sim {
namespace {

std::string error_of(const std::string& text) {
  try {
    (void)load_scenario(ConfigNode::parse(text, "bad.yaml"), testing::kRoot);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "no error";
}

const std::string kHead = "name: bad\nseed: 3\n";

TEST(Scenario, DenseStorageHasTheTruckAndTwentyFourBottlesOnTheStoragePallet) {
  const Scenario s = testing::dense_storage_scenario();
  EXPECT_EQ(s.name, "dense_storage");
  EXPECT_TRUE(s.half_pallet_on_forks);
  ASSERT_EQ(s.pallets.size(), 1U);
  EXPECT_EQ(s.pallets[0].geometry.name, "eur");
  ASSERT_EQ(s.goods.size(), 24U);
  for (const GoodsSpec& g : s.goods) {
    EXPECT_EQ(g.shape.name, "bottle");
    EXPECT_DOUBLE_EQ(g.p_world_bottom.z(), 0.144);  // standing on the EUR pallet's deck
  }
}

TEST(Scenario, UnknownGoodsModelNamesKeyAndLine) {
  const std::string e = error_of(kHead + testing::robot_block() + "objects:\n  - {type: keg, position: [1, 1, 0]}\n");
  EXPECT_NE(e.find("bad.yaml:9"), std::string::npos) << e;
  EXPECT_NE(e.find("objects[0].type"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown goods type 'keg' (the catalogue has: bottle, can)"), std::string::npos) << e;
}

TEST(Scenario, UnknownPalletModelNamesKeyAndLine) {
  const std::string e = error_of(kHead + testing::robot_block() + "pallets:\n  - name: p\n    type: crate\n    pose: [2, 2, 0]\n");
  EXPECT_NE(e.find("bad.yaml:10"), std::string::npos) << e;
  EXPECT_NE(e.find("pallets[0].type"), std::string::npos) << e;
}

TEST(Scenario, MissingFileNamesKeyAndLine) {
  std::string robot = testing::robot_block();
  robot.replace(robot.find("apple_iiwa14_vf2.xml"), 20, "nowhere.xml");
  const std::string e = error_of(kHead + robot);
  EXPECT_NE(e.find("bad.yaml:5"), std::string::npos) << e;
  EXPECT_NE(e.find("robot.mjcf"), std::string::npos) << e;
  EXPECT_NE(e.find("does not exist"), std::string::npos) << e;
}

TEST(Scenario, InvalidYamlNamesLine) {
  const std::string e = error_of(kHead + "robot: [unclosed\n");
  EXPECT_NE(e.find("bad.yaml:"), std::string::npos) << e;
  EXPECT_NE(e.find("invalid YAML"), std::string::npos) << e;
}

TEST(Scenario, UnknownKeyIsRejected) {
  const std::string e = error_of(kHead + testing::robot_block() + "trucks: {}\n");
  EXPECT_NE(e.find("trucks"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown key"), std::string::npos) << e;
}

TEST(Scenario, ObjectInsideAnotherNamesBothKeys) {
  const std::string e = error_of(kHead + testing::robot_block() +
                                 "objects:\n  - {type: can, position: [2, 2, 0]}\n  - {type: bottle, position: [2.03, 2, 0]}\n");
  EXPECT_NE(e.find("bad.yaml:10"), std::string::npos) << e;
  EXPECT_NE(e.find("objects[1]"), std::string::npos) << e;
  EXPECT_NE(e.find("objects[0]"), std::string::npos) << e;
  EXPECT_NE(e.find("is inside"), std::string::npos) << e;
}

TEST(Scenario, ObjectInsideAPalletIsRejected) {
  const std::string e = error_of(kHead + testing::robot_block() +
                                 "pallets:\n  - {name: p, type: eur, pose: [2, 2, 0]}\nobjects:\n  - {type: can, position: [2.1, 2, 0.05]}\n");
  EXPECT_NE(e.find("objects[0]"), std::string::npos) << e;
  EXPECT_NE(e.find("inside pallet 'p'"), std::string::npos) << e;
}

TEST(Scenario, HalfPalletStandsOnTheFloorOnlyWhenNotOnTheForks) {
  const std::string on_floor = "half_pallet: {pose: [-2, 0.5, 0.1]}\n";
  const std::string on_forks = error_of(kHead + testing::robot_block() + "truck: {pose: [0, 0, 0], half_pallet: true}\n" + on_floor);
  EXPECT_NE(on_forks.find("half_pallet"), std::string::npos) << on_forks;
  EXPECT_NE(on_forks.find("on the forks"), std::string::npos) << on_forks;
  const std::string overlapping = error_of(kHead + testing::robot_block() + "truck: {pose: [0, 0, 0], half_pallet: false}\n" + on_floor +
                                           "pallets:\n  - {name: p, type: eur, pose: [-2.5, 0.5, 0]}\n");
  EXPECT_NE(overlapping.find("overlaps pallet 'p'"), std::string::npos) << overlapping;
  const Scenario scenario = testing::small_scenario(on_floor);
  ASSERT_TRUE(scenario.half_pallet_on_floor.has_value());
  EXPECT_DOUBLE_EQ(scenario.half_pallet_on_floor->x_m, -2.0);
  EXPECT_DOUBLE_EQ(scenario.half_pallet_on_floor->theta_rad, 0.1);
}

TEST(Scenario, GoodsPitchBelowTheDiameterIsRejected) {
  const std::string e = error_of(kHead + testing::robot_block() +
                                 "pallets:\n  - name: p\n    type: eur\n    pose: [2, 2, 0]\n    goods: {type: bottle, rows: 2, columns: 2, pitch: 0.05}\n");
  EXPECT_NE(e.find("pallets[0].goods.pitch"), std::string::npos) << e;
  EXPECT_NE(e.find("bad.yaml:12"), std::string::npos) << e;
}

TEST(Scenario, GoodsPitchPerDirectionSpacesColumnsAndRows) {
  const Scenario s = load_scenario(ConfigNode::parse(kHead + testing::robot_block() +
                                                         "pallets:\n  - name: p\n    type: eur\n    pose: [2, 2, 0]\n"
                                                         "    goods: {type: bottle, rows: 2, columns: 3, pitch: [0.24, 0.15]}\n",
                                                     "grid.yaml"),
                                   testing::kRoot);
  ASSERT_EQ(s.goods.size(), 6U);
  EXPECT_NEAR(s.goods[1].p_world_bottom.x() - s.goods[0].p_world_bottom.x(), 0.24, 1e-12);  // along a row
  EXPECT_NEAR(s.goods[3].p_world_bottom.y() - s.goods[0].p_world_bottom.y(), 0.15, 1e-12);  // next row
  EXPECT_NEAR(s.goods[0].p_world_bottom.x(), 2.0 - 0.24, 1e-12);                            // centred on the deck
}

TEST(Scenario, ObjectRadiusOverridesTheTypeAndIsRangeChecked) {
  const Scenario s = load_scenario(
      ConfigNode::parse(kHead + testing::robot_block() + "objects:\n  - {type: bottle, position: [1, 1, 0], radius: 0.04}\n", "r.yaml"),
      testing::kRoot);
  ASSERT_EQ(s.goods.size(), 1U);
  EXPECT_DOUBLE_EQ(s.goods[0].shape.radius_m, 0.04);
  EXPECT_DOUBLE_EQ(s.goods[0].shape.height_m, s.catalog.goods_type("bottle").height_m);
  const std::string e = error_of(kHead + testing::robot_block() + "objects:\n  - {type: can, position: [1, 1, 0], radius: 0.5}\n");
  EXPECT_NE(e.find("objects[0].radius"), std::string::npos) << e;
  EXPECT_NE(e.find("expected 0.01 to 0.1 m, got 0.5"), std::string::npos) << e;
}

TEST(Scenario, WrongNumberOfJointsNamesTheKey) {
  const std::string e = error_of(kHead + testing::robot_block("[0, 0, 0]"));
  EXPECT_NE(e.find("robot.initial_joint_positions"), std::string::npos) << e;
  EXPECT_NE(e.find("expected 7 numbers, got 3"), std::string::npos) << e;
}

}  // namespace
}  // namespace apple::sim
