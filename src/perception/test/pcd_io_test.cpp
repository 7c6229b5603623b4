#include "apple/perception/pcd_io.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <random>
#include <string>

#include "lzf_internal.hpp"

namespace apple::perception {
namespace {

std::vector<std::uint8_t> bytes_of(std::string_view s) { return {s.begin(), s.end()}; }

// Equal as stored: NaN equals NaN, everything else bit for bit.
bool same(float a, float b) { return std::bit_cast<std::uint32_t>(a) == std::bit_cast<std::uint32_t>(b) || (std::isnan(a) && std::isnan(b)); }

void expect_same_cloud(const PointCloud& a, const PointCloud& b) {
  ASSERT_EQ(a.width, b.width);
  ASSERT_EQ(a.height, b.height);
  EXPECT_EQ(a.organized, b.organized);
  ASSERT_EQ(a.size(), b.size());
  ASSERT_EQ(a.rgb, b.rgb);
  ASSERT_EQ(a.has_intensity(), b.has_intensity());
  ASSERT_EQ(a.has_normals(), b.has_normals());
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_TRUE(same(a.x[i], b.x[i]) && same(a.y[i], b.y[i]) && same(a.z[i], b.z[i])) << "point " << i;
    if (a.has_intensity()) {
      ASSERT_TRUE(same(a.intensity[i], b.intensity[i])) << "point " << i;
    }
    if (a.has_normals()) {  // NOLINT
      ASSERT_TRUE(same(a.normal_x[i], b.normal_x[i]) && same(a.normal_y[i], b.normal_y[i]) &&
                  same(a.normal_z[i], b.normal_z[i])) << "point " << i;
    }
  }
}

PointCloud random_cloud(std::uint64_t seed, std::uint32_t width, std::uint32_t height, bool extras) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> u(-3.0f, 3.0f);
  PointCloud c = PointCloud::make_organized(width, height);
  c.organized = height > 1;
  if (extras) {
    c.rgb.resize(c.size());
    c.intensity.resize(c.size());
    c.normal_x.resize(c.size());
    c.normal_y.resize(c.size());
    c.normal_z.resize(c.size());
  }
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (rng() % 7 == 0) continue;  // stays NaN
    // Runs of equal values make the LZF coder use back references.
    const float v = rng() % 3 == 0 ? 1.0f : u(rng);
    c.set_point(i, {v, u(rng), u(rng)});
    if (extras) {
      c.rgb[i] = static_cast<std::uint32_t>(rng() & 0xffffff);
      c.intensity[i] = u(rng);
      c.normal_x[i] = u(rng);
      c.normal_y[i] = u(rng);
      c.normal_z[i] = u(rng);
    }
  }
  return c;
}

TEST(Lzf, DecodesHandDerivedStreams) {
  // "aaaaaaaaaa": literal run of one byte (control 0x00, 'a'), then a back reference of 9 bytes
  // (len field 7 -> extension byte 9 - 2 - 7 = 0) at distance 1 (offset field 0): E0 00 00.
  const std::vector<std::uint8_t> a10{0x00, 0x61, 0xE0, 0x00, 0x00};
  // "abcabcabc": literal run of three (control 0x02), reference of 6 bytes (len field 4, 0x80) at
  // distance 3 (offset 2).
  const std::vector<std::uint8_t> abc3{0x02, 0x61, 0x62, 0x63, 0x80, 0x02};
  EXPECT_EQ(lzf::decompress(a10, 10), bytes_of("aaaaaaaaaa"));
  EXPECT_EQ(lzf::decompress(abc3, 9), bytes_of("abcabcabc"));
  // Our coder finds exactly these encodings.
  EXPECT_EQ(lzf::compress(bytes_of("aaaaaaaaaa")), a10);
  EXPECT_EQ(lzf::compress(bytes_of("abcabcabc")), abc3);
}

TEST(Lzf, RejectsCorruptStreams) {
  EXPECT_FALSE(lzf::decompress(std::vector<std::uint8_t>{0x20, 0x05}, 3));       // before the start
  EXPECT_FALSE(lzf::decompress(std::vector<std::uint8_t>{0x05, 0x61}, 6));       // literal past the end
  EXPECT_FALSE(lzf::decompress(std::vector<std::uint8_t>{0x00, 0x61}, 2));       // too short
  EXPECT_FALSE(lzf::decompress(std::vector<std::uint8_t>{0x00, 0x61, 0xE0}, 20)); // truncated reference
}

TEST(Lzf, RoundTripsRandomData) {
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    SCOPED_TRACE(::testing::Message() << "seed " << seed);
    std::mt19937_64 rng(seed);
    std::vector<std::uint8_t> data(rng() % 40000);
    const int alphabet = 1 + static_cast<int>(rng() % 255);
    for (auto& b : data) b = static_cast<std::uint8_t>(static_cast<int>(rng() % 1000) < 700 ? 'x' : static_cast<int>(rng() % static_cast<std::uint64_t>(alphabet)));
    const auto packed = lzf::compress(data);
    EXPECT_LE(packed.size(), data.size() + data.size() / 32 + 1);
    EXPECT_EQ(lzf::decompress(packed, data.size()), data);
  }
}

TEST(Pcd, ReadsHandWrittenAsciiFixture) {
  const auto cloud = read_pcd(std::filesystem::path(APPLE_PERCEPTION_FIXTURES) / "small_ascii.pcd");
  ASSERT_EQ(cloud.width, 3u);
  ASSERT_EQ(cloud.height, 2u);
  EXPECT_TRUE(cloud.organized);
  EXPECT_FLOAT_EQ(cloud.x[1], 0.1f);
  EXPECT_FLOAT_EQ(cloud.z[2], 1.5f);
  EXPECT_TRUE(std::isnan(cloud.x[3]));
  EXPECT_FLOAT_EQ(cloud.z[5], 0.25f);
  EXPECT_EQ(cloud.rgb[0], 0xff0000u);
  EXPECT_EQ(cloud.rgb[4], 0xffffffu);
  EXPECT_FLOAT_EQ(cloud.intensity[5], 3.0f);
  EXPECT_FALSE(cloud.has_normals());
  EXPECT_EQ(count_finite(cloud), 5u);
}

TEST(Pcd, RoundTripsInAllEncodings) {
  for (const auto encoding : {PcdEncoding::kAscii, PcdEncoding::kBinary, PcdEncoding::kBinaryCompressed}) {
    for (std::uint64_t seed = 1; seed <= 4; ++seed) {
      SCOPED_TRACE(::testing::Message() << "encoding " << static_cast<int>(encoding) << " seed " << seed);
      const bool extras = seed % 2 == 0;
      const PointCloud cloud = random_cloud(seed, 37, seed == 3 ? 1 : 23, extras);
      const PointCloud back = parse_pcd(encode_pcd(cloud, encoding), "memory.pcd");
      expect_same_cloud(cloud, back);
    }
  }
}

TEST(Pcd, WritesAndReadsFiles) {
  const auto path = std::filesystem::temp_directory_path() / "apple_perception_pcd_test.pcd";
  const PointCloud cloud = random_cloud(9, 64, 48, true);
  write_pcd(path, cloud, PcdEncoding::kBinaryCompressed);
  expect_same_cloud(cloud, read_pcd(path));
  std::filesystem::remove(path);
  EXPECT_THROW((void)read_pcd(path), PcdError);
}

// The error message of parsing `text`, which must throw PcdError.
std::string error_of(const std::string& text) {
  try {
    (void)parse_pcd(text, "bad.pcd");
  } catch (const PcdError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no PcdError";
  return {};
}

std::string header(const std::string& fields, const std::string& size, const std::string& type,
                   const std::string& count, int width, int height, int points, const std::string& data) {
  return "VERSION 0.7\nFIELDS " + fields + "\nSIZE " + size + "\nTYPE " + type + "\nCOUNT " + count +
         "\nWIDTH " + std::to_string(width) + "\nHEIGHT " + std::to_string(height) +
         "\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + std::to_string(points) + "\nDATA " + data + "\n";
}

TEST(Pcd, MalformedFilesNameTheFieldAndTheFile) {
  const std::string xyz = "x y z";
  auto contains = [](const std::string& message, const std::string& part) {
    return message.find(part) != std::string::npos && message.find("bad.pcd") != std::string::npos;
  };
  EXPECT_PRED2(contains, error_of(header(xyz, "4 4", "F F F", "1 1 1", 1, 1, 1, "ascii") + "1 2 3\n"), "'SIZE'");
  EXPECT_PRED2(contains, error_of(header(xyz, "4 4 4", "F F D", "1 1 1", 1, 1, 1, "ascii") + "1 2 3\n"), "'TYPE'");
  EXPECT_PRED2(contains, error_of(header(xyz, "4 4 3", "F F F", "1 1 1", 1, 1, 1, "ascii") + "1 2 3\n"), "'SIZE'");
  EXPECT_PRED2(contains, error_of(header(xyz, "4 4 4", "F F F", "1 1 1", 2, 2, 3, "ascii")), "'POINTS'");
  EXPECT_PRED2(contains, error_of(header(xyz, "4 4 4", "F F F", "1 1 1", 2, 1, 2, "ascii") + "1 2 3\n"), "'POINTS'");
  EXPECT_PRED2(contains, error_of(header(xyz, "4 4 4", "F F F", "1 1 1", 1, 1, 1, "ascii") + "1 2\n"), "values");
  EXPECT_PRED2(contains, error_of(header(xyz, "4 4 4", "F F F", "1 1 1", 1, 1, 1, "ascii") + "1 2 zz\n"), "'z'");
  EXPECT_PRED2(contains, error_of(header(xyz, "4 4 4", "F F F", "1 1 1", 1, 1, 1, "lzma")), "'DATA'");
  EXPECT_PRED2(contains, error_of(header("x y", "4 4", "F F", "1 1", 1, 1, 1, "ascii") + "1 2\n"), "'FIELDS'");
  EXPECT_PRED2(contains, error_of("VERSION 0.7\nFIELDS x y z\n"), "DATA");
  // Truncated binary data and compressed sizes that disagree with the header.
  EXPECT_PRED2(contains, error_of(header(xyz, "4 4 4", "F F F", "1 1 1", 4, 1, 4, "binary") + std::string(40, '\0')), "truncated");
  std::string sizes(8, '\0');
  const std::uint32_t compressed = 4, raw = 99;
  std::memcpy(sizes.data(), &compressed, 4);
  std::memcpy(sizes.data() + 4, &raw, 4);
  EXPECT_PRED2(contains, error_of(header(xyz, "4 4 4", "F F F", "1 1 1", 4, 1, 4, "binary_compressed") + sizes), "'POINTS'");
  const std::uint32_t right_raw = 48;
  std::memcpy(sizes.data() + 4, &right_raw, 4);
  EXPECT_PRED2(contains, error_of(header(xyz, "4 4 4", "F F F", "1 1 1", 4, 1, 4, "binary_compressed") + sizes + "ab"), "truncated");
  EXPECT_PRED2(contains, error_of(header(xyz, "4 4 4", "F F F", "1 1 1", 4, 1, 4, "binary_compressed") + sizes + std::string("\x20\x05\x00\x00", 4)), "LZF");
}

TEST(Pcd, SkipsUnknownFieldsAndReadsDoubles) {
  // A double x, an unsigned 16-bit label and a 3-count descriptor among the fields.
  std::string text = header("x y z label desc", "8 4 4 2 4", "F F F U F", "1 1 1 1 3", 1, 1, 1, "binary");
  const double x = 1.25;
  const float y = -2.0f, z = 3.5f, d[3] = {1, 2, 3};
  const std::uint16_t label = 7;
  text.append(reinterpret_cast<const char*>(&x), 8);
  text.append(reinterpret_cast<const char*>(&y), 4);
  text.append(reinterpret_cast<const char*>(&z), 4);
  text.append(reinterpret_cast<const char*>(&label), 2);
  text.append(reinterpret_cast<const char*>(d), 12);
  const PointCloud cloud = parse_pcd(text, "mixed.pcd");
  ASSERT_EQ(cloud.size(), 1u);
  EXPECT_FLOAT_EQ(cloud.x[0], 1.25f);
  EXPECT_FLOAT_EQ(cloud.y[0], -2.0f);
  EXPECT_FLOAT_EQ(cloud.z[0], 3.5f);
}

}  // namespace
}  // namespace apple::perception
