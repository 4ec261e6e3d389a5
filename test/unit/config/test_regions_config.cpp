#include "amr/config/regions_config.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "amr/config/config_error.hpp"
#include "amr/test_support/temp_dir.hpp"

namespace amr::config {
namespace {

using ::testing::HasSubstr;

std::string error_of(const std::filesystem::path& file) {
  try {
    (void)load_regions_file(file, 0.5);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(RegionsConfig, ReadsHullMarginAndWaitPoints) {
  test_support::TempDir dir;
  const auto regions = load_regions_file(
      dir.write("r.yaml",
                "regions:\n"
                "  - {id: narrow, polygon: [[0,0],[4,0],[4,1],[0,1],[2,0.5]], margin: 0.3,\n"
                "     wait_points: [[-1, 0.5]]}\n"
                "  - {id: cell, polygon: [[5,5],[6,5],[6,6]]}\n"),
      0.5);
  ASSERT_EQ(regions.size(), 2U);
  EXPECT_EQ(regions[0].id, "narrow");
  EXPECT_EQ(regions[0].hull.vertices().size(), 4U);  // interior vertex dropped by the hull
  EXPECT_DOUBLE_EQ(regions[0].margin_m, 0.3);
  ASSERT_EQ(regions[0].wait_points.size(), 1U);
  EXPECT_TRUE(regions[0].in_inflation_region({-0.25, 0.5}));
  EXPECT_FALSE(regions[0].contains({-0.25, 0.5}));
  EXPECT_DOUBLE_EQ(regions[1].margin_m, 0.5);  // default
}

TEST(RegionsConfig, TopLevelListIsAccepted) {
  test_support::TempDir dir;
  const auto regions =
      load_regions_file(dir.write("r.yaml", "- {id: a, polygon: [[0,0],[1,0],[0,1]]}\n"), 0.5);
  EXPECT_EQ(regions.size(), 1U);
}

TEST(RegionsConfig, BadRegionsAreNamed) {
  test_support::TempDir dir;
  const auto message =
      error_of(dir.write("r.yaml",
                         "regions:\n"
                         "  - {id: line, polygon: [[0,0],[1,1],[2,2]]}\n"
                         "  - {id: line, polygon: [[0,0],[1,0],[0,1]], margin: -1}\n"
                         "  - {polygon: [[0,0],[1,0],[0,x]]}\n"
                         "  - {id: c, polygon: [[0,0],[1,0],[0,1]], colour: red}\n"));
  EXPECT_THAT(message, HasSubstr("regions[0].polygon: expected at least 3 vertices spanning"));
  EXPECT_THAT(message, HasSubstr("regions[1].id: expected a unique region id"));
  EXPECT_THAT(message, HasSubstr("regions[1].margin: expected a number >= 0, got -1"));
  EXPECT_THAT(message, HasSubstr("regions[2].id: missing"));
  EXPECT_THAT(message, HasSubstr("regions[2].polygon: expected a list of [x, y] points"));
  EXPECT_THAT(message, HasSubstr("regions[3].colour: unknown key"));
}

}  // namespace
}  // namespace amr::config
