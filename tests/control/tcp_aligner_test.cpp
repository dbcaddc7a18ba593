#include "robot/control/tcp_aligner.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "robot/geometry/angles.hpp"

namespace we::control {
namespace {

// The aligner on an ideal unicycle at 30 Hz; `scale` is what the tracks
// deliver of the commanded speed (slip), which odometry does not see.
struct Result {
  AlignState state = AlignState::kIdle;
  geometry::Pose2 truth;
  double seconds = 0.0;
  bool reversed = false;
};

Result align(TcpAligner& a, geometry::Pose2 start, const geometry::Vec2& ring, double scale = 1.0) {
  Result r;
  geometry::Pose2 odom = start;  // what the robot believes
  r.truth = start;
  a.start(ring, 0.05, 0.0);
  const double dt = 1.0 / 30.0;
  for (int k = 0; k < 3000; ++k) {
    const auto out = a.update(geometry::to_isometry(odom), k * dt);
    r.state = out.state;
    if (out.state != AlignState::kAligning) break;
    r.reversed = r.reversed || out.cmd.vx < 0.0;
    odom = kinematics::integrate(odom, out.cmd, dt);
    r.truth = kinematics::integrate(r.truth, {out.cmd.vx * scale, out.cmd.wz}, dt);
    r.seconds = k * dt;
  }
  return r;
}

geometry::Vec2 tcp(const geometry::Pose2& p, double d = 0.6) {
  return {p.x + d * std::cos(p.yaw), p.y + d * std::sin(p.yaw)};
}

TEST(TcpAligner, ConvergesFrom45CentimetresWithinTheTolerance) {
  TcpAligner a({});
  const auto r = align(a, {0.0, 0.0, 0.0}, {1.05, 0.0});
  EXPECT_EQ(r.state, AlignState::kAligned);
  EXPECT_LT((tcp(r.truth) - geometry::Vec2(1.05, 0.0)).norm(), 0.0015);  // settles to 1 mm
  EXPECT_LT(r.seconds, 15.0);
}

TEST(TcpAligner, MovesTheTcpSidewaysByTurningAndBacksUpWhenPast) {
  TcpAligner a({});
  // 4 cm to the left of the chamber's line.
  auto r = align(a, {0.0, 0.0, 0.0}, {1.05, 0.04});
  EXPECT_EQ(r.state, AlignState::kAligned);
  EXPECT_LT((tcp(r.truth) - geometry::Vec2(1.05, 0.04)).norm(), 0.003);
  EXPECT_GT(r.truth.yaw, 0.0);  // it turned left to put the TCP there
  // The ring 5 cm behind the chamber: reverse, do not turn round.
  r = align(a, {0.0, 0.0, 0.0}, {0.55, 0.0});
  EXPECT_EQ(r.state, AlignState::kAligned);
  EXPECT_TRUE(r.reversed);
  EXPECT_LT(std::abs(r.truth.yaw), 0.01);
}

TEST(TcpAligner, OdometryThatMissesSlipLandsShortByTheSlip) {
  // The aligner trusts odometry (no GNSS in the last 45 cm): 3 % slip that
  // odometry does not see leaves the TCP 3 % of the way short. Perception
  // feeding fresh ring positions (retarget) is what removes it on the robot.
  TcpAligner a({});
  const auto r = align(a, {0.0, 0.0, 0.0}, {1.05, 0.0}, 0.97);
  EXPECT_EQ(r.state, AlignState::kAligned);
  EXPECT_NEAR(1.05 - tcp(r.truth).x(), 0.03 * 0.45, 0.002);
}

TEST(TcpAligner, PredictsWhereTheHangingChamberLandsOnASlope) {
  TcpAlignerParams on;
  TcpAlignerParams off;
  off.gravity_correction = false;
  TcpAligner with(on), without(off);
  with.start({1.0, 0.0}, 0.05, 0.0);
  without.start({1.0, 0.0}, 0.05, 0.0);
  // Nose up 10 deg (REP-103: negative pitch): the pivot, 0.30 m above
  // base_link at touch-down, swings back by 0.30 sin(10 deg).
  const auto T = geometry::make_isometry({0, 0, 0}, {0.0, -geometry::deg_to_rad(10.0), 0.0});
  const double pitch = geometry::deg_to_rad(10.0);
  const auto p_on = with.predicted_tcp(T);
  const auto p_off = without.predicted_tcp(T);
  EXPECT_NEAR(p_off.x(), 0.60, 1e-12);
  EXPECT_NEAR(p_on.x(), 0.60 * std::cos(pitch) - 0.30 * std::sin(pitch), 1e-9);
}

TEST(TcpAligner, TimesOut) {
  TcpAlignerParams p;
  p.timeout_s = 1.0;
  TcpAligner a(p);
  const auto r = align(a, {0.0, 0.0, 0.0}, {3.0, 0.0});
  EXPECT_EQ(r.state, AlignState::kTimeout);
}

}  // namespace
}  // namespace we::control
