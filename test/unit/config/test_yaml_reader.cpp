#include "amr/config/yaml_reader.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <array>
#include <cstdint>

namespace amr::config {
namespace {

using ::testing::HasSubstr;

struct Parsed {
  double speed = 1.0;
  int count = 3;
  std::uint8_t node = 1;
  bool flag = false;
  std::string mode = "scale";
  std::array<double, 3> pose{0, 0, 0};
  std::vector<std::string> names;
};

std::vector<ConfigIssue> read_all(const std::string& yaml, Parsed& out) {
  IssueSink sink("test.yaml");
  MapReader r(YAML::Load(yaml), "root", sink);
  r.field("speed", out.speed, at_least(0.0))
      .field("count", out.count, in_range(1, 10))
      .field("node", out.node, in_range(1, 127))
      .field("flag", out.flag)
      .field("mode", out.mode, one_of({"trinary", "scale", "raw"}))
      .field("pose", out.pose)
      .field("names", out.names, one_of({"a", "b"}));
  r.finish();
  return sink.issues();
}

TEST(MapReader, ReadsEveryTypeAndKeepsDefaultsForAbsentKeys) {
  Parsed p;
  const auto issues = read_all(
      "speed: 0.25\ncount: 0x0A\nflag: true\nmode: raw\npose: [1, 2.5, -3]\nnames: [a, b]\n", p);
  EXPECT_TRUE(issues.empty());
  EXPECT_DOUBLE_EQ(p.speed, 0.25);
  EXPECT_EQ(p.count, 10);
  EXPECT_EQ(p.node, 1);  // default kept
  EXPECT_TRUE(p.flag);
  EXPECT_EQ(p.mode, "raw");
  EXPECT_EQ(p.pose, (std::array<double, 3>{1, 2.5, -3}));
  EXPECT_EQ(p.names, (std::vector<std::string>{"a", "b"}));
}

TEST(MapReader, WrongTypeNamesPathExpectationAndValue) {
  Parsed p;
  const auto issues = read_all("speed: fast\n", p);
  ASSERT_EQ(issues.size(), 1U);
  EXPECT_EQ(issues[0].to_string(),
            "test.yaml: root.speed: expected a number >= 0, got \"fast\" (line 1)");
  EXPECT_DOUBLE_EQ(p.speed, 1.0);  // the default stays in force
}

TEST(MapReader, EachClassOfBadValueIsReported) {
  Parsed p;
  const auto issues = read_all(
      "speed: -1\ncount: 2.5\nnode: 300\nflag: maybe\nmode: fancy\npose: [1, 2]\n"
      "names: [a, c]\n",
      p);
  ASSERT_EQ(issues.size(), 7U);
  EXPECT_THAT(issues[0].message, HasSubstr("expected a number >= 0, got -1"));
  EXPECT_THAT(issues[1].message, HasSubstr("expected an integer in [1, 10], got 2.5"));
  EXPECT_THAT(issues[2].message, HasSubstr("expected an integer in [1, 127], got 300"));
  EXPECT_THAT(issues[3].message, HasSubstr("expected true or false, got \"maybe\""));
  EXPECT_THAT(issues[4].message, HasSubstr("expected one of trinary, scale, raw"));
  EXPECT_THAT(issues[5].message, HasSubstr("expected a list of 3 numbers, got a list of 2"));
  EXPECT_THAT(issues[6].message, HasSubstr("each one of a, b"));
  EXPECT_EQ(issues[2].line, 3);
}

TEST(MapReader, NanAndInfinityAreNotNumbers) {
  Parsed p;
  EXPECT_EQ(read_all("speed: .nan\n", p).size(), 1U);
  EXPECT_EQ(read_all("speed: .inf\n", p).size(), 1U);
  EXPECT_DOUBLE_EQ(p.speed, 1.0);
}

TEST(MapReader, UnknownKeysAreReportedWithASuggestion) {
  Parsed p;
  const auto issues = read_all("speeed: 1.0\nbogus: 2\n", p);
  ASSERT_EQ(issues.size(), 2U);
  EXPECT_EQ(issues[0].key_path, "root.speeed");
  EXPECT_THAT(issues[0].message, HasSubstr("did you mean 'speed'"));
  EXPECT_EQ(issues[1].message, "unknown key");
}

TEST(MapReader, RequiredKeyMissing) {
  IssueSink sink("f.yaml");
  MapReader r(YAML::Load("other: 1"), "", sink);
  double value = 0.0;
  int other = 0;
  r.required("resolution", value, greater_than(0.0)).field("other", other);
  r.finish();
  ASSERT_EQ(sink.issues().size(), 1U);
  EXPECT_EQ(sink.issues()[0].key_path, "resolution");
  EXPECT_THAT(sink.issues()[0].message, HasSubstr("missing; expected a number > 0"));
}

TEST(MapReader, SectionThatIsNotAMapping) {
  IssueSink sink("f.yaml");
  MapReader root(YAML::Load("dwa: 3"), "", sink);
  auto dwa = root.section("dwa");
  double v = 0.5;
  dwa.field("max_vel_x", v);
  dwa.finish();
  root.finish();
  ASSERT_EQ(sink.issues().size(), 1U);
  EXPECT_EQ(sink.issues()[0].key_path, "dwa");
  EXPECT_THAT(sink.issues()[0].message, HasSubstr("expected a mapping"));
  EXPECT_THROW(sink.throw_if_any(), ConfigError);
}

}  // namespace
}  // namespace amr::config
