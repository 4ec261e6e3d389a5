// DWA parameter sets built from overrides (amr tune's grid) and written back as YAML.
#include <gtest/gtest.h>

#include <fstream>

#include "amr/config/dwa_config.hpp"
#include "amr/test_support/temp_dir.hpp"

namespace amr::config {
namespace {

TEST(DwaOverrides, TopLevelAndCriticKeysChangeOnlyWhatTheyName) {
  const DwaConfig base;
  const auto set = with_overrides(
      base, {{"max_vel_x", "0.3"}, {"path_distance_bias", "16"}, {"critics.goal_align_scale", "8"}},
      "--grid");
  ASSERT_TRUE(set) << set.error().message;
  EXPECT_DOUBLE_EQ(set->max_vel_x, 0.3);
  EXPECT_DOUBLE_EQ(set->critics.path_distance_bias, 16.0);
  EXPECT_DOUBLE_EQ(set->critics.goal_align_scale, 8.0);
  EXPECT_DOUBLE_EQ(set->acc_lim_x, base.acc_lim_x);
  EXPECT_EQ(set->vx_samples, base.vx_samples);
  EXPECT_DOUBLE_EQ(set->critics.obstacle_scale, base.critics.obstacle_scale);
}

TEST(DwaOverrides, UnknownKeyIsRefusedAndListsTheKnownOnes) {
  const auto set = with_overrides(DwaConfig{}, {{"max_speed", "1"}}, "--grid");
  ASSERT_FALSE(set);
  EXPECT_NE(set.error().message.find("--grid"), std::string::npos) << set.error().message;
  EXPECT_NE(set.error().message.find("\"max_speed\""), std::string::npos);
  EXPECT_NE(set.error().message.find("forward_prune_distance, critics.obstacle_scale"),
            std::string::npos)
      << set.error().message;
  // A section name is not a parameter.
  EXPECT_FALSE(with_overrides(DwaConfig{}, {{"critics", "1"}}, "--grid"));
}

TEST(DwaOverrides, BadValuesAreRefusedWithKeyAndExpectation) {
  const auto negative = with_overrides(DwaConfig{}, {{"acc_lim_x", "-1"}}, "--grid");
  ASSERT_FALSE(negative);
  EXPECT_NE(negative.error().message.find("acc_lim_x"), std::string::npos);
  EXPECT_NE(negative.error().message.find("expected"), std::string::npos);
  const auto text = with_overrides(DwaConfig{}, {{"vx_samples", "many"}}, "--grid");
  ASSERT_FALSE(text);
  EXPECT_NE(text.error().message.find("vx_samples"), std::string::npos);
  // Cross-field rule: min_vel_x above max_vel_x.
  const auto crossed = with_overrides(DwaConfig{}, {{"min_vel_x", "0.9"}}, "--grid");
  ASSERT_FALSE(crossed);
  EXPECT_NE(crossed.error().message.find("min_vel_x"), std::string::npos);
}

TEST(DwaOverrides, WrittenYamlLoadsBackToTheSameValues) {
  const auto set = with_overrides(
      DwaConfig{}, {{"max_vel_x", "0.35"}, {"sim_time", "2.2"}, {"rotate_to_goal_scale", "4.5"}},
      "--grid");
  ASSERT_TRUE(set);
  const test_support::TempDir dir;
  const auto file = dir.path() / "dwa.yaml";
  std::ofstream(file) << to_yaml_text(*set);
  const DwaConfig back = load_dwa_file(file);
  EXPECT_EQ(to_yaml_text(back), to_yaml_text(*set));
  EXPECT_DOUBLE_EQ(back.max_vel_x, 0.35);
  EXPECT_DOUBLE_EQ(back.sim_time, 2.2);
  EXPECT_DOUBLE_EQ(back.critics.rotate_to_goal_scale, 4.5);
}

}  // namespace
}  // namespace amr::config
