#include "robot/mapping/costmap.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "robot/mapping/footprint_checker.hpp"

namespace we::mapping {
namespace {

Costmap empty_map(double size_m = 6.0) {
  return Costmap(0.0, 0.0, static_cast<int>(size_m / 0.05), static_cast<int>(size_m / 0.05),
                 CostmapParams{}, Footprint{});
}

TEST(Costmap, PolygonBecomesLethalCellsAndInflationFollowsNav2) {
  auto map = empty_map();
  // Edges off the half-cell lines, so that "centre inside" is unambiguous.
  map.add_no_go({{2.01, 2.01}, {2.99, 2.01}, {2.99, 2.99}, {2.01, 2.99}});
  map.update();
  int lethal = 0;
  for (int cy = 0; cy < map.height(); ++cy) {
    for (int cx = 0; cx < map.width(); ++cx) {
      const auto c = map.cell_center(cx, cy);
      const bool inside = c.x() > 2.01 && c.x() < 2.99 && c.y() > 2.01 && c.y() < 2.99;
      if (map.cost(cx, cy) == kLethalCost) ++lethal;
      EXPECT_EQ(map.cost(cx, cy) == kLethalCost, inside) << cx << "," << cy;
    }
  }
  EXPECT_EQ(lethal, 400);  // 20 x 20 cells of 5 cm
  // A cell centre 0.5 m right of the square: cost 252 exp(-3 (0.5 - 0.35)).
  int cx = 0, cy = 0;
  ASSERT_TRUE(map.world_to_cell(3.475, 2.525, cx, cy));
  const double d = map.distance_to_lethal(cx, cy);
  EXPECT_NEAR(d, 0.50, 1e-6);
  EXPECT_NEAR(map.cost(cx, cy), std::floor(252.0 * std::exp(-3.0 * (0.50 - 0.35))), 1.0);
  // Inside the inscribed radius: 253; beyond the inflation radius: free.
  ASSERT_TRUE(map.world_to_cell(3.225, 2.525, cx, cy));
  EXPECT_EQ(map.cost(cx, cy), kInscribedCost);
  ASSERT_TRUE(map.world_to_cell(4.025, 2.525, cx, cy));
  EXPECT_EQ(map.cost(cx, cy), kFreeCost);
}

TEST(Costmap, BoundaryMarksEverythingOutside) {
  auto map = empty_map();
  map.add_keep_inside({{1.0, 1.0}, {5.0, 1.0}, {5.0, 5.0}, {1.0, 5.0}});
  map.update();
  int cx = 0, cy = 0;
  map.world_to_cell(0.5, 3.0, cx, cy);
  EXPECT_EQ(map.cost(cx, cy), kLethalCost);
  map.world_to_cell(3.0, 3.0, cx, cy);
  EXPECT_EQ(map.cost(cx, cy), kFreeCost);
}

TEST(Costmap, ObstacleLayerIsSeparateFromTheSite) {
  auto map = empty_map();
  map.add_obstacle_disc({3.0, 3.0}, 0.2);
  map.update();
  int cx = 0, cy = 0;
  map.world_to_cell(3.0, 3.0, cx, cy);
  EXPECT_EQ(map.cost(cx, cy), kLethalCost);
  map.clear_obstacles();
  map.update();
  EXPECT_EQ(map.cost(cx, cy), kFreeCost);
}

TEST(Costmap, ConnectedRegionsAreLabelled) {
  auto map = empty_map();
  map.add_no_go({{2.9, -1.0}, {3.1, -1.0}, {3.1, 7.0}, {2.9, 7.0}});  // a wall across the map
  map.update();
  int ax = 0, ay = 0, bx = 0, by = 0, cx = 0, cy = 0;
  map.world_to_cell(1.0, 3.0, ax, ay);
  map.world_to_cell(5.0, 3.0, bx, by);
  map.world_to_cell(1.0, 1.0, cx, cy);
  EXPECT_NE(map.component(ax, ay), map.component(bx, by));
  EXPECT_EQ(map.component(ax, ay), map.component(cx, cy));
  map.world_to_cell(3.0, 3.0, cx, cy);
  EXPECT_EQ(map.component(cx, cy), -1);
}

TEST(Costmap, InflationMustCoverTheCircumscribedRadius) {
  CostmapParams p;
  p.inflation_radius_m = 0.4;  // the 0.9 x 0.7 m footprint needs 0.57 m
  try {
    Costmap map(0, 0, 10, 10, p, Footprint{});
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("inflation_radius_m"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("0.4"), std::string::npos);
  }
}

TEST(FootprintChecker, HeadingMattersInANarrowCorridor) {
  auto map = empty_map();
  // A corridor 0.95 m wide along x: the 0.9 x 0.7 m robot fits lengthwise.
  map.add_no_go({{-1.0, -1.0}, {7.0, -1.0}, {7.0, 2.5}, {-1.0, 2.5}});
  map.add_no_go({{-1.0, 3.45}, {7.0, 3.45}, {7.0, 7.0}, {-1.0, 7.0}});
  map.update();
  const FootprintChecker checker(map, 72);
  EXPECT_FALSE(checker.collides(3.0, 2.975, 0.0));
  EXPECT_TRUE(checker.collides(3.0, 2.975, 1.5708));
  EXPECT_TRUE(checker.collides(3.0, 2.6, 0.0));
  EXPECT_TRUE(checker.collides(-5.0, 3.0, 0.0));  // outside the map
}

}  // namespace
}  // namespace we::mapping
