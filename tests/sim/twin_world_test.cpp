// The twin's world: terrain under the tracks, slip on soft ground, contacts
// with obstacles and no-go zones, the gimbal, scripted routes, determinism.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "robot/geometry/angles.hpp"
#include "robot/sim/route_runner.hpp"
#include "robot/sim/twin.hpp"
#include "tests/sim/twin_test_rig.hpp"

namespace we::sim {
namespace {

using test::drive;
using time::Time;

site::Site open_site() {
  site::Site s = test::bare_site();
  s.no_go_zones.push_back(
      {"boundary", site::NoGoKind::kBoundary, {{-20, -20}, {20, -20}, {20, 20}, {-20, 20}}});
  return s;
}

// Fraction of the encoder (no-slip) yaw rate the body does not turn, in a
// steady turn with the given motor set-points.
double yaw_deficit(const TwinParams& p, const site::Site& site, double left, double right) {
  Twin twin(p, {}, {0, 0, 0}, site);
  Time now{0};
  drive(twin, now, 2.0, left, right);
  const kinematics::TrackedKinematics k({});
  const double wz_encoders = k.forward(left, right).wz;
  return 1.0 - twin.ground_truth().twist.wz / wz_encoders;
}

TEST(TwinSlip, TurnSlipGrowsWithTheTurnRateAndOnSoftGround) {
  TwinParams p;
  p.slip.icr_factor = 1.25;
  p.slip.turn_slip_per_rps = 0.03;
  auto site = open_site();
  const double slow = yaw_deficit(p, site, 1000, 1400);
  const double fast = yaw_deficit(p, site, 600, 1800);
  EXPECT_GT(slow, 0.19);  // 1 - 1/1.25 = 0.2 from the ICR shift alone
  EXPECT_GT(fast, slow + 0.01);
  site.sim.ground.push_back(
      {"bog", site::GroundKind::kSoft, {{-5, -5}, {5, -5}, {5, 5}, {-5, 5}}, 2.0, 0.05});
  const double soft = yaw_deficit(p, site, 1000, 1400);
  EXPECT_GT(soft, slow + 0.1);
}

TEST(TwinTerrain, TheBodyFollowsASlopeInRollAndPitch) {
  TwinParams p;
  auto site = open_site();
  site.sim.slope_north = 0.10;  // rises 10 cm per metre to the north
  // Facing north (nose up-hill): pitch is negative in REP-103.
  Twin north(p, {}, {0, 0, geometry::deg_to_rad(90.0)}, site);
  EXPECT_NEAR(north.ground_truth().pitch_rad, -std::atan(0.10), 1e-6);
  EXPECT_NEAR(north.ground_truth().roll_rad, 0.0, 1e-6);
  // Facing east: the left (north) side is higher, roll is positive.
  Twin east(p, {}, {0, 2.0, 0}, site);
  EXPECT_NEAR(east.ground_truth().roll_rad, std::atan(0.10), 1e-6);
  EXPECT_NEAR(east.ground_truth().z_m, 0.2, 1e-6);
  // The IMU feels gravity in the tilted body: x reads +g sin(slope) up-hill.
  Time now{0};
  north.step(now);
  now += std::chrono::milliseconds(4);
  north.step(now);
  const auto imu = north.imu()->poll();
  ASSERT_FALSE(imu.empty());
  EXPECT_NEAR(imu.back().specific_force.x(), 9.80665 * std::sin(std::atan(0.10)), 0.02);
  geometry::Rpy rpy = geometry::rpy_from_rotation(imu.back().orientation.toRotationMatrix());
  EXPECT_NEAR(rpy.pitch, -std::atan(0.10), geometry::deg_to_rad(0.2));
}

TEST(TwinTerrain, PeatBumpsStayWithinTheirAmplitudeAndTiltTheBody) {
  TwinParams p;
  p.terrain.bump_amplitude_m = 0.10;
  const auto site = open_site();
  Twin twin(p, {}, {-5, 0, 0}, site);
  Time now{0};
  double max_tilt = 0.0, max_z = 0.0;
  for (int i = 0; i < 40; ++i) {
    drive(twin, now, 0.5, 1400, 1400);
    const auto& t = twin.ground_truth();
    max_tilt = std::max({max_tilt, std::abs(t.roll_rad), std::abs(t.pitch_rad)});
    max_z = std::max(max_z, std::abs(t.z_m));
  }
  EXPECT_GT(max_tilt, geometry::deg_to_rad(1.0));
  EXPECT_LE(max_z, 0.10 + 1e-9);
  for (double x = -10; x <= 10; x += 0.37) {
    for (double y = -10; y <= 10; y += 0.41) EXPECT_LE(std::abs(twin.terrain().height(x, y)), 0.1);
  }
}

// Riding over the hummocks heaves the body, and the accelerometer feels it:
// the vertical specific force in map (through the true attitude) follows the
// second difference of the true height, around g.
TEST(TwinTerrain, TheAccelerometerFeelsTheHeaveOfTheBumps) {
  TwinParams p;
  p.terrain.bump_amplitude_m = 0.10;
  p.imu.accel_noise_g = 0.0;
  const auto site = open_site();
  Twin twin(p, {}, {-5, 0, 0}, site);
  Time now{0};
  drive(twin, now, 2.0, 1400, 1400);  // up to speed
  twin.imu()->poll();
  double z_prev = twin.ground_truth().z_m, vz_prev = 0.0, sum_err2 = 0.0, sum_heave2 = 0.0;
  int n = 0;
  for (int i = 0; i < 2000; ++i) {
    drive(twin, now, 0.004, 1400, 1400);
    const auto& t = twin.ground_truth();
    const double vz = (t.z_m - z_prev) / 0.004;
    const double az = (vz - vz_prev) / 0.004;
    z_prev = t.z_m;
    const bool settled = i > 1;
    vz_prev = vz;
    const auto imu = twin.imu()->poll();
    if (imu.empty() || !settled) continue;
    const geometry::Mat3 R =
        geometry::rotation_from_rpy({t.roll_rad, t.pitch_rad, t.T_map_base.yaw});
    const double f_up = (R * imu.back().specific_force).z() - 9.80665;
    sum_err2 += (f_up - az) * (f_up - az);
    sum_heave2 += az * az;
    ++n;
  }
  ASSERT_GT(n, 1000);
  EXPECT_GT(std::sqrt(sum_heave2 / n), 0.05);  // the bumps do heave the body [m/s^2]
  // What the IMU reports is that heave (the rest: the planar terms' small
  // vertical share through the tilt).
  EXPECT_LT(std::sqrt(sum_err2 / n), 0.2 * std::sqrt(sum_heave2 / n));
}

// The IMU is consistent with the motion it reports: its specific force,
// turned into map by the true attitude and less gravity, integrates to the
// true velocity through turns (the side drift starts and stops there) and
// over the bumps.
TEST(TwinImu, TheSpecificForceIntegratesToTheTrueVelocity) {
  TwinParams p;
  p.terrain.bump_amplitude_m = 0.10;
  p.slip.lateral_gain = 0.05;
  p.imu.accel_noise_g = 0.0;
  const auto site = open_site();
  Twin twin(p, {}, {-5, 0, 0}, site);
  Time now{0};
  drive(twin, now, 1.0, 1400, 1400);
  twin.imu()->poll();
  auto velocity = [](const GroundTruth& a, const GroundTruth& b, double dt) {
    return geometry::Vec3((b.T_map_base.x - a.T_map_base.x) / dt,
                          (b.T_map_base.y - a.T_map_base.y) / dt, (b.z_m - a.z_m) / dt);
  };
  GroundTruth before = twin.ground_truth();
  drive(twin, now, 0.004, 1400, 1400);
  twin.imu()->poll();
  geometry::Vec3 v_int = velocity(before, twin.ground_truth(), 0.004);
  // 4 s straight, then a left turn; the error is averaged over the turn's
  // last 0.4 s, once the side drift has built up.
  geometry::Vec3 err_sum = geometry::Vec3::Zero();
  for (int i = 0; i < 1800; ++i) {
    before = twin.ground_truth();
    drive(twin, now, 0.004, i < 1000 ? 1400 : 700, 1400);
    const geometry::Mat3 R =
        geometry::rotation_from_rpy({before.roll_rad, before.pitch_rad, before.T_map_base.yaw});
    for (const auto& m : twin.imu()->poll())
      v_int += (R * m.specific_force - geometry::Vec3(0, 0, 9.80665)) * 0.004;
    if (i >= 1700) err_sum += (v_int - velocity(before, twin.ground_truth(), 0.004)).cwiseAbs();
  }
  const geometry::Vec3 err = err_sum / 100.0;
  const double drift = std::abs(twin.ground_truth().vy);
  EXPECT_GT(drift, 0.005);                       // the turn does make the body drift sideways [m/s]
  EXPECT_LT(err.head<2>().norm(), 0.5 * drift);  // without the drift in it: about the drift
  EXPECT_LT(err.z(), 0.002);                     // [m/s]
}

// Driving into a bog the tracks sink 5 cm, over a fraction of a second: the
// body goes down, and the IMU feels a settling, not a shock.
TEST(TwinTerrain, TheTracksSinkIntoSoftGroundWithoutAShock) {
  TwinParams p;
  p.imu.accel_noise_g = 0.0;
  auto site = open_site();
  site.sim.ground.push_back(
      {"bog", site::GroundKind::kSoft, {{0, -5}, {10, -5}, {10, 5}, {0, 5}}, 1.5, 0.05});
  Twin twin(p, {}, {-1.5, 0, 0}, site);
  Time now{0};
  drive(twin, now, 1.0, 1400, 1400);  // up to speed, still outside
  ASSERT_EQ(twin.ground_truth().ground_zone, nullptr);
  const double z_before = twin.ground_truth().z_m;
  twin.imu()->poll();
  double worst = 0.0;
  for (int i = 0; i < 1000; ++i) {  // 4 s at about 0.5 m/s: into the bog after about 2 s
    drive(twin, now, 0.004, 1400, 1400);
    for (const auto& m : twin.imu()->poll())
      worst = std::max(worst, std::abs(m.specific_force.norm() - 9.80665));
  }
  ASSERT_NE(twin.ground_truth().ground_zone, nullptr);
  EXPECT_NEAR(twin.ground_truth().z_m, z_before - 0.05, 0.005);
  EXPECT_LT(worst, 1.0);  // [m/s^2]; sinking in one physics step was 3000
}

TEST(TwinContacts, APostStopsTheRobotAndCountsOneCollision) {
  auto site = open_site();
  site.sim.obstacles.push_back({"fence post", site::ObstacleKind::kPost, {2.0, 0.0}, 0.05, 1.2});
  Twin twin({}, {}, {0, 0, 0}, site);
  Time now{0};
  drive(twin, now, 8.0, 1000, 1000);  // 0.35 m/s for 8 s: would reach x = 2.8
  const auto& t = twin.ground_truth();
  EXPECT_EQ(t.collisions, 1);
  EXPECT_LT(t.T_map_base.x, 2.0 - 0.05 - 0.45 + 0.01);  // the front of the chassis at the post
  const auto events = twin.take_contacts();
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].kind, ContactEvent::Kind::kCollision);
  EXPECT_NE(events[0].what.find("fence post"), std::string::npos);
}

TEST(TwinContacts, VegetationAndNoGoZonesAreCountedOnEntryButDoNotBlock) {
  auto site = open_site();
  site.sim.obstacles.push_back({"reed", site::ObstacleKind::kVegetation, {2.0, 0.0}, 0.2, 1.4});
  site.no_go_zones.push_back({"pond", site::NoGoKind::kPond, {{4, -1}, {5, -1}, {5, 1}, {4, 1}}});
  site.rings.push_back({"R1", {7.0, 0.0}});
  Twin twin({}, {}, {0, 0, 0}, site);
  Time now{0};
  drive(twin, now, 26.0, 1000, 1000);  // 0.35 m/s: through the reed, the pond, over the collar
  const auto& t = twin.ground_truth();
  EXPECT_GT(t.T_map_base.x, 8.0);
  EXPECT_EQ(t.collisions, 2);  // the reed and the collar, once each
  EXPECT_EQ(t.no_go_entries, 1);
}

TEST(TwinContacts, LeavingTheBoundaryIsAnEntry) {
  const auto site = open_site();
  Twin twin({}, {}, {18.0, 0, 0}, site);
  Time now{0};
  drive(twin, now, 6.0, 1000, 1000);
  EXPECT_EQ(twin.ground_truth().no_go_entries, 1);
}

TEST(TwinGimbal, TheChamberHangsPlumbSoATiltedBodySwingsItSideways) {
  TwinParams p;
  auto site = open_site();
  site.sim.slope_north = 0.2;
  Twin twin(p, {}, {0, 0, 0}, site);  // facing east, rolled left-up by atan(0.2)
  Time now{0};
  twin.step(now);
  twin.step(now + std::chrono::milliseconds(4));
  const auto& t = twin.ground_truth();
  // The pivot sits rim height + chamber height above base_link; a roll of
  // phi moves it sideways by that height times sin(phi), to the low (right) side.
  const double pivot = p.lift.rim_height_at_top_m + p.chamber_height_m;
  EXPECT_NEAR(t.p_map_chamber.x(), p.tcp_offset_x_m, 1e-6);
  EXPECT_NEAR(t.p_map_chamber.y(), -pivot * std::sin(std::atan(0.2)), 0.01);
}

// The site file is a survey: the true collars lie off it by the profile's
// sigma, per axis, seeded; the chamber meets the true collar, not the
// surveyed one. With sigma 0 the world is the survey.
TEST(TwinWorld, TheTrueCollarsLieOffTheSurveyByItsSigmaAndTheChamberMeetsTheTrueOne) {
  site::Site survey = open_site();
  for (int i = 0; i < 400; ++i)
    survey.rings.push_back({"R" + std::to_string(i), {-10.0 + (i % 20), -10.0 + (i / 20)}});
  auto offsets = [&](std::uint64_t seed, double sigma) {
    TwinParams p;
    p.seed = seed;
    p.ring_survey_sigma_m = sigma;
    const Twin twin(p, {}, {0, 0, 0}, survey);
    std::vector<geometry::Vec2> d;
    for (std::size_t i = 0; i < survey.rings.size(); ++i)
      d.push_back(twin.world().rings[i].p_map - survey.rings[i].p_map);
    return d;
  };
  const auto a = offsets(1, 0.015);
  double sx = 0.0, sy = 0.0, mx = 0.0, my = 0.0;
  for (const auto& d : a) {
    mx += d.x() / a.size();
    my += d.y() / a.size();
    sx += d.x() * d.x() / a.size();
    sy += d.y() * d.y() / a.size();
  }
  EXPECT_NEAR(std::sqrt(sx), 0.015, 0.0015);
  EXPECT_NEAR(std::sqrt(sy), 0.015, 0.0015);
  EXPECT_NEAR(mx, 0.0, 0.0025);
  EXPECT_NEAR(my, 0.0, 0.0025);
  EXPECT_EQ(offsets(1, 0.015), a);  // seeded
  EXPECT_NE(offsets(2, 0.015), a);
  for (const auto& d : offsets(1, 0.0)) EXPECT_EQ(d, geometry::Vec2::Zero());

  // The chamber hangs over the survey of R0; the twin measures it from the true R0.
  TwinParams p;
  p.seed = 3;
  p.ring_survey_sigma_m = 0.03;
  site::Site one = open_site();
  one.rings.push_back({"R0", {2.0, 1.0}});
  Twin twin(p, {}, {2.0 - p.tcp_offset_x_m, 1.0, 0.0}, one);
  twin.step(Time{0});
  twin.step(Time{0} + std::chrono::milliseconds(4));
  const auto& t = twin.ground_truth();
  const double true_offset = (twin.world().rings[0].p_map - one.rings[0].p_map).norm();
  ASSERT_GT(true_offset, 0.005);
  EXPECT_NEAR((t.p_map_chamber - one.rings[0].p_map).norm(), 0.0, 1e-3);
  EXPECT_NEAR(t.tcp_radial_error_m, true_offset, 1e-3);
}

TEST(ScriptedRoute, Loop7mIsAClosedSevenMetreLoop) {
  const auto route = scripted_route("loop7m", {1.0, 2.0, 0.3});
  ASSERT_GT(route.size(), 100u);
  double length = 0.0;
  for (std::size_t i = 0; i < route.size(); ++i)
    length += (route[(i + 1) % route.size()] - route[i]).norm();
  EXPECT_NEAR(length, 7.0, 0.01);
  EXPECT_NEAR(route.front().x(), 1.0, 1e-12);
  EXPECT_TRUE(scripted_route("figure8", {}).empty());
}

// The true trajectory of a 20 s outdoor-like run, every physics step.
std::vector<double> trajectory(std::uint64_t seed) {
  TwinParams p;
  p.seed = seed;
  p.terrain.bump_amplitude_m = 0.1;
  p.slip = {1.25, 0.03, 0.01, 0.05, 0.03};
  const auto site = open_site();
  Twin twin(p, {}, {0, 0, 0}, site);
  std::vector<double> out;
  RouteObserver obs;
  obs.on_step = [&](const GroundTruth& t) {
    out.insert(out.end(), {t.T_map_base.x, t.T_map_base.y, t.T_map_base.yaw, t.z_m, t.roll_rad});
  };
  const auto stats = run_route(twin, kinematics::TrackedKinematics({}),
                               scripted_route("loop7m", {0, 0, 0}), 20.0, {}, obs);
  EXPECT_EQ(stats.physics_steps, 5001u);
  EXPECT_GT(stats.gnss_bytes, 0u);
  return out;
}

TEST(TwinDeterminism, SameSeedGivesABitIdenticalTrajectoryAnotherSeedADifferentOne) {
  const auto a = trajectory(7);
  const auto b = trajectory(7);
  const auto c = trajectory(8);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(double)), 0);
  ASSERT_EQ(a.size(), c.size());
  EXPECT_NE(std::memcmp(a.data(), c.data(), a.size() * sizeof(double)), 0);
}

TEST(ScriptedRoute, TheDriverCompletesLapsOfLoop7m) {
  const auto site = open_site();
  Twin twin({}, {}, {0, 0, 0}, site);
  const auto stats = run_route(twin, kinematics::TrackedKinematics({}),
                               scripted_route("loop7m", {0, 0, 0}), 60.0, {});
  // 0.5 m/s for 60 s is 30 m, a little over four laps of 7 m (slower in the turns).
  EXPECT_GE(stats.laps, 3);
  EXPECT_NEAR(twin.ground_truth().distance_m, 29.0, 2.0);
  EXPECT_EQ(twin.ground_truth().collisions, 0);
}

}  // namespace
}  // namespace we::sim

namespace we::sim {
namespace {

TEST(TwinBattery, StopAndGoLastsAboutFourAndAHalfHours) {
  // The paper's working pattern: 30 s driving at 0.4 m/s to the next ring,
  // two minutes parked (lowering, closure, raising), over and over.
  Twin twin({}, {}, {0, 0, 0}, open_site());
  Time now{0};
  const kinematics::TrackedKinematics k({});
  const auto rpm = k.inverse({0.4, 0.0});
  for (int cycle = 0; cycle < 4; ++cycle) {
    drive(twin, now, 30.0, rpm.left, rpm.right);
    drive(twin, now, 120.0, 0.0, 0.0);
  }
  const double used = 1.0 - twin.battery().poll()->state_of_charge;
  const double hours = time::to_seconds(now) / used / 3600.0;
  EXPECT_GT(hours, 4.0);
  EXPECT_LT(hours, 5.0);
}

}  // namespace
}  // namespace we::sim
