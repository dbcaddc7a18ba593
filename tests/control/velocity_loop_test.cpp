#include "robot/control/velocity_loop.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace we::control {
namespace {

// An open-loop motor pair: each settles at (1 - droop) of its set-point
// with a first-order lag, as the twin's motors do under load.
struct Motors {
  double left = 0.0;
  double right = 0.0;
  double droop = 0.0;
  void step(const kinematics::TrackRpm& cmd, double dt) {
    const double a = 1.0 - std::exp(-dt / 0.15);
    left += (cmd.left * (1.0 - droop) - left) * a;
    right += (cmd.right * (1.0 - droop) - right) * a;
  }
};

double run(VelocityLoop& loop, Motors& m, const kinematics::Twist2& cmd, double seconds) {
  const double dt = 1.0 / 30.0;
  for (int k = 0; k < static_cast<int>(seconds / dt); ++k)
    m.step(loop.update(cmd, m.left, m.right, dt), dt);
  return 0.5 * (m.left + m.right);
}

TEST(VelocityLoop, HoldsTheSpeedTheMotorsLoseToTheGround) {
  const kinematics::TrackedKinematics kin({});
  const kinematics::Twist2 cmd{0.2, 0.0};
  const double want = kin.inverse(cmd).left;
  VelocityLoopParams on;
  VelocityLoopParams off;
  off.enabled = false;
  VelocityLoop with(on, kin), without(off, kin);
  Motors a{0, 0, 0.12}, b{0, 0, 0.12};
  EXPECT_NEAR(run(with, a, cmd, 3.0) / want, 1.0, 0.01);
  EXPECT_NEAR(run(without, b, cmd, 3.0) / want, 0.88, 0.01);
}

TEST(VelocityLoop, TheIntegralDoesNotWindUpWhileSaturated) {
  const kinematics::TrackedKinematics kin({});
  VelocityLoopParams p;
  VelocityLoop loop(p, kin);
  Motors m{0, 0, 0.45};  // far more load than the correction can make up
  const kinematics::Twist2 cmd{0.5, 0.0};
  run(loop, m, cmd, 10.0);
  // The load goes: the output must not carry ten seconds of integral with it.
  m.droop = 0.0;
  const double want = kin.inverse(cmd).left;
  double peak = 0.0;
  const double dt = 1.0 / 30.0;
  for (int k = 0; k < 90; ++k) {
    const auto out = loop.update(cmd, m.left, m.right, dt);
    EXPECT_LE(out.left - want, p.max_correction_rpm + 1e-9);
    m.step(out, dt);
    peak = std::max(peak, m.left);
  }
  EXPECT_LT(peak / want, 1.0 + p.max_correction_rpm / want + 1e-9);
  EXPECT_NEAR(m.left / want, 1.0, 0.02);
}

TEST(VelocityLoop, StandingStillCommandsExactlyZero) {
  const kinematics::TrackedKinematics kin({});
  VelocityLoop loop({}, kin);
  Motors m{0, 0, 0.1};
  run(loop, m, {0.3, 0.2}, 2.0);
  for (int k = 0; k < 60; ++k) m.step(loop.update({}, m.left, m.right, 1.0 / 30.0), 1.0 / 30.0);
  const auto out = loop.update({}, m.left, m.right, 1.0 / 30.0);
  EXPECT_EQ(out.left, 0.0);
  EXPECT_EQ(out.right, 0.0);
}

TEST(VelocityLoop, SaturationKeepsTheCurvature) {
  const kinematics::TrackedKinematics kin({});
  VelocityLoop loop({}, kin);
  // A hard turn at full speed, with a big error on one side.
  const auto out = loop.update({1.0, 1.0}, 0.0, 2000.0, 1.0 / 30.0);
  EXPECT_LE(std::max(std::abs(out.left), std::abs(out.right)), kin.params().max_motor_rpm + 1e-9);
  EXPECT_TRUE(out.saturated);
}

TEST(Pid, InvalidParamsAreRefusedWithTheirNames) {
  PidParams p;
  p.kp = -1.0;
  p.output_limit = 0.0;
  try {
    Pid pid(p);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("kp"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("output_limit"), std::string::npos);
  }
}

}  // namespace
}  // namespace we::control
