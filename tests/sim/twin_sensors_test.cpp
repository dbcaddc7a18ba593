#include <gtest/gtest.h>

#include <cmath>

#include "robot/geometry/angles.hpp"
#include "robot/hal/drivers/gnss_decoder.hpp"
#include "robot/sim/twin.hpp"
#include "tests/sim/twin_test_rig.hpp"

namespace we::sim {
namespace {

using test::drive;
using time::Time;

TEST(TwinGnss, EmitsUbxThatTheRealDecoderReadsWithValidChecksums) {
  const auto site = test::bare_site();
  TwinParams p;
  p.gnss.outages = {{10.0, 12.0}};
  Twin twin(p, {}, {3.0, 4.0, geometry::deg_to_rad(30.0)}, site);
  hal::drivers::GnssDecoder dec;
  const geometry::LocalTangentPlane ltp(site.datum);
  Time now{0};
  std::vector<hal::drivers::UbxNavPvt> pvts;
  std::vector<hal::drivers::UbxRelPosNed> rels;
  for (int i = 0; i < 15 * 250; ++i) {
    twin.step(now);
    now += std::chrono::milliseconds(4);
    for (const auto& m : dec.feed(twin.gnss()->read())) {
      if (const auto* x = std::get_if<hal::drivers::UbxNavPvt>(&m)) pvts.push_back(*x);
      if (const auto* x = std::get_if<hal::drivers::UbxRelPosNed>(&m)) rels.push_back(*x);
    }
  }
  EXPECT_EQ(dec.stats().checksum_failures, 0u);
  EXPECT_EQ(dec.stats().bytes_skipped, 0u);
  ASSERT_EQ(pvts.size(), 75u);  // 5 Hz for 15 s
  ASSERT_EQ(rels.size(), 75u);
  // The main antenna sits 0.30 m behind base_link: at 30 deg yaw from (3, 4).
  const geometry::Vec3 truth(3.0 - 0.30 * std::cos(geometry::deg_to_rad(30.0)),
                             4.0 - 0.30 * std::sin(geometry::deg_to_rad(30.0)), 0.65);
  int fixed = 0;
  double sum_e = 0.0;
  for (std::size_t i = 0; i < pvts.size(); ++i) {
    const double t = 0.2 * static_cast<double>(i);
    if (t >= 10.0 && t < 12.0) {
      EXPECT_EQ(pvts[i].fix_type, 0) << t;
      EXPECT_FALSE(rels[i].rel_pos_valid());
      continue;
    }
    ++fixed;
    EXPECT_EQ(pvts[i].carr_soln, 2);
    const auto p_map = ltp.to_map({pvts[i].lat_deg, pvts[i].lon_deg, pvts[i].height_m});
    EXPECT_LT((p_map - truth).head<2>().norm(), 5 * 0.015 * std::sqrt(2.0));
    sum_e += p_map.x() - truth.x();
    // Heading of the moving-base vector (NED, from north) = pi/2 - yaw.
    EXPECT_NEAR(geometry::angle_diff(geometry::deg_to_rad(90.0 - rels[i].heading_deg),
                                     geometry::deg_to_rad(30.0)),
                0.0, geometry::deg_to_rad(5 * rels[i].acc_heading_deg));
    EXPECT_TRUE(rels[i].heading_valid());
    EXPECT_NEAR(rels[i].length_m, 0.60, 0.05);
  }
  EXPECT_EQ(fixed, 65);
  EXPECT_NEAR(sum_e / fixed, 0.0, 0.01);  // unbiased
}

TEST(TwinImu, MeasuresGravityAndTheTurnRateWithItsBias) {
  TwinParams p;
  p.imu.gyro_bias_dps = 0.2;  // large enough to see in 2 s of samples
  Twin twin(p, {}, {0.0, 0.0, 0.0}, test::bare_site());
  Time now{0};
  drive(twin, now, 2.0, 0.0, 0.0);
  auto rest = twin.imu()->poll();
  ASSERT_NEAR(static_cast<double>(rest.size()), 500.0, 1.0);
  double fz = 0.0, gz = 0.0;
  for (const auto& s : rest) {
    fz += s.specific_force.z();
    gz += s.angular_velocity.z();
  }
  EXPECT_NEAR(fz / rest.size(), 9.80665, 0.01);
  // 500 samples of 0.095 deg/s noise average to 0.004 deg/s (1 sigma); the
  // bias is 0.2 deg/s (1 sigma) here, so a gyro without it fails.
  const double bias = twin.ground_truth().gyro_bias.z();
  ASSERT_GT(std::abs(bias), geometry::deg_to_rad(0.03));
  EXPECT_NEAR(gz / rest.size(), bias, geometry::deg_to_rad(0.015));
  drive(twin, now, 4.0, -600.0, 600.0);  // turn on the spot
  const auto turning = twin.imu()->poll();
  const double wz = twin.ground_truth().twist.wz;
  ASSERT_GT(std::abs(wz), 0.1);
  EXPECT_NEAR(turning.back().angular_velocity.z(), wz, geometry::deg_to_rad(0.5));
}

TEST(TwinSlip, GrowsWithTurnRateAndTheIcrFactor) {
  auto heading_error_after_turn = [](double icr, double left, double right) {
    TwinParams p;
    p.slip.icr_factor = icr;
    const kinematics::TrackedKinematicsParams k;
    Twin twin(p, k, {0.0, 0.0, 0.0}, test::bare_site());
    Time now{0};
    drive(twin, now, 5.0, left, right);
    // What the encoders say the body turned, against what it really turned.
    const kinematics::TrackedKinematics kin(k);
    const double wz_kin =
        kin.forward(twin.ground_truth().left_motor_rpm, twin.ground_truth().right_motor_rpm).wz;
    return std::abs(wz_kin - twin.ground_truth().twist.wz);
  };
  EXPECT_NEAR(heading_error_after_turn(1.0, 300, 900), 0.0, 1e-9);  // ideal tracks
  const double gentle = heading_error_after_turn(1.25, 500, 700);
  const double sharp = heading_error_after_turn(1.25, 300, 900);
  EXPECT_GT(gentle, 0.0);
  EXPECT_GT(sharp, 2.5 * gentle);
  EXPECT_NEAR(heading_error_after_turn(1.25, 600, 600), 0.0, 1e-9);  // straight: no turn slip
}

TEST(TwinSlip, LongitudinalSlipShortensTheDistance) {
  TwinParams p;
  p.slip.longitudinal_slip = 0.1;
  Twin twin(p, {}, {0.0, 0.0, 0.0}, test::bare_site());
  Time now{0};
  drive(twin, now, 10.0, 900, 900);
  const kinematics::TrackedKinematics kin({});
  const double commanded = kin.track_speed(900) * 10.0;
  EXPECT_NEAR(twin.ground_truth().T_map_base.x / commanded, 0.9, 0.02);
}

TEST(TwinDeterminism, SameSeedSameTruthAndSensors) {
  auto run = [](std::uint64_t seed) {
    TwinParams p;
    p.seed = seed;
    p.slip = {1.2, 0.03, 0.01, 0.05};
    Twin twin(p, {}, {0.0, 0.0, 0.0}, test::bare_site());
    Time now{0};
    drive(twin, now, 10.0, 400, 800);
    const auto bytes = twin.gnss()->read();
    return std::make_pair(twin.ground_truth().T_map_base.x, bytes);
  };
  const auto a = run(9), b = run(9), c = run(10);
  EXPECT_EQ(a.first, b.first);
  EXPECT_EQ(a.second, b.second);
  EXPECT_NE(a.first, c.first);
}

}  // namespace
}  // namespace we::sim
