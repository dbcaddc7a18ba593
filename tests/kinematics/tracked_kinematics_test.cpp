#include "robot/kinematics/tracked_kinematics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace we::kinematics {
namespace {

TEST(TrackedKinematics, InverseMatchesThePapersEquations) {
  const TrackedKinematicsParams p{0.56, 0.10, 30.0, 3000.0};
  const TrackedKinematics k(p);
  const Twist2 cmd{0.3, 0.5};
  const auto rpm = k.inverse(cmd);
  // omega_L = (Vx - b/2 * w) / r in rad/s at the sprocket, times 30 at the motor.
  const double omega_l = (0.3 - 0.28 * 0.5) / 0.10;
  const double omega_r = (0.3 + 0.28 * 0.5) / 0.10;
  EXPECT_NEAR(rpm.left, omega_l * 60.0 / (2 * std::numbers::pi) * 30.0, 1e-9);
  EXPECT_NEAR(rpm.right, omega_r * 60.0 / (2 * std::numbers::pi) * 30.0, 1e-9);
  EXPECT_FALSE(rpm.saturated);
}

TEST(TrackedKinematics, ForwardInvertsInverse) {
  const TrackedKinematics k(TrackedKinematicsParams{});
  for (double vx : {-0.5, 0.0, 0.2, 0.7}) {
    for (double wz : {-1.0, 0.0, 0.3}) {
      const auto rpm = k.inverse({vx, wz});
      ASSERT_FALSE(rpm.saturated);
      const auto back = k.forward(rpm.left, rpm.right);
      EXPECT_NEAR(back.vx, vx, 1e-12);
      EXPECT_NEAR(back.wz, wz, 1e-12);
    }
  }
}

TEST(TrackedKinematics, SaturationKeepsCurvature) {
  const TrackedKinematics k(TrackedKinematicsParams{});
  const auto rpm = k.inverse({2.0, 1.0});  // far above 1.05 m/s
  EXPECT_TRUE(rpm.saturated);
  EXPECT_NEAR(std::max(std::abs(rpm.left), std::abs(rpm.right)), 3000.0, 1e-9);
  const auto back = k.forward(rpm.left, rpm.right);
  EXPECT_NEAR(back.wz / back.vx, 0.5, 1e-12);
  EXPECT_NEAR(k.max_speed(), 3000.0 / 30.0 * 2 * std::numbers::pi / 60.0 * 0.10, 1e-12);
}

TEST(TrackedKinematics, RejectsInvalidGeometryNamingTheField) {
  TrackedKinematicsParams p;
  p.track_separation_m = -1.0;
  p.gear_ratio = 0.0;
  try {
    TrackedKinematics k(p);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("track_separation_m"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("gear_ratio"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("-1"), std::string::npos);
  }
}

TEST(Integrate, DrivesAFullCircleBackToTheStart) {
  geometry::Pose2 p{1.0, 2.0, 0.3};
  const Twist2 tw{0.5, 0.5};  // radius 1 m, period 4 pi s
  const int steps = 1000;
  const double dt = 4 * std::numbers::pi / steps;
  for (int i = 0; i < steps; ++i) p = integrate(p, tw, dt);
  EXPECT_NEAR(p.x, 1.0, 1e-9);
  EXPECT_NEAR(p.y, 2.0, 1e-9);
  EXPECT_NEAR(p.yaw, 0.3, 1e-9);
}

TEST(Integrate, StraightLine) {
  const auto p = integrate({0.0, 0.0, std::numbers::pi / 2}, {1.0, 0.0}, 2.0);
  EXPECT_NEAR(p.x, 0.0, 1e-12);
  EXPECT_NEAR(p.y, 2.0, 1e-12);
}

}  // namespace
}  // namespace we::kinematics
