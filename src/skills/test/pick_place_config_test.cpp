// PickPlaceConfig through its field lists: every field written is read back to exactly the same
// value (the effective configuration apple run writes repeats the run), a partial file keeps the
// other defaults, and bad files are rejected naming the file, line and key.

#include "apple/skills/pick_place_config.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

namespace apple::skills {
namespace {

std::string error_of(const std::string& text) {
  try {
    PickPlaceConfig config;
    read_config(ConfigNode::parse(text, "skill.yaml"), config);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "no error";
}

TEST(PickPlaceConfig, WriteThenReadGivesTheSameValues) {
  PickPlaceConfig changed;
  changed.picks = 3;
  changed.motion.q_work[2] = -2.4000000000000004;  // not a short decimal
  changed.motion.control_period_s = 0.001;
  changed.safety.storage_pallet = "eur_half";
  changed.target.sector_half_angle_rad = 0.1 / 3.0;
  changed.pattern.grid_center_offset = {-0.01, 1e-17};
  changed.detector.cluster.tolerance = 0.017;
  changed.interval.sector = grasp::Sector{.direction = Eigen::Vector3d(0.6, 0.8, 0.0), .half_angle = 0.3};
  changed.aim.inside = 0.0125;
  changed.gripper.holding_current_mA = 1111.5;
  const std::string text = write_config(changed, "a test");
  PickPlaceConfig read;
  read_config(ConfigNode::parse(text, "written.yaml"), read);
  EXPECT_EQ(write_config(read, "a test"), text);
  EXPECT_EQ(read.motion.q_work, changed.motion.q_work);
  EXPECT_EQ(read.target.sector_half_angle_rad, changed.target.sector_half_angle_rad);
  ASSERT_TRUE(read.interval.sector.has_value());
  EXPECT_EQ(read.interval.sector->direction, changed.interval.sector->direction);
  EXPECT_EQ(read.safety.storage_pallet, "eur_half");
  // And the text differs from the defaults' where the values do.
  EXPECT_NE(write_config(PickPlaceConfig{}, "a test"), text);
}

TEST(PickPlaceConfig, APartialFileKeepsTheOtherDefaults) {
  PickPlaceConfig config;
  read_config(ConfigNode::parse("picks: 2\nmotion:\n  move_gain: 4.0\n", "partial.yaml"), config);
  EXPECT_EQ(config.picks, 2);
  EXPECT_EQ(config.motion.move_gain, 4.0);
  const PickPlaceConfig defaults;
  EXPECT_EQ(config.motion.place_gain, defaults.motion.place_gain);
  EXPECT_EQ(config.motion.q_sensing, defaults.motion.q_sensing);
  EXPECT_EQ(config.interval.clearance, defaults.interval.clearance);
}

TEST(PickPlaceConfig, AnUnknownKeyNamesFileLineAndKey) {
  const std::string e = error_of("picks: 2\nmotion:\n  move_gian: 4.0\n");
  EXPECT_NE(e.find("skill.yaml:3"), std::string::npos) << e;
  EXPECT_NE(e.find("motion.move_gian"), std::string::npos) << e;
  EXPECT_NE(e.find("move_gain"), std::string::npos) << e;  // the known keys are listed
}

TEST(PickPlaceConfig, BadValuesNameTheKeyAndTheRule) {
  const std::string negative = error_of("motion:\n  move_gain: -1\n");
  EXPECT_NE(negative.find("motion.move_gain"), std::string::npos) << negative;
  EXPECT_NE(negative.find("> 0"), std::string::npos) << negative;
  const std::string postures = error_of("motion:\n  q_work: [0, 0, 0]\n");
  EXPECT_NE(postures.find("q_sensing and q_work"), std::string::npos) << postures;
  const std::string reach = error_of("target:\n  min_wrist_reach_m: 0.9\n");
  EXPECT_NE(reach.find("min_wrist_reach_m < max_wrist_reach_m"), std::string::npos) << reach;
}

TEST(PickPlaceConfig, TheDocumentationListsEveryKey) {
  const std::string doc = document_config<PickPlaceConfig>();
  for (const char* key : {"picks", "motion.q_sensing", "safety.storage_pallet", "pattern.pallet", "detector.cluster.tolerance",
                          "interval.sector", "gripper.holding_current_mA"}) {
    EXPECT_NE(doc.find(std::string("| `") + key + "` |"), std::string::npos) << key;
  }
}

TEST(PickPlaceConfig, TheReferencePageIsCurrent) {
  std::ifstream in(std::string(APPLE_SOURCE_ROOT) + "/docs/pick_place_config.md");
  std::stringstream page;
  page << in.rdbuf();
  EXPECT_NE(page.str().find(document_config<PickPlaceConfig>()), std::string::npos)
      << "docs/pick_place_config.md is stale: regenerate its table with `apple config --doc`";
}

}  // namespace
}  // namespace apple::skills
