// The planner's paths against an independent, brute-force footprint test:
// every pose the robot passes through (densely interpolated between path
// poses), not only the poses the planner happened to check.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "robot/geometry/angles.hpp"
#include "robot/planning/hybrid_a_star.hpp"
#include "robot/planning/planning_benchmark.hpp"
#include "robot/planning/smoother.hpp"

namespace we::planning {
namespace {

// A lethal cell centre strictly inside the true footprint rectangle at the pose.
bool touches_lethal(const mapping::Costmap& map, double x, double y, double yaw) {
  const auto& fp = map.footprint();
  const double hl = 0.5 * fp.length_m;
  const double hw = 0.5 * fp.width_m;
  const double c = std::cos(yaw);
  const double s = std::sin(yaw);
  const double reach = fp.circumscribed_radius() + map.resolution();
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  if (!map.world_to_cell(x - reach, y - reach, x0, y0) ||
      !map.world_to_cell(x + reach, y + reach, x1, y1))
    return true;  // (partly) off the map
  for (int cy = y0; cy <= y1; ++cy) {
    for (int cx = x0; cx <= x1; ++cx) {
      if (map.cost(cx, cy) != mapping::kLethalCost) continue;
      const auto p = map.cell_center(cx, cy);
      const double bx = c * (p.x() - x) + s * (p.y() - y) - fp.center_offset_x_m;
      const double by = -s * (p.x() - x) + c * (p.y() - y);
      if (std::abs(bx) < hl && std::abs(by) < hw) return true;
    }
  }
  return false;
}

// The first pose between consecutive path poses (2 mm and 0.2 deg steps)
// where the body covers a lethal cell centre; -1 when there is none.
int first_swept_collision(const mapping::Costmap& map, const Path& path, double* at_x = nullptr,
                          double* at_y = nullptr) {
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    const auto& a = path[i];
    const auto& b = path[i + 1];
    const double dyaw = geometry::angle_diff(b.yaw, a.yaw);
    const int n = std::max(
        1, static_cast<int>(std::ceil(std::max(std::hypot(b.x - a.x, b.y - a.y) / 0.002,
                                               std::abs(dyaw) / geometry::deg_to_rad(0.2)))));
    for (int k = 0; k <= n; ++k) {
      const double t = static_cast<double>(k) / n;
      const double x = a.x + t * (b.x - a.x);
      const double y = a.y + t * (b.y - a.y);
      if (touches_lethal(map, x, y, a.yaw + t * dyaw)) {
        if (at_x) *at_x = x;
        if (at_y) *at_y = y;
        return static_cast<int>(i);
      }
    }
  }
  return -1;
}

// An 8 m square with posts (one to a few cells) scattered about: where a
// 25 deg turn of the 0.9 x 0.7 m body can clip a post that neither end
// pose of the turn touches.
site::Site cluttered_site(std::uint64_t seed, int count = 60, double min_side = 0.01,
                          double max_side = 0.03) {
  site::Site s;
  s.name = "cluttered";
  s.no_go_zones.push_back(
      {"boundary", site::NoGoKind::kBoundary, {{0.0, 0.0}, {8.0, 0.0}, {8.0, 8.0}, {0.0, 8.0}}});
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> pos(1.0, 7.0);
  std::uniform_real_distribution<double> side(min_side, max_side);
  for (int i = 0; i < count; ++i) {
    const double x = pos(rng), y = pos(rng), h = side(rng);
    s.no_go_zones.push_back({"stub " + std::to_string(i),
                             site::NoGoKind::kOther,
                             {{x - h, y - h}, {x + h, y - h}, {x + h, y + h}, {x - h, y + h}}});
  }
  return s;
}

TEST(PathCollision, TheSweptFootprintOfEveryPlannedPathIsFree) {
  int planned = 0;
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    const auto map = mapping::Costmap::from_site(cluttered_site(seed), {}, {});
    HybridAStar planner(map, HybridAStarParams{});
    for (const auto& [start, goal] : sample_pairs(planner.checker(), 20, 2.0, seed)) {
      const auto r = planner.plan(start, goal);
      if (!r.ok()) continue;
      ++planned;
      double x = 0, y = 0;
      const int raw = first_swept_collision(map, r.path, &x, &y);
      EXPECT_EQ(raw, -1) << "seed " << seed << ": the raw path sweeps a lethal cell near (" << x
                         << ", " << y << ")";
      const auto smoothed = smooth(r.path, planner.checker(), 0.2);
      const int sm = first_swept_collision(map, smoothed, &x, &y);
      EXPECT_EQ(sm, -1) << "seed " << seed << ": the smoothed path sweeps a lethal cell near (" << x
                        << ", " << y << ")";
    }
  }
  EXPECT_GE(planned, 50);
}

TEST(PathCollision, WithoutReverseEveryPathDrivesForward) {
  const auto map = mapping::Costmap::from_site(cluttered_site(7), {}, {});
  HybridAStarParams p;
  p.allow_reverse = false;
  // The count below is the search's, not the machine's: forward-only
  // searches run long, and a sanitizer build is 3-5x slower.
  p.max_planning_time_s = 30.0;
  HybridAStar planner(map, p);
  int planned = 0;
  for (const auto& [start, goal] : sample_pairs(planner.checker(), 12, 2.0, 7)) {
    const auto r = planner.plan(start, goal);
    if (!r.ok()) continue;
    ++planned;
    for (const auto& q : r.path)
      ASSERT_FALSE(q.reverse) << "a reverse pose at " << q.x << ", " << q.y;
    EXPECT_EQ(first_swept_collision(map, r.path), -1);
  }
  EXPECT_GE(planned, 6);
}

// A straight path parallel to a wall: the clearance is the gap between the
// body's side and the wall, not the distance from its centre.
TEST(PathCollision, MeasuredClearanceIsFromTheFootprint) {
  mapping::Costmap map(0.0, 0.0, 120, 120, {}, {});
  map.add_no_go({{0.0, 4.01}, {6.0, 4.01}, {6.0, 6.0}, {0.0, 6.0}});  // wall from y = 4.01 up
  map.update();
  Path path;
  for (int i = 0; i <= 30; ++i) path.push_back({1.5 + 0.1 * i, 3.0, 0.0, false, 0.0});
  const auto m = measure(path, mapping::FootprintChecker(map, 72), 3.0);
  // Body side at y = 3.35; the first lethal cell centres at y = 4.025.
  EXPECT_NEAR(m.min_clearance_m, 4.025 - 3.35, 0.03);
}

// A robot that stopped with its front a centimetre from a wall (inside the
// padding every check adds, outside its true footprint) can still plan its
// way out (backing off); one that overlaps the wall cannot.
TEST(PathCollision, AStartANearContactAwayCanLeaveButAnOverlappingOneCannot) {
  mapping::Costmap map(0.0, 0.0, 120, 120, {}, {});
  map.add_no_go(
      {{0.0, 4.01}, {6.0, 4.01}, {6.0, 6.0}, {0.0, 6.0}});  // lethal centres from y = 4.025
  map.update();
  HybridAStar planner(map, {});
  const geometry::Pose2 goal{3.0, 1.5, 0.0};
  const double north = 0.5 * geometry::kPi;
  // Facing the wall, the front 1 cm below its first cell centres.
  const auto near = planner.plan({3.0, 4.015 - 0.45, north}, goal);
  ASSERT_TRUE(near.ok()) << to_string(near.status) << ": " << near.message;
  EXPECT_EQ(first_swept_collision(map, near.path), -1);
  // The front over the first row of wall cells.
  EXPECT_EQ(planner.plan({3.0, 4.05 - 0.45, north}, goal).status, PlanStatus::kStartInCollision);
}

}  // namespace
}  // namespace we::planning
