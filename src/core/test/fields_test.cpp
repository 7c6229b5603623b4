#include "apple/core/fields.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <functional>
#include <map>
#include <random>
#include <sstream>

namespace apple {
namespace {

enum class Mode : std::uint8_t { kFast, kSafe, kGentle };
const Names<Mode> kModeNames{{Mode::kFast, "fast"}, {Mode::kSafe, "safe"}, {Mode::kGentle, "gentle"}};

using JointVector12 = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 12, 1>;
using Tail4 = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 4, 1>;

struct Band {
  double low_fraction = 0.2;
  double high_fraction = 0.8;
};

template <typename V>
void visit_fields(V& v, Band& b) {
  v.field("low_fraction", b.low_fraction, "of the height", Range{0.0, 1.0});
  v.field("high_fraction", b.high_fraction, "of the height", Range{0.0, 1.0});
  v.check(b.low_fraction < b.high_fraction, "low_fraction < high_fraction");
}

struct Motion {
  JointVector12 q_work = (JointVector12(7) << -0.375, 1.12, -2.42, -1.17, -1.49, 1.83, -1.36).finished();
  Tail4 tail = Tail4::Zero(2);
  Eigen::Vector3d p_goal{0.75, 0.0, 0.1425};
  Eigen::Vector2d offset{0.08, 0.1};
  Eigen::Matrix<double, 4, 1> weights4{1.0, 2.0, 3.0, 4.0};
  Mode mode = Mode::kFast;
};

template <typename V>
void visit_fields(V& v, Motion& m) {
  v.field("q_work", m.q_work, "rad, posture", Size{7});
  v.field("tail", m.tail, "m, up to four", NonNegative{});
  v.field("p_goal", m.p_goal, "m, in base");
  v.field("offset", m.offset, "m");
  v.field("weights4", m.weights4, "1", Positive{});
  v.field("mode", m.mode, "how to approach", kModeNames);
}

struct Sample {
  double gain = 2.5;
  double tiny = 1e-17;
  double angle = -3.141592653589793;
  double tenth = 0.1;
  int rows = 2;
  std::uint64_t seed = 7;
  bool enabled = true;
  std::string name = "demo";
  std::vector<double> weights{0.5, 1.5};
  Motion motion;
  std::optional<Band> band = Band{};
  std::optional<Band> extra;
  std::optional<double> limit;
};

template <typename V>
void visit_fields(V& v, Sample& s) {
  v.field("gain", s.gain, "1/s", Positive{});
  v.field("tiny", s.tiny, "m");
  v.field("angle", s.angle, "rad", Range{-4.0, 4.0});
  v.field("tenth", s.tenth, "1", NoCheck{});
  v.field("rows", s.rows, "along y", AtLeast{1});
  v.field("seed", s.seed, "random seed");
  v.field("enabled", s.enabled, "whether | it runs");
  v.field("name", s.name, "shown in logs", Check{[](const std::string& n) { return !n.empty(); }, "a non-empty name"});
  v.field("weights", s.weights, "per row", NonNegative{});
  v.field("motion", s.motion, "motion phases");
  v.field("band", s.band, "optional band");
  v.field("extra", s.extra, "second optional band");
  v.field("limit", s.limit, "m, optional", Positive{});
}

struct Empty {};

template <typename V>
void visit_fields(V& /*v*/, Empty& /*e*/) {}

struct Holder {
  std::optional<Empty> empty = Empty{};
};

template <typename V>
void visit_fields(V& v, Holder& h) {
  v.field("empty", h.empty, "a switch without settings");
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "no ConfigError";
}

Sample read_text(const std::string& text, Sample sample = {}) {
  read_config(ConfigNode::parse(text, "sample.yaml"), sample);
  return sample;
}

void expect_same_vector(const auto& a, const auto& b) {
  ASSERT_EQ(a.size(), b.size());
  for (int i = 0; i < static_cast<int>(a.size()); ++i) EXPECT_EQ(a.data()[i], b.data()[i]) << "element " << i;
}

void expect_same_band(const std::optional<Band>& a, const std::optional<Band>& b) {
  ASSERT_EQ(a.has_value(), b.has_value());
  if (!a) return;
  EXPECT_EQ(a->low_fraction, b->low_fraction);
  EXPECT_EQ(a->high_fraction, b->high_fraction);
}

void expect_same(const Sample& a, const Sample& b) {
  EXPECT_EQ(a.gain, b.gain);
  EXPECT_EQ(a.tiny, b.tiny);
  EXPECT_EQ(a.angle, b.angle);
  EXPECT_EQ(a.tenth, b.tenth);
  EXPECT_EQ(a.rows, b.rows);
  EXPECT_EQ(a.seed, b.seed);
  EXPECT_EQ(a.enabled, b.enabled);
  EXPECT_EQ(a.name, b.name);
  expect_same_vector(a.weights, b.weights);
  expect_same_vector(a.motion.q_work, b.motion.q_work);
  expect_same_vector(a.motion.tail, b.motion.tail);
  expect_same_vector(a.motion.p_goal, b.motion.p_goal);
  expect_same_vector(a.motion.offset, b.motion.offset);
  expect_same_vector(a.motion.weights4, b.motion.weights4);
  EXPECT_EQ(a.motion.mode, b.motion.mode);
  expect_same_band(a.band, b.band);
  expect_same_band(a.extra, b.extra);
  EXPECT_EQ(a.limit, b.limit);
}

// Every field differs from its default, so a reader that ignores a key fails the round trip.
Sample changed_sample() {
  Sample s;
  s.gain = 0.1;
  s.tiny = 1e-17 * 3.0;
  s.angle = 3.141592653589793;
  s.tenth = 0.30000000000000004;
  s.rows = 5;
  s.seed = 18446744073709551615ULL;
  s.enabled = false;
  s.name = "he said \"null: ~\" \\ [1, 2]\n\ttab";
  s.weights = {1e-300, 0.0, 123456789.125, 2.0 / 3.0};
  s.motion.q_work = (JointVector12(7) << 0.1, -0.2, 1e-17, -3.141592653589793, 1.0 / 3.0, 2.5e10, -0.0).finished();
  s.motion.tail = Tail4::Zero(0);
  s.motion.p_goal = {1.0 / 7.0, -2.0, 5e-324};
  s.motion.offset = {-0.1, 0.7};
  s.motion.weights4 = {0.25, 1e5, 3.3, 4.4};
  s.motion.mode = Mode::kGentle;
  s.band.reset();
  s.extra = Band{.low_fraction = 0.05, .high_fraction = 0.95};
  s.limit = 0.6;
  return s;
}

TEST(Fields, WriteThenReadRestoresEveryValue) {
  const Sample written = changed_sample();
  const std::string text = write_config(written, "effective configuration\n\nof a test run");
  EXPECT_EQ(text.rfind("# effective configuration\n#\n# of a test run\n", 0), 0u) << text;
  expect_same(read_text(text), written);
  // And the other way round: the defaults written read back onto the changed values.
  expect_same(read_text(write_config(Sample{}), written), Sample{});
}

TEST(Fields, RandomDoublesRoundTripBitExactly) {
  constexpr std::uint64_t kSeed = 20240611;
  std::mt19937_64 rng(kSeed);
  Sample sample;
  sample.weights.clear();
  while (sample.weights.size() < 2000) {
    const double x = std::bit_cast<double>(rng());
    if (std::isfinite(x)) sample.weights.push_back(std::abs(x));  // weights are NonNegative
  }
  const Sample read = read_text(write_config(sample));
  ASSERT_EQ(read.weights.size(), sample.weights.size()) << "seed " << kSeed;
  for (std::size_t i = 0; i < sample.weights.size(); ++i) {
    EXPECT_EQ(std::bit_cast<std::uint64_t>(read.weights[i]), std::bit_cast<std::uint64_t>(sample.weights[i]))
        << "seed " << kSeed << ", element " << i << " = " << sample.weights[i];
  }
}

TEST(Fields, EmptyStructInAnOptionalIsWrittenAsAMap) {
  const std::string text = write_config(Holder{});
  EXPECT_EQ(text, "empty: {}\n");  // "empty:" alone would read back as null
  Holder holder{.empty = std::nullopt};
  read_config(ConfigNode::parse(text, "holder.yaml"), holder);
  EXPECT_TRUE(holder.empty.has_value());
}

TEST(Fields, UnknownKeyNamesFileLineKeyAndKnownKeys) {
  const auto message = error_of([] { (void)read_text("gain: 1.0\nmotion:\n  mode: safe\n  q_wrk: [1, 2]\n"); });
  EXPECT_NE(message.find("sample.yaml:4"), std::string::npos) << message;
  EXPECT_NE(message.find("'motion.q_wrk'"), std::string::npos) << message;
  EXPECT_NE(message.find("unknown key"), std::string::npos) << message;
  EXPECT_NE(message.find("q_work, tail, p_goal, offset, weights4, mode"), std::string::npos) << message;
}

TEST(Fields, UnknownKeyWinsOverAFailedCheck) {
  // A misspelt key is the likelier cause of a failed cross-field check: report it first.
  const auto message = error_of([] { (void)read_text("band:\n  low_fraction: 0.9\n  high_fractoin: 0.95\n"); });
  EXPECT_NE(message.find("'band.high_fractoin'"), std::string::npos) << message;
}

TEST(Fields, ConstraintViolationNamesLineKeyValueAndConstraint) {
  struct Case {
    std::string text, line, key, value, constraint;
  };
  for (const auto& c : {Case{"tiny: 0\ngain: -1.5\n", "sample.yaml:2", "'gain'", "got -1.5", "> 0"},
                        Case{"angle: 4.5\n", "sample.yaml:1", "'angle'", "got 4.5", "in [-4, 4]"},
                        Case{"rows: 0\n", "sample.yaml:1", "'rows'", "got 0", ">= 1"},
                        Case{"weights: [1, 2, -0.25]\n", "sample.yaml:1", "'weights[2]'", "got -0.25", ">= 0"},
                        Case{"motion:\n  weights4: [1, 2, 0, 4]\n", "sample.yaml:2", "'motion.weights4[2]'", "got 0", "> 0"},
                        Case{"band:\n  low_fraction: 1.25\n", "sample.yaml:2", "'band.low_fraction'", "got 1.25", "in [0, 1]"},
                        Case{"limit: -2\n", "sample.yaml:1", "'limit'", "got -2", "> 0"},
                        Case{"name: ''\n", "sample.yaml:1", "'name'", "got \"\"", "a non-empty name"}}) {
    const auto message = error_of([&] { (void)read_text(c.text); });
    for (const auto& part : {c.line, c.key, c.value, c.constraint}) EXPECT_NE(message.find(part), std::string::npos) << message;
  }
}

TEST(Fields, FailedCrossFieldCheckNamesTheStruct) {
  const auto message = error_of([] { (void)read_text("gain: 1\nband:\n  low_fraction: 0.9\n  high_fraction: 0.1\n"); });
  EXPECT_NE(message.find("sample.yaml:3"), std::string::npos) << message;
  EXPECT_NE(message.find("'band'"), std::string::npos) << message;
  EXPECT_NE(message.find("low_fraction < high_fraction"), std::string::npos) << message;
}

TEST(Fields, WrongTypeIsRejected) {
  struct Case {
    std::string text, key, value;
  };
  for (const auto& c : {Case{"gain: fast\n", "'gain'", "fast"}, Case{"rows: 2.5\n", "'rows'", "2.5"},
                        Case{"seed: -1\n", "'seed'", "-1"}, Case{"enabled: maybe\n", "'enabled'", "maybe"},
                        Case{"weights: 3\n", "'weights'", "sequence"}, Case{"motion: 3\n", "'motion'", "map"},
                        Case{"band: [1]\n", "'band'", "map"}, Case{"motion:\n  offset: [1, x]\n", "'motion.offset[1]'", "x"},
                        Case{"tiny: .inf\n", "'tiny'", "not finite"}}) {
    const auto message = error_of([&] { (void)read_text(c.text); });
    EXPECT_NE(message.find("sample.yaml:"), std::string::npos) << message;
    EXPECT_NE(message.find(c.key), std::string::npos) << message;
    EXPECT_NE(message.find(c.value), std::string::npos) << message;
  }
}

TEST(Fields, WrongVectorSizeIsRejectedNamingTheCount) {
  struct Case {
    std::string text, key, counts;
  };
  for (const auto& c : {Case{"motion:\n  p_goal: [1, 2]\n", "'motion.p_goal'", "expected 3 numbers, got 2"},
                        Case{"motion:\n  weights4: [1, 2, 3, 4, 5]\n", "'motion.weights4'", "expected 4 numbers, got 5"},
                        Case{"motion:\n  q_work: [1, 2, 3, 4, 5, 6]\n", "'motion.q_work'", "expected 7 numbers, got 6"},
                        Case{"motion:\n  tail: [1, 2, 3, 4, 5]\n", "'motion.tail'", "expected at most 4 numbers, got 5"}}) {
    const auto message = error_of([&] { (void)read_text(c.text); });
    EXPECT_NE(message.find("sample.yaml:2"), std::string::npos) << message;
    EXPECT_NE(message.find(c.key), std::string::npos) << message;
    EXPECT_NE(message.find(c.counts), std::string::npos) << message;
  }
  // Within the maximum any size is fine.
  EXPECT_EQ(read_text("motion:\n  tail: [1, 2, 3, 4]\n").motion.tail.size(), 4);
}

TEST(Fields, UnknownEnumNameListsTheNames) {
  const auto message = error_of([] { (void)read_text("motion:\n  mode: slow\n"); });
  EXPECT_NE(message.find("sample.yaml:2"), std::string::npos) << message;
  EXPECT_NE(message.find("'motion.mode'"), std::string::npos) << message;
  EXPECT_NE(message.find("'slow'"), std::string::npos) << message;
  EXPECT_NE(message.find("fast, safe, gentle"), std::string::npos) << message;
  EXPECT_EQ(read_text("motion:\n  mode: safe\n").motion.mode, Mode::kSafe);
}

TEST(Fields, PartialFileKeepsTheOtherValues) {
  const Sample start = changed_sample();
  Sample expected = start;
  expected.motion.offset = {3.0, 4.0};
  expected.rows = 9;
  expect_same(read_text("rows: 9\nmotion:\n  offset: [3, 4]\n", start), expected);
  expect_same(read_text("", start), start);
  expect_same(read_text("motion:\n", start), start);  // a null nested map changes nothing
}

TEST(Fields, OptionalReadsNullAsEmptyAndAMapOntoItsValue) {
  Sample start;
  start.band = Band{.low_fraction = 0.3, .high_fraction = 0.4};
  const Sample read = read_text("band:\n  high_fraction: 0.5\nextra: {}\nlimit: 2\n", start);
  expect_same_band(read.band, Band{.low_fraction = 0.3, .high_fraction = 0.5});  // onto the current value
  expect_same_band(read.extra, Band{});                                          // onto Band{}
  EXPECT_EQ(read.limit, 2.0);
  const Sample cleared = read_text("band: null\nlimit: ~\n", read);
  EXPECT_FALSE(cleared.band.has_value());
  EXPECT_FALSE(cleared.limit.has_value());
  expect_same_band(cleared.extra, Band{});  // missing: kept
}

TEST(Fields, FailedReadLeavesTheValueUnchanged) {
  Sample sample = changed_sample();
  EXPECT_NE(error_of([&] { read_config(ConfigNode::parse("rows: 3\ngain: -1\n", "sample.yaml"), sample); }), "no ConfigError");
  expect_same(sample, changed_sample());
}

// The table's rows as key -> (type, default) from "| `key` | type | `default` | ...".
std::multimap<std::string, std::pair<std::string, std::string>> table_rows(const std::string& markdown) {
  std::multimap<std::string, std::pair<std::string, std::string>> rows;
  std::istringstream lines(markdown);
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("| `", 0) != 0) continue;
    std::vector<std::string> cells;
    std::size_t start = 2;
    for (std::size_t bar = line.find(" | ", start); bar != std::string::npos; bar = line.find(" | ", start)) {
      cells.push_back(line.substr(start, bar - start));
      start = bar + 3;
    }
    const auto unquote = [](const std::string& s) { return s.size() >= 2 ? s.substr(1, s.size() - 2) : s; };
    rows.emplace(unquote(cells.at(0)), std::pair{cells.at(1), unquote(cells.at(2))});
  }
  return rows;
}

TEST(Fields, DocumenterListsEveryDottedKeyOnceWithItsDefault) {
  const std::string markdown = document_config<Sample>();
  const auto rows = table_rows(markdown);
  const std::map<std::string, std::pair<std::string, std::string>> expected{
      {"gain", {"double", "2.5"}},
      {"tiny", {"double", "1e-17"}},
      {"angle", {"double", "-3.141592653589793"}},
      {"tenth", {"double", "0.1"}},
      {"rows", {"int", "2"}},
      {"seed", {"uint64", "7"}},
      {"enabled", {"bool", "true"}},
      {"name", {"string", "demo"}},
      {"weights", {"double[]", "[0.5, 1.5]"}},
      {"motion", {"map", ""}},
      {"motion.q_work", {"double[<=12]", "[-0.375, 1.12, -2.42, -1.17, -1.49, 1.83, -1.36]"}},
      {"motion.tail", {"double[<=4]", "[0, 0]"}},
      {"motion.p_goal", {"double[3]", "[0.75, 0, 0.1425]"}},
      {"motion.offset", {"double[2]", "[0.08, 0.1]"}},
      {"motion.weights4", {"double[4]", "[1, 2, 3, 4]"}},
      {"motion.mode", {"enum", "fast"}},
      {"band", {"map or null", ""}},
      {"band.low_fraction", {"double", "0.2"}},
      {"band.high_fraction", {"double", "0.8"}},
      {"extra", {"map or null", "null"}},
      {"extra.low_fraction", {"double", "0.2"}},
      {"extra.high_fraction", {"double", "0.8"}},
      {"limit", {"double or null", "null"}},
  };
  EXPECT_EQ(rows.size(), expected.size()) << markdown;
  for (const auto& [key, type_and_default] : expected) {
    EXPECT_EQ(rows.count(key), 1u) << key << "\n" << markdown;
    if (rows.count(key) == 1) {
      EXPECT_EQ(rows.find(key)->second, type_and_default) << key;
    }
  }
  // Constraints, descriptions (with '|' escaped) and checks are listed too.
  EXPECT_NE(markdown.find("| in [-4, 4] | rad |"), std::string::npos) << markdown;
  EXPECT_NE(markdown.find("| size 7 | rad, posture |"), std::string::npos) << markdown;
  EXPECT_NE(markdown.find("| one of fast, safe, gentle | how to approach |"), std::string::npos) << markdown;
  EXPECT_NE(markdown.find("whether \\| it runs"), std::string::npos) << markdown;
  EXPECT_NE(markdown.find("- `band`: low_fraction < high_fraction"), std::string::npos) << markdown;
  EXPECT_NE(markdown.find("- `extra`: low_fraction < high_fraction"), std::string::npos) << markdown;
}

TEST(Fields, DocumenterShowsTheGivenValuesAsDefaults) {
  Sample sample;
  sample.gain = 0.125;
  const auto rows = table_rows(document_config(sample));
  ASSERT_EQ(rows.count("gain"), 1u);
  EXPECT_EQ(rows.find("gain")->second.second, "0.125");
}

}  // namespace
}  // namespace apple
