#include "apple/nav/lattice_io.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <string>

namespace apple::nav {
namespace {

const PrimitiveSet& small_set() {
  static const PrimitiveSet set = generate_primitives({.headings = 8, .max_heading_change = 2, .straight_steps = {1, 3}}, {}, {}, {unloaded_footprint(), loaded_footprint()});
  return set;
}

/// The message decode_primitive_set throws for `text`, or "accepted".
std::string error_of(const std::string& text) {
  try {
    (void)decode_primitive_set(text, "set.json");
  } catch (const LatticeFileError& e) {
    return e.what();
  }
  return "accepted";
}

std::string edited(void (*edit)(nlohmann::json&)) {
  nlohmann::json j = nlohmann::json::parse(encode_primitive_set(small_set()));
  edit(j);
  return j.dump();
}

TEST(LatticeFile, RoundTripsEveryField) {
  const PrimitiveSet& set = small_set();
  const std::string text = encode_primitive_set(set);
  const PrimitiveSet back = decode_primitive_set(text, "set.json");
  EXPECT_EQ(encode_primitive_set(back), text);
  ASSERT_EQ(back.primitives.size(), set.primitives.size());
  EXPECT_EQ(back.heading_begin, set.heading_begin);
  for (std::size_t i = 0; i < set.primitives.size(); ++i) {
    const MotionPrimitive& a = set.primitives[i];
    const MotionPrimitive& b = back.primitives[i];
    EXPECT_EQ(a.samples.size(), b.samples.size());
    EXPECT_DOUBLE_EQ(a.samples.back().theta_rad, b.samples.back().theta_rad);
    ASSERT_EQ(a.swept.size(), b.swept.size());
    EXPECT_EQ(a.swept[1].size(), b.swept[1].size());
  }
  EXPECT_EQ(back.footprints[1].name, "loaded");
  EXPECT_DOUBLE_EQ(back.footprints[1].parts[1].y_max_m, 0.5);
}

TEST(LatticeFile, WritesAndReadsAFileAtomically) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "apple_lattice_io_test";
  std::filesystem::create_directories(dir);
  write_primitive_set(dir / "set.json", small_set());
  EXPECT_EQ(read_primitive_set(dir / "set.json").primitives.size(), small_set().primitives.size());
  EXPECT_THROW(write_primitive_set(dir / "missing" / "set.json", small_set()), LatticeFileError);
  EXPECT_FALSE(std::filesystem::exists(dir / "missing"));
  EXPECT_THROW((void)read_primitive_set(dir), LatticeFileError);
  EXPECT_THROW((void)read_primitive_set(dir / "none.json"), LatticeFileError);
  std::filesystem::remove_all(dir);
}

TEST(LatticeFile, MalformedFilesNameTheFieldAndWhatIsWrong) {
  EXPECT_NE(error_of("{\"format\": ").find("set.json: not JSON"), std::string::npos) << error_of("{\"format\": ");
  EXPECT_NE(error_of("[]").find("expected an object"), std::string::npos);
  EXPECT_NE(error_of(edited([](nlohmann::json& j) { j["format"] = "other"; })).find("format"), std::string::npos);
  EXPECT_NE(error_of(edited([](nlohmann::json& j) { j["version"] = 2; })).find("version"), std::string::npos);
  EXPECT_NE(error_of(edited([](nlohmann::json& j) { j["config"].erase("headings"); })).find("missing \"headings\""), std::string::npos);
  EXPECT_NE(error_of(edited([](nlohmann::json& j) { j["config"]["headings"] = 12; })).find("config.headings"), std::string::npos);
  EXPECT_NE(error_of(edited([](nlohmann::json& j) { j["geometry"]["wheelbase_m"] = "long"; })).find("geometry.wheelbase_m"),
            std::string::npos);
  const std::string off_lattice = error_of(edited([](nlohmann::json& j) { j["primitives"][3]["samples"].back()[1] = 9.0; }));
  EXPECT_NE(off_lattice.find("primitives[3].samples["), std::string::npos) << off_lattice;
  EXPECT_NE(off_lattice.find("not on its end state"), std::string::npos) << off_lattice;
  EXPECT_NE(error_of(edited([](nlohmann::json& j) { j["primitives"][0]["start_heading"] = 9; })).find("primitives[0].start_heading"),
            std::string::npos);
  EXPECT_NE(error_of(edited([](nlohmann::json& j) { j["primitives"][5]["samples"][2][3] = nullptr; })).find("primitives[5].samples[2]"),
            std::string::npos);
  EXPECT_NE(error_of(edited([](nlohmann::json& j) { j["primitives"][1]["swept"][0][0] = {3, 5, 5}; })).find("dx_begin < dx_end"),
            std::string::npos);
  EXPECT_NE(error_of(edited([](nlohmann::json& j) { j["primitives"][1]["swept"].erase(1); })).find("footprints' cells"), std::string::npos);
  EXPECT_NE(error_of(edited([](nlohmann::json& j) { std::swap(j["primitives"][0], j["primitives"].back()); })).find("grouped by start heading"),
            std::string::npos);
  EXPECT_NE(error_of(edited([](nlohmann::json& j) { j["footprints"][0]["rectangles"][0][1] = -5.0; })).find("footprints[0]"),
            std::string::npos);
}

}  // namespace
}  // namespace apple::nav
