#include "amr/core/polygon.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>
#include <vector>

namespace amr::core {
namespace {

// Brute-force hull reference: an ordered pair (a, b) is a hull edge when every other point lies
// strictly left of it or on the segment between them. O(n^3), fine for test sizes.
std::vector<Vec2> brute_force_hull_vertices(const std::vector<Vec2>& points) {
  std::vector<Vec2> vertices;
  for (const Vec2 a : points) {
    for (const Vec2 b : points) {
      if (a == b) {
        continue;
      }
      bool edge = true;
      for (const Vec2 p : points) {
        const double c = cross(b - a, p - a);
        if (c < 0.0) {
          edge = false;
          break;
        }
        if (c == 0.0 && (dot(p - a, b - a) < 0.0 || dot(p - b, a - b) < 0.0)) {
          edge = false;  // collinear but beyond the segment: (a, b) is not an extreme edge
          break;
        }
      }
      if (edge) {
        vertices.push_back(a);
      }
    }
  }
  std::sort(vertices.begin(), vertices.end(),
            [](Vec2 p, Vec2 q) { return p.x < q.x || (p.x == q.x && p.y < q.y); });
  vertices.erase(std::unique(vertices.begin(), vertices.end()), vertices.end());
  return vertices;
}

std::vector<Vec2> random_points(std::mt19937_64& rng, int n, bool on_lattice) {
  std::uniform_real_distribution<double> real(-10.0, 10.0);
  std::uniform_int_distribution<int> lattice(-5, 5);  // forces duplicates and collinear points
  std::vector<Vec2> points;
  for (int i = 0; i < n; ++i) {
    points.push_back(
        on_lattice ? Vec2{static_cast<double>(lattice(rng)), static_cast<double>(lattice(rng))}
                   : Vec2{real(rng), real(rng)});
  }
  return points;
}

TEST(ConvexHull, MatchesBruteForceOnRandomSets) {
  std::mt19937_64 rng(1234);
  for (int trial = 0; trial < 400; ++trial) {
    const bool lattice = trial % 2 == 0;
    const auto points = random_points(rng, 3 + trial % 40, lattice);
    auto hull = convex_hull(points);
    auto reference = brute_force_hull_vertices(points);
    if (reference.size() < 3) {
      EXPECT_LT(hull.size(), 3U);
      continue;
    }
    // Counter-clockwise with strictly convex turns.
    for (std::size_t i = 0; i < hull.size(); ++i) {
      const Vec2 a = hull[i];
      const Vec2 b = hull[(i + 1) % hull.size()];
      const Vec2 c = hull[(i + 2) % hull.size()];
      ASSERT_GT(cross(b - a, c - b), 0.0) << "trial " << trial;
    }
    std::sort(hull.begin(), hull.end(),
              [](Vec2 p, Vec2 q) { return p.x < q.x || (p.x == q.x && p.y < q.y); });
    ASSERT_EQ(hull, reference) << "trial " << trial;
  }
}

TEST(ConvexPolygon, ContainsEveryInputPointAndItsVertices) {
  std::mt19937_64 rng(99);
  for (int trial = 0; trial < 200; ++trial) {
    const auto points = random_points(rng, 10 + trial % 30, false);
    const auto polygon = ConvexPolygon::from_points(points);
    ASSERT_TRUE(polygon.ok());
    for (const Vec2 p : points) {
      ASSERT_TRUE(polygon->contains(p));
      ASSERT_LE(polygon->signed_distance(p), 1e-9);
    }
    for (const Vec2 v : polygon->vertices()) {
      ASSERT_NEAR(polygon->signed_distance(v), 0.0, 1e-9);
    }
  }
}

TEST(ConvexPolygon, ContainmentAgreesWithConvexCombinations) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const auto polygon = ConvexPolygon::from_points(random_points(rng, 25, false));
  ASSERT_TRUE(polygon.ok());
  const auto& v = polygon->vertices();
  for (int i = 0; i < 2000; ++i) {
    // A random convex combination of the vertices is inside ...
    std::vector<double> w(v.size());
    double sum = 0.0;
    for (auto& x : w) {
      x = unit(rng);
      sum += x;
    }
    Vec2 p{};
    for (std::size_t k = 0; k < v.size(); ++k) {
      p = p + (w[k] / sum) * v[k];
    }
    ASSERT_TRUE(polygon->contains(p));
    // ... and pushing a vertex outward along its bisector leaves it.
    const std::size_t k = static_cast<std::size_t>(i) % v.size();
    const Vec2 centroid =
        (1.0 / static_cast<double>(v.size())) *
        std::accumulate(v.begin(), v.end(), Vec2{}, [](Vec2 a, Vec2 b) { return a + b; });
    const Vec2 outward = v[k] + 0.01 * (v[k] - centroid);
    ASSERT_FALSE(polygon->contains(outward));
    ASSERT_GT(polygon->signed_distance(outward), 0.0);
  }
}

TEST(ConvexPolygon, SignedDistanceOfASquare) {
  const std::vector<Vec2> square{{0, 0}, {2, 0}, {2, 2}, {0, 2}};
  const auto p = ConvexPolygon::from_points(square);
  ASSERT_TRUE(p.ok());
  EXPECT_NEAR(p->signed_distance({1, 1}), -1.0, 1e-12);
  EXPECT_NEAR(p->signed_distance({3, 1}), 1.0, 1e-12);
  EXPECT_NEAR(p->signed_distance({3, 3}), std::sqrt(2.0), 1e-12);  // corner: Euclidean
  EXPECT_NEAR(p->area(), 4.0, 1e-12);
  EXPECT_TRUE(p->within_margin({2.4, 2.4}, 0.6));
  EXPECT_FALSE(p->within_margin({2.5, 2.5}, 0.6));  // sqrt(0.5) > 0.6: rounded corner
}

TEST(ConvexPolygon, GrownContainsTheExactInflationRegionAndStaysClose) {
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> coord(-15.0, 15.0);
  const auto polygon = ConvexPolygon::from_points(random_points(rng, 12, false));
  ASSERT_TRUE(polygon.ok());
  const double margin = 0.5;
  const int segments = 8;
  const ConvexPolygon grown = polygon->grown(margin, segments);
  const double max_excess = margin * (1.0 / std::cos(3.14159265358979 / (2 * segments)) - 1.0);
  for (int i = 0; i < 20000; ++i) {
    const Vec2 p{coord(rng), coord(rng)};
    const double d = polygon->signed_distance(p);
    if (d <= margin) {
      ASSERT_TRUE(grown.contains(p, 1e-9)) << "exact inflation point outside the grown polygon";
    }
    if (d > margin + max_excess + 1e-9) {
      ASSERT_FALSE(grown.contains(p)) << "grown polygon too large at d=" << d;
    }
  }
}

TEST(ConvexPolygon, RejectsDegenerateInput) {
  const std::vector<Vec2> two{{0, 0}, {1, 1}};
  const std::vector<Vec2> collinear{{0, 0}, {1, 1}, {2, 2}, {3, 3}};
  const std::vector<Vec2> duplicates{{1, 1}, {1, 1}, {1, 1}};
  const std::vector<Vec2> nan{{0, 0}, {1, 0}, {0, std::numeric_limits<double>::quiet_NaN()}};
  for (const auto* input : {&two, &collinear, &duplicates, &nan}) {
    const auto p = ConvexPolygon::from_points(*input);
    ASSERT_FALSE(p.ok());
    EXPECT_EQ(p.error().code, ErrorCode::invalid_argument);
    EXPECT_FALSE(p.error().message.empty());
  }
}

}  // namespace
}  // namespace amr::core
