#include "robot/planning/hybrid_a_star.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>

#include "robot/config/robot_config.hpp"
#include "robot/geometry/angles.hpp"
#include "robot/planning/ompl_planner.hpp"
#include "robot/planning/planning_benchmark.hpp"
#include "robot/planning/smoother.hpp"
#include "robot/planning/staging.hpp"
#include "robot/sim/site_generator.hpp"
#include "tests/test_paths.hpp"

namespace we::planning {
namespace {

site::Site demo_site() {
  return config::load_site_file(test::source_dir() / "config" / "sites" / "demo.yaml");
}

class DemoSitePlanning : public ::testing::Test {
 protected:
  DemoSitePlanning()
      : map_(mapping::Costmap::from_site(demo_site(), {}, {})),
        planner_(map_, HybridAStarParams{}) {}
  mapping::Costmap map_;
  HybridAStar planner_;
};

TEST_F(DemoSitePlanning, PathsAreCollisionFreeRespectTheRadiusAndEndAtTheGoal) {
  const auto pairs = sample_pairs(planner_.checker(), 20, 1.5, 11);
  ASSERT_EQ(pairs.size(), 20u);
  for (const auto& [start, goal] : pairs) {
    const auto r = planner_.plan(start, goal);
    ASSERT_TRUE(r.ok()) << to_string(r.status) << " " << r.message;
    std::vector<geometry::Pose2> poses;
    for (const auto& p : r.path) poses.push_back({p.x, p.y, p.yaw});
    ASSERT_FALSE(planner_.checker().motion_collides(poses, false));
    EXPECT_NEAR(r.path.back().x, goal.x, 1e-6);
    EXPECT_NEAR(r.path.back().y, goal.y, 1e-6);
    EXPECT_NEAR(geometry::angle_diff(r.path.back().yaw, goal.yaw), 0.0, 1e-6);
    // Raw search poses are at most one primitive apart and never turn tighter than 0.2 m.
    const auto dense = resample(r.path, 0.02);
    for (std::size_t i = 1; i + 1 < dense.size(); ++i) {
      if (dense[i].reverse != dense[i - 1].reverse || dense[i].reverse != dense[i + 1].reverse)
        continue;
      EXPECT_LE(std::abs(dense[i].curvature), 1.0 / 0.2 * 1.15)
          << "at " << dense[i].x << "," << dense[i].y;
    }
    const auto smoothed = smooth(r.path, planner_.checker(), 0.2);
    poses.clear();
    for (const auto& p : smoothed) poses.push_back({p.x, p.y, p.yaw});
    ASSERT_FALSE(planner_.checker().motion_collides(poses, false));
    const auto m = measure(smoothed, planner_.checker(), 3.0);
    EXPECT_GT(m.min_clearance_m, 0.0);
    EXPECT_LE(m.length_m, measure(r.path, planner_.checker(), 3.0).length_m + 1e-6);
    EXPECT_NEAR(smoothed.back().x, goal.x, 1e-6);
  }
}

TEST_F(DemoSitePlanning, SameInputsGiveTheSamePath) {
  const geometry::Pose2 start{-1.5, -1.0, 0.0};
  const geometry::Pose2 goal{6.0, 6.0, 1.57};
  const auto a = planner_.plan(start, goal);
  const auto b = planner_.plan(start, goal);
  ASSERT_TRUE(a.ok());
  ASSERT_EQ(a.path.size(), b.path.size());
  for (std::size_t i = 0; i < a.path.size(); ++i) {
    EXPECT_EQ(a.path[i].x, b.path[i].x);
    EXPECT_EQ(a.path[i].y, b.path[i].y);
  }
  EXPECT_EQ(a.iterations, b.iterations);
}

TEST_F(DemoSitePlanning, CollisionsAndCancellationAreReportedAsStatus) {
  EXPECT_EQ(planner_.plan({1.25, 2.5, 0.0}, {6.0, 6.0, 0.0}).status,
            PlanStatus::kStartInCollision);  // in the reeds
  EXPECT_EQ(planner_.plan({6.0, 6.0, 0.0}, {3.8, 2.5, 0.0}).status,
            PlanStatus::kGoalInCollision);  // in the pond
  EXPECT_EQ(planner_.plan({6.0, 6.0, 0.0}, {100.0, 100.0, 0.0}).status,
            PlanStatus::kGoalInCollision);  // off the map
  const std::atomic<bool> cancel{true};
  EXPECT_EQ(planner_.plan({-1.5, -1.0, 0.0}, {6.0, 6.0, 0.0}, &cancel).status,
            PlanStatus::kCancelled);
}

TEST_F(DemoSitePlanning, StagingPoseFacesTheRingFromClearGround) {
  const auto site = demo_site();
  for (const auto& ring : site.rings) {
    const auto st = staging_pose(ring.p_map, planner_.checker(), StagingParams{}, 0.0);
    ASSERT_TRUE(st) << ring.name;
    const auto& p = st->T_map_base;
    EXPECT_NEAR(std::hypot(ring.p_map.x() - p.x, ring.p_map.y() - p.y), 1.05, 1e-9) << ring.name;
    const double bearing = std::atan2(ring.p_map.y() - p.y, ring.p_map.x() - p.x);
    EXPECT_NEAR(geometry::angle_diff(bearing, p.yaw), 0.0, 1e-9);
    EXPECT_FALSE(planner_.checker().collides(p.x, p.y, p.yaw));
    // And Hybrid-A* gets there from the start.
    const auto r = planner_.plan({site.start_pose.x, site.start_pose.y, site.start_pose.yaw}, p);
    EXPECT_TRUE(r.ok()) << ring.name << ": " << to_string(r.status);
  }
}

TEST_F(DemoSitePlanning, OmplAdapterSolvesTheSameProblem) {
  set_ompl_seed(5);
  OmplPlanner rrt(planner_.checker(), {OmplPlannerType::kRrtStar, 0.5, 0.2});
  const auto r = rrt.plan({-1.5, -1.0, 0.0}, {6.0, 6.0, 1.57});
  ASSERT_TRUE(r.ok()) << to_string(r.status) << " " << r.message;
  for (const auto& p : r.path) EXPECT_FALSE(planner_.checker().collides(p.x, p.y, p.yaw));
  EXPECT_NEAR(r.path.back().x, 6.0, 0.06);
  EXPECT_NEAR(r.path.back().y, 6.0, 0.06);
}

// The benchmark scores every planner on the cost-weighted length that
// Hybrid-A* minimises; OMPL must be given that objective, not path length,
// or the side-by-side compares two different problems.
TEST_F(DemoSitePlanning, OmplOptimisesTheCostTheBenchmarkScores) {
  set_ompl_seed(5);
  OmplParams p{OmplPlannerType::kRrtStar, 0.5, 0.2};
  p.cost_penalty = 3.0;
  OmplPlanner rrt(planner_.checker(), p);
  // From beside the pond: no path avoids inflated cells.
  const auto r = rrt.plan({3.8, 1.4, 0.0}, {6.0, 6.0, 1.57});
  ASSERT_TRUE(r.ok()) << r.message;
  const auto m = measure(r.path, planner_.base_checker(), 3.0);
  ASSERT_TRUE(std::isfinite(r.objective));
  EXPECT_NEAR(r.objective / m.cost, 1.0, 0.02);
  EXPECT_GT(m.cost / m.length_m, 1.05);  // so a length objective would not pass
}

// BIT* under the costmap objective once looped without end inside OMPL's
// informed samplers (a cost band beyond every state's heuristic) and, with
// pruning, crashed on a pruned goal vertex: every plan must come back
// within its budget, and its path must be free along its whole sweep.
TEST_F(DemoSitePlanning, BitStarReturnsWithinItsBudgetOnEveryPair) {
  set_ompl_seed(5);
  OmplParams p{OmplPlannerType::kBitStar, 0.05, 0.2};
  p.cost_penalty = 3.0;
  OmplPlanner bit(planner_.checker(), p);
  int found = 0;
  for (const auto& [start, goal] : sample_pairs(planner_.checker(), 40, 1.5, 1)) {
    const auto t0 = std::chrono::steady_clock::now();
    const auto r = bit.plan(start, goal);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    // It hung for ever before (OMPL 1.5's informed sampler); 10x its 0.2 s
    // budget says it returns, with room for a loaded CI machine (a run
    // under the full parallel suite took 0.52 s on one pair).
    EXPECT_LT(s, 2.0) << to_string(r.status);
    if (!r.ok()) continue;
    ++found;
    EXPECT_TRUE(std::isfinite(r.objective));
    // The whole sweep, not the states alone: OMPL's own validator let
    // corners clip posts between its checked states in tight turns.
    std::vector<geometry::Pose2> poses;
    for (const auto& q : r.path) poses.push_back({q.x, q.y, q.yaw});
    EXPECT_FALSE(planner_.base_checker().motion_collides(poses, false));
  }
  EXPECT_GT(found, 0);
}

TEST(HybridAStar, UnreachableGoalOnTheLargeWetlandIsReportedFast) {
  auto site = sim::generate_wetland_site({});
  // Wall a goal in: four no-go bars around (50, 50).
  site.no_go_zones.push_back(
      {"n", site::NoGoKind::kOther, {{46, 53}, {54, 53}, {54, 54}, {46, 54}}});
  site.no_go_zones.push_back(
      {"s", site::NoGoKind::kOther, {{46, 46}, {54, 46}, {54, 47}, {46, 47}}});
  site.no_go_zones.push_back(
      {"w", site::NoGoKind::kOther, {{46, 46}, {47, 46}, {47, 54}, {46, 54}}});
  site.no_go_zones.push_back(
      {"e", site::NoGoKind::kOther, {{53, 46}, {54, 46}, {54, 54}, {53, 54}}});
  auto map = mapping::Costmap::from_site(site, {}, {});
  ASSERT_EQ(map.width(), 2047);
  HybridAStar planner(map, {});
  const geometry::Pose2 goal{50.0, 50.0, 0.0};
  ASSERT_FALSE(planner.checker().collides(goal.x, goal.y, goal.yaw));
  const auto r = planner.plan({site.start_pose.x, site.start_pose.y, site.start_pose.yaw}, goal);
  EXPECT_EQ(r.status, PlanStatus::kNoPath);
  EXPECT_LT(r.time_s, 0.050);
}

TEST(HybridAStar, InvalidParamsAreAllReported) {
  const auto map = mapping::Costmap::from_site(demo_site(), {}, {});
  HybridAStarParams p;
  p.angle_bins = 3;
  p.reverse_penalty = 0.5;
  p.min_turning_radius_m = 0.01;
  try {
    HybridAStar h(map, p);
    FAIL();
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("angle_bins"), std::string::npos) << m;
    EXPECT_NE(m.find("reverse_penalty"), std::string::npos) << m;
    EXPECT_NE(m.find("min_turning_radius_m"), std::string::npos) << m;
  }
}

}  // namespace
}  // namespace we::planning
