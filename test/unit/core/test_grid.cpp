#include "amr/core/grid.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "amr/core/angles.hpp"

namespace amr::core {
namespace {

TEST(GridGeometry, CellCentreOfAnAxisAlignedGrid) {
  const GridGeometry g{10, 5, 0.5, {-1.0, 2.0, 0.0}};
  const Vec2 c = g.cell_center({0, 0});
  EXPECT_NEAR(c.x, -0.75, 1e-12);
  EXPECT_NEAR(c.y, 2.25, 1e-12);
  EXPECT_EQ(g.world_to_cell({-1.0, 2.0}), (Cell{0, 0}));
  EXPECT_EQ(g.world_to_cell({3.99, 4.49}), (Cell{9, 4}));
  EXPECT_FALSE(g.world_to_cell({4.0, 3.0}).has_value());  // right edge is outside
  EXPECT_FALSE(g.world_to_cell({-1.01, 3.0}).has_value());
  EXPECT_EQ(g.index({3, 2}), 23U);
  EXPECT_EQ(g.cell_of_index(23), (Cell{3, 2}));
}

TEST(GridGeometry, RoundTripsAtOddResolutionsAndRotatedOrigins) {
  std::mt19937_64 rng(2024);
  std::uniform_real_distribution<double> res(0.013, 0.97);
  std::uniform_real_distribution<double> pos(-100.0, 100.0);
  std::uniform_real_distribution<double> yaw(-kPi, kPi);
  std::uniform_int_distribution<int> size(1, 700);
  for (int trial = 0; trial < 200; ++trial) {
    const GridGeometry g{size(rng), size(rng), res(rng), {pos(rng), pos(rng), yaw(rng)}};
    ASSERT_TRUE(g.validate().ok());
    std::uniform_int_distribution<int> cx(0, g.width - 1);
    std::uniform_int_distribution<int> cy(0, g.height - 1);
    for (int i = 0; i < 200; ++i) {
      const Cell c{cx(rng), cy(rng)};
      // cell -> world -> cell
      const auto back = g.world_to_cell(g.cell_center(c));
      ASSERT_TRUE(back.has_value());
      ASSERT_EQ(*back, c);
      // world -> cell -> world stays within half a cell diagonal of the centre
      std::uniform_real_distribution<double> frac(0.0, 1.0);
      const Vec2 inside = g.grid_to_world({c.x + frac(rng), c.y + frac(rng)});
      const auto cell = g.world_to_cell(inside);
      ASSERT_TRUE(cell.has_value());
      ASSERT_LE(distance(g.cell_center(*cell), inside), g.resolution_m * std::sqrt(0.5) + 1e-9);
    }
  }
}

TEST(GridGeometry, RejectsNonFiniteAndFarPoints) {
  const GridGeometry g{100, 100, 0.05, {0, 0, 0.3}};
  EXPECT_FALSE(g.world_to_cell({std::numeric_limits<double>::quiet_NaN(), 0}).has_value());
  EXPECT_FALSE(g.world_to_cell({1e300, 1e300}).has_value());
  EXPECT_FALSE(g.world_to_cell({-1e300, 0}).has_value());
}

TEST(GridGeometry, ValidateNamesTheProblem) {
  EXPECT_FALSE((GridGeometry{0, 10, 0.05, {}}).validate().ok());
  EXPECT_FALSE((GridGeometry{10, 10, 0.0, {}}).validate().ok());
  EXPECT_FALSE((GridGeometry{10, 10, std::nan(""), {}}).validate().ok());
  const auto bad = (GridGeometry{10, 10, 0.05, {std::nan(""), 0, 0}}).validate();
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("origin"), std::string::npos);
}

TEST(Grid, StoresRowMajorAndReadsByWorldPoint) {
  Grid<std::uint8_t> grid({4, 3, 1.0, {}}, 7);
  EXPECT_EQ(grid.size(), 12U);
  grid.at({2, 1}) = 200;
  EXPECT_EQ(grid[1 * 4 + 2], 200);
  EXPECT_EQ(grid.value_at({2.5, 1.5}), 200);
  EXPECT_EQ(grid.value_at({0.5, 0.5}), 7);
  EXPECT_FALSE(grid.value_at({4.5, 0.5}).has_value());
}

}  // namespace
}  // namespace amr::core
