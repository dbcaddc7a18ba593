#include "robot/control/regulated_pure_pursuit.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "robot/geometry/angles.hpp"
#include "robot/mapping/costmap.hpp"

namespace we::control {
namespace {

using geometry::kPi;
using planning::Path;
using planning::PathPose;

// Poses every 2 cm along a parametric curve, headings from the tangent.
template <class F>
Path curve(F f, double length, bool reverse = false) {
  Path p;
  const int n = static_cast<int>(length / 0.02);
  for (int i = 0; i <= n; ++i) {
    const auto [x, y] = f(length * i / n);
    p.push_back({x, y, 0.0, reverse, 0.0});
  }
  for (std::size_t i = 0; i < p.size(); ++i) {
    const auto& a = p[i == 0 ? 0 : i - 1];
    const auto& b = p[i + 1 < p.size() ? i + 1 : i];
    p[i].yaw = std::atan2(b.y - a.y, b.x - a.x) + (reverse ? kPi : 0.0);
  }
  return p;
}

// Distance from a point to the path's polyline.
double distance_to(const Path& path, double x, double y) {
  double best = 1e9;
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    const double ax = path[i].x, ay = path[i].y;
    const double dx = path[i + 1].x - ax, dy = path[i + 1].y - ay;
    const double len2 = dx * dx + dy * dy;
    const double t = len2 > 0 ? std::clamp(((x - ax) * dx + (y - ay) * dy) / len2, 0.0, 1.0) : 0.0;
    best = std::min(best, std::hypot(ax + t * dx - x, ay + t * dy - y));
  }
  return best;
}

// The controller's commands on an ideal unicycle at its 30 Hz.
struct Tracked {
  geometry::Pose2 pose;
  double max_error = 0.0;  // after the first `settle_m` of travel
  double max_speed = 0.0;
  double travelled = 0.0;
  bool reached = false;
  int state_changes_near_goal = 0;
  std::vector<RppOutput> outputs;
};

Tracked drive(RegulatedPurePursuit& rpp, const Path& path, geometry::Pose2 start, double seconds,
              double settle_m = 0.5) {
  Tracked r;
  r.pose = start;
  const double dt = 1.0 / 30.0;
  RppState last = RppState::kIdle;
  for (int k = 0; k < static_cast<int>(seconds / dt); ++k) {
    const auto out = rpp.compute(r.pose, dt);
    r.outputs.push_back(out);
    if (out.state == RppState::kReached) {
      r.reached = true;
      break;
    }
    const auto before = r.pose;
    r.pose = kinematics::integrate(r.pose, out.cmd, dt);
    r.travelled += std::hypot(r.pose.x - before.x, r.pose.y - before.y);
    r.max_speed = std::max(r.max_speed, std::abs(out.cmd.vx));
    if (r.travelled > settle_m)
      r.max_error = std::max(r.max_error, distance_to(path, r.pose.x, r.pose.y));
    const double to_goal = std::hypot(path.back().x - r.pose.x, path.back().y - r.pose.y);
    if (to_goal < 0.3 && out.state != last) ++r.state_changes_near_goal;
    last = out.state;
  }
  return r;
}

TEST(RegulatedPurePursuit, TracksAStraightLineFromTenCentimetresOff) {
  RegulatedPurePursuit rpp({});
  const auto path = curve([](double s) { return std::pair{s, 0.0}; }, 4.0);
  rpp.set_path(path);
  const auto r = drive(rpp, path, {0.0, 0.10, 0.0}, 60.0, 1.0);
  EXPECT_TRUE(r.reached);
  EXPECT_LT(r.max_error, 0.01);
  EXPECT_NEAR(r.max_speed, 0.20, 0.005);  // the paper's cruise speed
  EXPECT_LT(std::hypot(r.pose.x - 4.0, r.pose.y), 0.05);
  EXPECT_LT(std::abs(geometry::angle_diff(r.pose.yaw, 0.0)), 0.035);
}

TEST(RegulatedPurePursuit, TracksAnArcAndAnSCurve) {
  const double radius = 1.0;
  const auto arc = curve(
      [&](double s) {
        return std::pair{radius * std::sin(s / radius), radius * (1.0 - std::cos(s / radius))};
      },
      0.5 * kPi * radius);
  RegulatedPurePursuit rpp({});
  rpp.set_path(arc);
  const auto a = drive(rpp, arc, {0.0, 0.0, 0.0}, 60.0, 0.0);
  EXPECT_TRUE(a.reached);
  EXPECT_LT(a.max_error, 0.03) << "arc";

  // Two opposite arcs of 0.8 m radius.
  const double r2 = 0.8;
  const double half = 0.5 * kPi * r2;
  const auto s_curve = curve(
      [&](double s) {
        if (s <= half) return std::pair{r2 * std::sin(s / r2), r2 * (1.0 - std::cos(s / r2))};
        const double u = (s - half) / r2;
        return std::pair{r2 + r2 * (1.0 - std::cos(u)), r2 + r2 * std::sin(u)};
      },
      2.0 * half);
  rpp.set_path(s_curve);
  const auto b = drive(rpp, s_curve, {0.0, 0.0, 0.0}, 60.0, 0.0);
  EXPECT_TRUE(b.reached);
  EXPECT_LT(b.max_error, 0.05) << "S-curve";
  // Curvature regulation: on the 0.8 m arcs (below the 0.9 m radius) the
  // speed falls to 0.2 x 0.8 / 0.9; at the inflection it is back at 0.2.
  double slowest = 1.0;
  for (std::size_t k = 45; k < b.outputs.size(); ++k)  // after the start's acceleration
    if (b.outputs[k].distance_left_m > 0.5)            // before the approach slows it
      slowest = std::min(slowest, b.outputs[k].cmd.vx);
  EXPECT_NEAR(slowest, 0.2 * 0.8 / 0.9, 0.02);
  EXPECT_NEAR(b.max_speed, 0.20, 0.005);
}

TEST(RegulatedPurePursuit, PivotsWhenTheCarrotIs45DegreesOffAndDrivesBelow) {
  const auto path = curve([](double s) { return std::pair{s, 0.0}; }, 3.0);
  for (const double deg : {50.0, 40.0}) {
    RegulatedPurePursuit rpp({});
    rpp.set_path(path);
    const auto out = rpp.compute({0.0, 0.0, geometry::deg_to_rad(deg)}, 1.0 / 30.0);
    if (deg >= 45.0) {
      EXPECT_EQ(out.state, RppState::kRotatingToPath) << deg;
      EXPECT_EQ(out.cmd.vx, 0.0);
      EXPECT_LT(out.cmd.wz, 0.0);  // turning right, towards the path
    } else {
      EXPECT_EQ(out.state, RppState::kFollowing) << deg;
      EXPECT_GT(out.cmd.vx, 0.0);
    }
  }
}

TEST(RegulatedPurePursuit, TheCarrotIsOnThePathAtTheLookaheadDistance) {
  RegulatedPurePursuit rpp({});
  const auto path = curve([](double s) { return std::pair{s, 0.02 * s}; }, 4.0);
  rpp.set_path(path);
  const geometry::Pose2 pose{0.5, -0.05, 0.0};
  const auto out = rpp.compute(pose, 1.0 / 30.0);
  EXPECT_NEAR((out.carrot - geometry::Vec2(pose.x, pose.y)).norm(), out.lookahead_m, 1e-9);
  EXPECT_LT(distance_to(path, out.carrot.x(), out.carrot.y()), 1e-9);  // interpolated, on it
  EXPECT_GT(out.carrot.x(), pose.x);
}

TEST(RegulatedPurePursuit, FollowsAReverseSegmentBackwardsThroughACusp) {
  // Forward 1.5 m along +x, then backing up along an arc of 1 m radius
  // towards +y, still facing about +x: the direction flags of a
  // Reeds-Shepp path.
  Path path = curve([](double s) { return std::pair{s, 0.0}; }, 1.5);
  const auto back = curve(
      [](double s) {
        return std::pair{1.5 - std::sin(s), 1.0 - std::cos(s)};
      },
      1.2, true);
  for (std::size_t i = 1; i < back.size(); ++i) path.push_back(back[i]);
  RegulatedPurePursuit rpp({});
  rpp.set_path(path);
  const auto r = drive(rpp, path, {0.0, 0.0, 0.0}, 120.0, 0.0);
  EXPECT_TRUE(r.reached);
  int forward = 0, backward = 0, sign_changes = 0;
  double last = 0.0;
  for (const auto& o : r.outputs) {
    if (o.cmd.vx > 1e-3) ++forward;
    if (o.cmd.vx < -1e-3) ++backward;
    if (std::abs(o.cmd.vx) > 1e-3) {
      if (last != 0.0 && (o.cmd.vx > 0) != (last > 0)) ++sign_changes;
      last = o.cmd.vx;
    }
  }
  EXPECT_GT(forward, 100);
  EXPECT_GT(backward, 100);
  EXPECT_EQ(sign_changes, 1);  // one cusp, no back-and-forth
  EXPECT_LT(std::hypot(r.pose.x - path.back().x, r.pose.y - path.back().y), 0.06);
  EXPECT_LT(r.max_error, 0.05);
}

TEST(RegulatedPurePursuit, NoOscillationAtTheGoal) {
  // Nav2 #3081 and #4937: a short lookahead at the goal flips between
  // rotating to the path and to the goal heading. Here the robot arrives
  // 4 cm beside the goal and must end, once, on its heading.
  RegulatedPurePursuit rpp({});
  const auto path = curve([](double s) { return std::pair{s, 0.0}; }, 2.0);
  rpp.set_path(path);
  const auto r = drive(rpp, path, {0.0, 0.04, 0.3}, 60.0);
  ASSERT_TRUE(r.reached);
  EXPECT_LE(r.state_changes_near_goal, 2);  // following -> rotating to the goal -> reached
  for (int k = 0; k < 30; ++k) {
    const auto out = rpp.compute(r.pose, 1.0 / 30.0);
    EXPECT_EQ(out.state, RppState::kReached);
    EXPECT_EQ(out.cmd.vx, 0.0);
    EXPECT_EQ(out.cmd.wz, 0.0);
  }
}

TEST(RegulatedPurePursuit, StopsBeforeAnObstacleOnTheArcAhead) {
  mapping::Costmap map(-1.0, -3.0, 160, 120, {}, {});
  map.add_obstacle_disc({3.0, 0.0}, 0.10);
  map.update();
  const mapping::FootprintChecker checker(map, 72);
  RegulatedPurePursuit rpp({});
  rpp.set_checker(&checker);
  const auto path = curve([](double s) { return std::pair{s, 0.0}; }, 5.0);
  rpp.set_path(path);
  Tracked r;
  r.pose = {0.0, 0.0, 0.0};
  bool blocked = false;
  for (int k = 0; k < 900 && !blocked; ++k) {
    const auto out = rpp.compute(r.pose, 1.0 / 30.0);
    blocked = out.state == RppState::kBlocked;
    ASSERT_FALSE(checker.collides(r.pose.x, r.pose.y, r.pose.yaw)) << "ran into it at " << r.pose.x;
    r.pose = kinematics::integrate(r.pose, out.cmd, 1.0 / 30.0);
  }
  EXPECT_TRUE(blocked);
  // Stopped about a second of travel short of touching it, not on it.
  EXPECT_LT(r.pose.x, 3.0 - 0.10 - 0.45);
  EXPECT_GT(r.pose.x, 1.5);
}

}  // namespace
}  // namespace we::control
