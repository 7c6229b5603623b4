#include "apple/core/config.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>

namespace apple {
namespace {

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "no ConfigError";
}

const char* kText =
    "name: demo\n"
    "arm:\n"
    "  gain: 2.5\n"
    "  q0: [0, 0.5, 1]\n"
    "  enabled: yes\n"
    "  bad: abc\n";

TEST(Config, ReadsTypedValues) {
  const auto root = ConfigNode::parse(kText, "demo.yaml");
  EXPECT_EQ(root.get<std::string>("name"), "demo");
  EXPECT_DOUBLE_EQ(root["arm"].get<double>("gain"), 2.5);
  EXPECT_EQ(root["arm"].get<std::vector<double>>("q0"), (std::vector<double>{0, 0.5, 1}));
  EXPECT_TRUE(root["arm"].get<bool>("enabled"));
  EXPECT_EQ(root["arm"].get_or<double>("missing", 7.0), 7.0);
  EXPECT_EQ(root.keys(), (std::vector<std::string>{"name", "arm"}));
}

TEST(Config, MissingKeyNamesFileLineAndPath) {
  const auto root = ConfigNode::parse(kText, "demo.yaml");
  const auto message = error_of([&] { (void)root["arm"].get<double>("stiffness"); });
  EXPECT_NE(message.find("demo.yaml:3"), std::string::npos) << message;
  EXPECT_NE(message.find("arm.stiffness"), std::string::npos) << message;
}

TEST(Config, WrongTypeNamesLineAndKey) {
  const auto root = ConfigNode::parse(kText, "demo.yaml");
  const auto message = error_of([&] { (void)root["arm"].get<double>("bad"); });
  EXPECT_NE(message.find("demo.yaml:6"), std::string::npos) << message;
  EXPECT_NE(message.find("arm.bad"), std::string::npos) << message;
  EXPECT_NE(message.find("abc"), std::string::npos) << message;
}

TEST(Config, NonFiniteNumberIsRejected) {
  const auto root = ConfigNode::parse("gain: .nan\n", "x.yaml");
  EXPECT_NE(error_of([&] { (void)root.get<double>("gain"); }).find("not finite"), std::string::npos);
}

TEST(Config, UnknownKeyIsRejectedNotIgnored) {
  const auto root = ConfigNode::parse(kText, "demo.yaml");
  const auto message = error_of([&] { root["arm"].expect_only({"gain", "q0", "enabled"}); });
  EXPECT_NE(message.find("arm.bad"), std::string::npos) << message;
  EXPECT_NE(message.find("demo.yaml:6"), std::string::npos) << message;
}

TEST(Config, InvalidYamlNamesLineAndColumn) {
  const auto message = error_of([] { (void)ConfigNode::parse("a: [1, 2\nb: 3\n", "broken.yaml"); });
  EXPECT_NE(message.find("broken.yaml:"), std::string::npos) << message;
  EXPECT_NE(message.find("invalid YAML"), std::string::npos) << message;
}

TEST(Config, MissingFileIsNamed) {
  const auto message = error_of([] { (void)ConfigNode::load_file("/nonexistent/scenario.yaml"); });
  EXPECT_NE(message.find("/nonexistent/scenario.yaml"), std::string::npos) << message;
}

TEST(Config, SequenceIndexIsInThePath) {
  const auto root = ConfigNode::parse("goods:\n  - {mass: 0.85}\n  - {mass: heavy}\n", "g.yaml");
  const auto message = error_of([&] { (void)root["goods"].at(1).get<double>("mass"); });
  EXPECT_NE(message.find("goods[1].mass"), std::string::npos) << message;
  EXPECT_NE(message.find("g.yaml:3"), std::string::npos) << message;
}

}  // namespace
}  // namespace apple
