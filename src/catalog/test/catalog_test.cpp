// The catalogue file of the APPLE platform loads, holds the published facts (shared/FACTS.md), and a
// broken catalogue is rejected naming the file, line and key.

#include "apple/catalog/catalog.hpp"

#include <gtest/gtest.h>

#include <string>

namespace apple::catalog {
namespace {

const std::string kFile = std::string(APPLE_SOURCE_ROOT) + "/models/apple/catalog.yaml";

std::string error_of(const std::string& text) {
  try {
    (void)catalog_from(ConfigNode::parse(text, "broken.yaml"));
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "no error";
}

TEST(Catalog, HoldsThePublishedFacts) {
  const Catalog c = load_catalog(kFile);
  const PalletGeometry& eur = c.pallet("eur");
  EXPECT_DOUBLE_EQ(eur.length_m, 1.2);
  EXPECT_DOUBLE_EQ(eur.width_m, 0.8);
  EXPECT_DOUBLE_EQ(eur.height_m, 0.144);
  EXPECT_DOUBLE_EQ(c.pallet("eur_half").height_m, 0.13);
  EXPECT_DOUBLE_EQ(c.goods_type("bottle").radius_m, 0.033);
  EXPECT_DOUBLE_EQ(c.goods_type("can").height_m, 0.168);
  EXPECT_DOUBLE_EQ(c.truck.wheelbase_m, 1.19);
  EXPECT_DOUBLE_EQ(c.truck.footprint.x_min_m, -0.2);
  EXPECT_DOUBLE_EQ(c.truck.footprint_loaded.half_width_m, 0.5);
  EXPECT_DOUBLE_EQ(c.gripper.fingers.pivot_x_m, 0.121);
  EXPECT_EQ(c.capsule_group("guarded").links.back(), "palm");
  // The half pallet's deck on the forks: the fork top plus its deck board (and the play).
  EXPECT_NEAR(c.deck_top_on_forks(c.pallet("eur_half")), 0.1425, 1e-12);
}

TEST(Catalog, UnknownNamesListTheKnownOnes) {
  const Catalog c = load_catalog(kFile);
  try {
    (void)c.goods_type("crate");
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("crate"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("bottle, can"), std::string::npos) << e.what();
  }
}

TEST(Catalog, EveryFactIsRequired) {
  // The goods entry without its mass: a catalogue has no defaults.
  const std::string text = "pallets:\n  eur: {length: 1.2, width: 0.8, height: 0.144, board: 0.022, block_x: [0.1, 0.1, 0.1],\n"
                           "        block_y: [0.1, 0.1, 0.1], bottom_boards_along_x: true, mass: 25}\n"
                           "goods:\n  bottle: {radius: 0.033, height: 0.25}\n";
  const std::string error = error_of(text);
  EXPECT_NE(error.find("broken.yaml:5"), std::string::npos) << error;
  EXPECT_NE(error.find("mass"), std::string::npos) << error;
}

TEST(Catalog, BadValuesNameTheKey) {
  const std::string text = "pallets:\n  eur: {length: -1.2, width: 0.8, height: 0.144, board: 0.022, block_x: [0.1, 0.1, 0.1],\n"
                           "        block_y: [0.1, 0.1, 0.1], bottom_boards_along_x: true, mass: 25}\n";
  const std::string error = error_of(text);
  EXPECT_NE(error.find("broken.yaml:2"), std::string::npos) << error;
  EXPECT_NE(error.find("pallets.eur.length"), std::string::npos) << error;
}

TEST(Catalog, UnknownKeysAreRejected) {
  const std::string error = error_of("pallets: {}\nforklift: {}\n");
  EXPECT_NE(error.find("forklift"), std::string::npos) << error;
}

}  // namespace
}  // namespace apple::catalog
