#include "robot/mapping/costmap.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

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

// A ring typed a kilometre off (a site without a boundary to refuse it)
// would ask for a costmap of gigabytes: the size check says so first.
TEST(Costmap, ASiteWiderThanMaxSideIsRefusedBeforeItsGridIsMade) {
  site::Site site;
  site.name = "far";
  site::Ring near, far;
  near.name = "A";
  near.p_map = {1.0, 1.0};
  far.name = "B";
  far.p_map = {1000.0, 1.0};
  site.rings = {near};
  CostmapParams params;
  params.max_side_m = 250.0;
  EXPECT_EQ(Costmap::size_refusal(site, params), "");
  site.rings.push_back(far);
  const auto why = Costmap::size_refusal(site, params);
  EXPECT_NE(why.find("beyond costmap.max_side_m 250 m"), std::string::npos) << why;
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

// A post inside the circle the corners sweep, outside the body at both
// ends of a 60 deg turn on the spot: only the sweep touches it.
TEST(FootprintChecker, ATurnOnTheSpotThatSweepsAPostCollidesThoughItsEndsAreFree) {
  auto map = empty_map();
  const double a = 67.9 * std::acos(-1.0) / 180.0;
  map.add_obstacle_disc({3.0 + 0.55 * std::cos(a), 3.0 + 0.55 * std::sin(a)}, 0.03);
  map.update();
  const FootprintChecker checker(map, 72);
  const double turn = 60.0 * std::acos(-1.0) / 180.0;
  ASSERT_FALSE(checker.collides(3.0, 3.0, 0.0));
  ASSERT_FALSE(checker.collides(3.0, 3.0, turn));
  const geometry::Pose2 left[2] = {{3.0, 3.0, 0.0}, {3.0, 3.0, turn}};
  EXPECT_TRUE(checker.motion_collides(left, false));
  const geometry::Pose2 right[2] = {{3.0, 3.0, 0.0}, {3.0, 3.0, -turn}};
  EXPECT_FALSE(checker.motion_collides(right, false));
}

// Random short motions among random posts, against a brute-force test of
// the same rule (a lethal centre inside the rectangle grown by half a
// cell) at 2 mm and 0.2 deg steps: the motion check never misses one.
TEST(FootprintChecker, MotionCheckMissesNoCollisionOfTheSweep) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int collisions = 0;
  for (int trial = 0; trial < 300; ++trial) {
    auto map = empty_map();
    for (int k = 0; k < 6; ++k)
      map.add_obstacle_disc({1.5 + 3.0 * u(rng), 1.5 + 3.0 * u(rng)}, 0.01 + 0.05 * u(rng));
    map.update();
    const FootprintChecker checker(map, 72);
    const geometry::Pose2 a{2.5 + u(rng), 2.5 + u(rng), 6.3 * u(rng)};
    if (checker.collides(a.x, a.y, a.yaw)) continue;
    const geometry::Pose2 b{a.x + 0.6 * (u(rng) - 0.5), a.y + 0.6 * (u(rng) - 0.5),
                            a.yaw + 1.6 * (u(rng) - 0.5)};
    const geometry::Pose2 motion[2] = {a, b};
    const auto& fp = map.footprint();
    const double hl = 0.5 * fp.length_m + 0.5 * map.resolution();
    const double hw = 0.5 * fp.width_m + 0.5 * map.resolution();
    bool brute = false;
    const int n = 1 + static_cast<int>(std::max(std::hypot(b.x - a.x, b.y - a.y) / 0.002,
                                                std::abs(b.yaw - a.yaw) / 0.0035));
    for (int k = 0; k <= n && !brute; ++k) {
      const double t = static_cast<double>(k) / n;
      const double x = a.x + t * (b.x - a.x), y = a.y + t * (b.y - a.y);
      const double yaw = a.yaw + t * (b.yaw - a.yaw);
      for (int cy = 0; cy < map.height() && !brute; ++cy) {
        for (int cx = 0; cx < map.width(); ++cx) {
          if (map.cost(cx, cy) != kLethalCost) continue;
          const auto p = map.cell_center(cx, cy);
          const double bx = std::cos(yaw) * (p.x() - x) + std::sin(yaw) * (p.y() - y);
          const double by = -std::sin(yaw) * (p.x() - x) + std::cos(yaw) * (p.y() - y);
          if (std::abs(bx) < hl && std::abs(by) < hw) {
            brute = true;
            break;
          }
        }
      }
    }
    collisions += brute;
    if (brute) {
      EXPECT_TRUE(checker.motion_collides(motion, true)) << "trial " << trial;
    }
  }
  EXPECT_GE(collisions, 20);  // the trials do test something
}

}  // namespace
}  // namespace we::mapping
