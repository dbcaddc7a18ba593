// The twin's error sources, each measured against its parameters: the GNSS
// receiver's correlated errors, carrier-solution states and latency, the
// IMU's bias walks, vibration and attitude filter, and the calibration draw.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <vector>

#include "robot/geometry/angles.hpp"
#include "robot/hal/drivers/gnss_decoder.hpp"
#include "robot/sim/sim_sensors.hpp"
#include "robot/sim/twin.hpp"
#include "tests/sim/twin_test_rig.hpp"

namespace we::sim {
namespace {

constexpr double kG = 9.80665;

// Only the correlated part of the error (no white noise, no spells).
GnssSimParams correlated_only() {
  GnssSimParams p;
  p.horizontal_sigma_m = p.vertical_sigma_m = p.relative_sigma_m = 0.0;
  p.velocity_sigma_mps = 0.0;
  p.multipath_sigma_m = 0.010;
  p.multipath_tau_s = 60.0;
  p.multipath_length_m = 2.0;
  return p;
}

BodyState at(double x, double vx = 0.0) {
  BodyState b;
  b.T_map_base = {x, 0.0, 0.0};
  b.vx = vx;
  return b;
}

double correlation(const std::vector<double>& e, std::size_t lag) {
  double s0 = 0.0, s1 = 0.0;
  for (std::size_t i = 0; i + lag < e.size(); ++i) {
    s0 += e[i] * e[i];
    s1 += e[i] * e[i + lag];
  }
  return s1 / s0;
}

TEST(TwinGnssErrors, MultipathHasItsSigmaAndCorrelationTimeStandingStill) {
  const GnssSimParams p = correlated_only();
  SimGnss gnss(p, test::bare_site().datum, 3);
  std::vector<double> ex;
  for (int k = 0; k < 5 * 20000; ++k) {  // 20000 s at 5 Hz
    gnss.step(0.2 * k, at(0.0));
    ex.push_back(gnss.error().x());
  }
  double var = 0.0;
  for (double e : ex) var += e * e;
  EXPECT_NEAR(std::sqrt(var / static_cast<double>(ex.size())), 0.010, 0.0015);
  // One correlation time (300 epochs) on: exp(-1); a white error would give 0.
  EXPECT_NEAR(correlation(ex, 300), std::exp(-1.0), 0.1);
  EXPECT_GT(correlation(ex, 1), 0.99);
}

TEST(TwinGnssErrors, MultipathDecorrelatesOverTheDistanceDriven) {
  const GnssSimParams p = correlated_only();
  SimGnss gnss(p, test::bare_site().datum, 4);
  std::vector<double> ex;
  for (int k = 0; k < 5 * 20000; ++k) {  // 0.5 m/s: 2 m (one length) in 4 s
    gnss.step(0.2 * k, at(0.1 * k, 0.5));
    ex.push_back(gnss.error().x());
  }
  // After 4 s: exp(-4/60 - 2/2) = 0.34; standing it would still be 0.94.
  EXPECT_NEAR(correlation(ex, 20), std::exp(-4.0 / 60.0 - 1.0), 0.08);
}

TEST(TwinGnssErrors, TheAtmosphereIsCommonToBothAntennasAndLeavesTheHeading) {
  GnssSimParams p = correlated_only();
  p.multipath_sigma_m = 0.0;
  p.atmosphere_sigma_m = 0.05;
  p.atmosphere_tau_s = 100.0;
  SimGnss gnss(p, test::bare_site().datum, 5);
  hal::drivers::GnssDecoder dec;
  double worst_heading = 0.0, sum_e2 = 0.0;
  int n = 0;
  for (int k = 0; k < 5 * 600; ++k) {
    gnss.step(0.2 * k, at(0.0));
    sum_e2 += gnss.error().head<2>().squaredNorm();
    ++n;
    for (const auto& m : dec.feed(gnss.read())) {
      if (const auto* r = std::get_if<hal::drivers::UbxRelPosNed>(&m))
        worst_heading = std::max(worst_heading, std::abs(r->heading_deg - 90.0));
    }
  }
  EXPECT_GT(std::sqrt(sum_e2 / n), 0.02);  // the fix wanders by centimetres ...
  EXPECT_LT(worst_heading, 1e-3);          // ... the baseline (east, 90 deg) not at all
}

// Rates and means far above the profiles', so that ten simulated hours
// measure them; windows and forced faults stay out.
TEST(TwinGnssStates, SpellsHaveTheirRatesAndLengthsAndOutagesReconvergeThroughFloat) {
  GnssSimParams p;
  p.float_spells_per_h = 60.0;
  p.float_spell_mean_s = 10.0;
  p.outages_per_h = 30.0;
  p.outage_mean_s = 5.0;
  p.reconvergence_s = 8.0;
  p.wrong_fixes_per_h = 20.0;
  p.wrong_fix_offset_m = 0.24;
  p.wrong_fix_mean_s = 3.0;
  SimGnss gnss(p, test::bare_site().datum, 6);
  hal::drivers::GnssDecoder dec;
  RtkState last = RtkState::kFixed;
  double since = 0.0;
  std::vector<double> outages, wrongs, float_after_outage;
  int fixed_spells = 0, float_entries_from_fixed = 0, outage_entries = 0, wrong_entries = 0;
  int wrong_reported_fixed = 0, wrong_epochs = 0;
  bool after_outage = false;
  const double hours = 10.0;
  for (int k = 0; k < static_cast<int>(hours * 3600 * 5); ++k) {
    const double t = 0.2 * k;
    gnss.step(t, at(0.0));
    const RtkState s = gnss.state();
    for (const auto& m : dec.feed(gnss.read())) {
      const auto* pvt = std::get_if<hal::drivers::UbxNavPvt>(&m);
      if (pvt == nullptr || s != RtkState::kWrongFix) continue;
      ++wrong_epochs;
      if (pvt->carr_soln == 2) ++wrong_reported_fixed;  // the receiver does not know
      EXPECT_GT(gnss.error().head<2>().norm(), 0.15);
    }
    if (s == last) continue;
    const double length = t - since;
    if (last == RtkState::kNoFix) outages.push_back(length);
    if (last == RtkState::kWrongFix) wrongs.push_back(length);
    if (last == RtkState::kFloat && after_outage) float_after_outage.push_back(length);
    if (last == RtkState::kFixed) {
      ++fixed_spells;
      if (s == RtkState::kFloat) ++float_entries_from_fixed;
      if (s == RtkState::kNoFix) ++outage_entries;
      if (s == RtkState::kWrongFix) ++wrong_entries;
    }
    // Out of an outage or a wrong fix the receiver always goes through float.
    if (last == RtkState::kNoFix || last == RtkState::kWrongFix) {
      EXPECT_EQ(s, RtkState::kFloat);
    }
    after_outage = last == RtkState::kNoFix || last == RtkState::kWrongFix;
    last = s;
    since = t;
  }
  auto mean = [](const std::vector<double>& v) {
    double m = 0.0;
    for (double x : v) m += x;
    return v.empty() ? 0.0 : m / static_cast<double>(v.size());
  };
  // Poisson counts out of fixed time (about 7 h of the 10): within 25 %.
  EXPECT_NEAR(float_entries_from_fixed, 60.0 * 7.3, 0.25 * 60.0 * 7.3);
  EXPECT_NEAR(outage_entries, 30.0 * 7.3, 0.25 * 30.0 * 7.3);
  EXPECT_NEAR(wrong_entries, 20.0 * 7.3, 0.25 * 20.0 * 7.3);
  EXPECT_NEAR(mean(outages), 5.0, 0.8);
  EXPECT_NEAR(mean(wrongs), 3.0, 0.6);
  EXPECT_NEAR(mean(float_after_outage), 8.0, 1.0);  // 0.5-1.5 x reconvergence_s
  for (double f : float_after_outage) EXPECT_GE(f, 0.5 * 8.0 - 0.2);
  EXPECT_GT(wrong_epochs, 100);
  EXPECT_EQ(wrong_reported_fixed, wrong_epochs);
}

TEST(TwinGnssStates, AConfiguredOutageIsFollowedByReconvergence) {
  GnssSimParams p;
  p.outages = {{10.0, 12.0}};
  p.reconvergence_s = 6.0;
  SimGnss gnss(p, test::bare_site().datum, 7);
  double fixed_again = -1.0;
  for (int k = 0; k < 5 * 30; ++k) {
    const double t = 0.2 * k;
    gnss.step(t, at(0.0));
    if (t >= 10.0 && t < 12.0) {
      EXPECT_EQ(gnss.state(), RtkState::kNoFix) << t;
    }
    if (t >= 12.0 && t < 12.0 + 3.0) {
      EXPECT_EQ(gnss.state(), RtkState::kFloat) << t;
    }
    if (t >= 12.0 && fixed_again < 0.0 && gnss.state() == RtkState::kFixed) fixed_again = t;
  }
  EXPECT_GE(fixed_again, 12.0 + 3.0 - 0.2);
  EXPECT_LE(fixed_again, 12.0 + 9.0 + 0.2);
}

TEST(TwinGnssTiming, EpochsLeaveAfterTheirLatencyInOrder) {
  GnssSimParams p;
  p.latency_s = 0.10;
  p.latency_jitter_s = 0.05;
  SimGnss gnss(p, test::bare_site().datum, 8);
  hal::drivers::GnssDecoder dec;
  std::int64_t last_itow = -1;
  double min_delay = 1.0, max_delay = 0.0;
  int epochs = 0;
  for (int k = 0; k < 250 * 60; ++k) {  // the physics rate, 60 s
    const double t = 0.004 * k;
    gnss.step(t, at(0.0));
    for (const auto& m : dec.feed(gnss.read())) {
      const auto* pvt = std::get_if<hal::drivers::UbxNavPvt>(&m);
      if (pvt == nullptr) continue;
      ++epochs;
      const double valid_s = (static_cast<double>(pvt->itow_ms) - 302400000.0) / 1000.0;
      min_delay = std::min(min_delay, t - valid_s);
      max_delay = std::max(max_delay, t - valid_s);
      EXPECT_GT(static_cast<std::int64_t>(pvt->itow_ms), last_itow);
      last_itow = pvt->itow_ms;
    }
  }
  EXPECT_GE(epochs, 5 * 60 - 1);
  EXPECT_GE(min_delay, 0.10 - 1e-9);
  EXPECT_LE(max_delay, 0.15 + 0.004 + 1e-9);  // plus one physics step
  EXPECT_GT(max_delay - min_delay, 0.03);     // it does jitter
}

TEST(TwinGnssVelocity, NavPvtVelocityCarriesItsNoise) {
  GnssSimParams p;
  p.velocity_sigma_mps = 0.02;
  SimGnss gnss(p, test::bare_site().datum, 9);
  hal::drivers::GnssDecoder dec;
  double sum2 = 0.0;
  int n = 0;
  for (int k = 0; k < 5 * 400; ++k) {
    gnss.step(0.2 * k, at(0.1 * k, 0.5));  // east at 0.5 m/s
    for (const auto& m : dec.feed(gnss.read())) {
      if (const auto* pvt = std::get_if<hal::drivers::UbxNavPvt>(&m)) {
        sum2 += std::pow(pvt->vel_e_mps - 0.5, 2);
        ++n;
      }
    }
  }
  ASSERT_GT(n, 1900);
  EXPECT_NEAR(std::sqrt(sum2 / n), 0.02, 0.003);
}

TEST(TwinImuErrors, TheGyroAndAccelerometerBiasesWalkAtTheirRates) {
  ImuSimParams p;
  p.gyro_bias_walk_dps = 0.01;
  p.accel_bias_walk_g = 0.001;
  SimImu imu(p, 11);
  std::vector<geometry::Vec3> gyro, accel;
  const BodyState still = at(0.0);
  for (int k = 0; k <= 250 * 800; ++k) {
    imu.step(0.004 * k, time::from_seconds(0.004 * k), still);
    if (k % 250 == 0) {  // every second
      gyro.push_back(imu.gyro_bias());
      accel.push_back(imu.accel_bias());
    }
    imu.poll();
  }
  double g2 = 0.0, a2 = 0.0;
  for (std::size_t i = 1; i < gyro.size(); ++i) {
    g2 += (gyro[i] - gyro[i - 1]).squaredNorm();
    a2 += (accel[i] - accel[i - 1]).squaredNorm();
  }
  const double steps = 3.0 * static_cast<double>(gyro.size() - 1);
  // Per second: sigma_b sqrt(1 s), per axis.
  EXPECT_NEAR(std::sqrt(g2 / steps), geometry::deg_to_rad(0.01), geometry::deg_to_rad(0.001));
  EXPECT_NEAR(std::sqrt(a2 / steps), 0.001 * kG, 0.0001 * kG);
}

// The device's attitude filter takes the acceleration for gravity: its
// tilt leans towards atan(a / g) while the robot speeds up. In a steady
// turn the lean is less, since the filter's error turns with the body:
// linearised, tilt = atan(v w / g) kp / sqrt(kp^2 + w^2) (ours, from
// Mahony's correction e = f x up; 1.3 deg at 0.5 m/s and 1 rad/s).
TEST(TwinImuAhrs, LeansUnderAccelerationAndInTurnsAndIsLevelAtRest) {
  ImuSimParams p;
  auto tilt_of = [](const hal::ImuSample& m) {
    const geometry::Vec3 up = m.orientation.conjugate() * geometry::Vec3::UnitZ();
    return std::acos(std::clamp(up.z(), -1.0, 1.0));  // the true body is level
  };
  auto run = [&](double ax, double vx, double wz) {
    SimImu imu(p, 12);
    BodyState s = at(0.0);
    for (int k = 0; k < 250 * 10; ++k) imu.step(0.004 * k, time::from_seconds(0.004 * k), s);
    const double rest = tilt_of(imu.poll().back());
    EXPECT_LT(rest, geometry::deg_to_rad(0.1));
    for (int k = 250 * 10; k < 250 * 30; ++k) {
      const double t = 0.004 * k - 10.0;
      s.ax = ax;
      s.vx = vx + ax * t;
      s.wz = wz;
      s.T_map_base.yaw = wz * t;
      imu.step(0.004 * k, time::from_seconds(0.004 * k), s);
    }
    return tilt_of(imu.poll().back());
  };
  EXPECT_NEAR(run(0.25, 0.0, 0.0), std::atan(0.25 / kG), 0.1 * std::atan(0.25 / kG));
  const double kp = p.ahrs_kp, w = 1.0;
  const double turn = std::atan(0.5 * w / kG) * kp / std::hypot(kp, w);
  EXPECT_NEAR(run(0.0, 0.5, w), turn, 0.2 * turn);
}

TEST(TwinImuErrors, VibrationGrowsWithSpeedAtTheTrackLinkFrequency) {
  ImuSimParams p;
  p.accel_noise_g = 0.0;
  p.vibration_g_per_mps = 0.05;
  p.track_pitch_m = 0.05;
  auto record = [&](double v) {
    SimImu imu(p, 13);
    std::vector<double> fx;
    for (int k = 0; k < 250 * 40; ++k) {
      imu.step(0.004 * k, time::from_seconds(0.004 * k), at(v * 0.004 * k, v));
      for (const auto& m : imu.poll()) fx.push_back(m.specific_force.x());
    }
    return fx;
  };
  auto rms = [](const std::vector<double>& x) {
    double s = 0.0;
    for (double v : x) s += v * v;
    return std::sqrt(s / static_cast<double>(x.size()));
  };
  auto power_at = [](const std::vector<double>& x, double hz) {
    std::complex<double> sum = 0.0;
    for (std::size_t k = 0; k < x.size(); ++k)
      sum += x[k] * std::polar(1.0, -2.0 * std::numbers::pi * hz * 0.004 * static_cast<double>(k));
    return std::norm(sum) / static_cast<double>(x.size());
  };
  const auto still = record(0.0), slow = record(0.25), fast = record(0.5);
  EXPECT_LT(rms(still), 1e-9);
  EXPECT_NEAR(rms(slow), 0.05 * kG * 0.25, 0.1 * 0.05 * kG * 0.25);
  EXPECT_NEAR(rms(fast), 0.05 * kG * 0.5, 0.1 * 0.05 * kG * 0.5);
  // The track links: a line at v / pitch = 10 Hz, far above the floor beside it.
  EXPECT_GT(power_at(fast, 10.0), 50.0 * power_at(fast, 23.7));
}

TwinParams with_calibration_errors(std::uint64_t seed) {
  TwinParams p;
  p.seed = seed;
  auto& c = p.calibration;
  c.antenna_sigma_m = 0.005;
  c.imu_mount_sigma_deg = 0.3;
  c.camera_position_sigma_m = 0.002;
  c.camera_rotation_sigma_deg = 0.2;
  c.track_separation_sigma = 0.01;
  c.sprocket_radius_sigma = 0.005;
  c.tcp_offset_sigma_m = 0.003;
  c.collar_diameter_sigma_m = 0.002;
  c.collar_height_sigma_m = 0.005;
  SimCameraParams cam;
  cam.name = "target";
  cam.frame_id = "camera";
  p.cameras.push_back(cam);
  return p;
}

site::Site one_ring_site() {
  auto s = test::bare_site();
  site::Ring r;
  r.name = "R1";
  r.p_map = {2.0, 0.0};
  s.rings.push_back(r);
  return s;
}

// The true robot is off its drawings by a draw per seed, within 3 sigma,
// spread as the sigma says; the config the core reads is untouched.
TEST(TwinCalibration, TheTrueGeometryIsDrawnPerSeedWithinThreeSigma) {
  const kinematics::TrackedKinematicsParams k;
  const auto site = one_ring_site();
  std::vector<double> antenna, mount, cam_pos, track, radius, tcp, diameter, height;
  for (std::uint64_t seed = 1; seed <= 200; ++seed) {
    const TwinParams p = with_calibration_errors(seed);
    const Twin twin(p, k, {0.0, 0.0, 0.0}, site);
    const auto& t = twin.true_params();
    antenna.push_back((t.gnss.p_base_main - p.gnss.p_base_main).x());
    mount.push_back(geometry::rpy_from_rotation(t.imu.R_base_imu).pitch);
    cam_pos.push_back(
        (t.cameras[0].T_base_camera.translation() - p.cameras[0].T_base_camera.translation()).y());
    track.push_back(twin.true_vehicle().track_separation_m / k.track_separation_m - 1.0);
    radius.push_back(twin.true_vehicle().sprocket_radius_m / k.sprocket_radius_m - 1.0);
    tcp.push_back(t.tcp_offset_x_m - p.tcp_offset_x_m);
    diameter.push_back(twin.world().rings[0].inner_diameter_m - site.rings[0].inner_diameter_m);
    height.push_back(twin.world().rings[0].collar_height_m - site.rings[0].collar_height_m);
  }
  auto check = [](const std::vector<double>& v, double sigma, const char* what) {
    double s2 = 0.0, worst = 0.0;
    for (double x : v) {
      s2 += x * x;
      worst = std::max(worst, std::abs(x));
    }
    EXPECT_NEAR(std::sqrt(s2 / static_cast<double>(v.size())), sigma, 0.2 * sigma) << what;
    EXPECT_LE(worst, 3.0 * sigma + 1e-12) << what;
  };
  check(antenna, 0.005, "antenna");
  check(mount, geometry::deg_to_rad(0.3), "imu mount");
  check(cam_pos, 0.002, "camera position");
  check(track, 0.01, "track separation");
  check(radius, 0.005, "sprocket radius");
  check(tcp, 0.003, "tcp offset");
  check(diameter, 0.002, "collar diameter");
  check(height, 0.005, "collar height");
  // The same seed builds the same robot; none builds the drawings'.
  const Twin a(with_calibration_errors(5), k, {}, site), b(with_calibration_errors(5), k, {}, site);
  EXPECT_EQ(a.true_params().gnss.p_base_aux, b.true_params().gnss.p_base_aux);
  const Twin ideal(TwinParams{}, k, {}, site);
  EXPECT_EQ(ideal.true_params().gnss.p_base_main, TwinParams{}.gnss.p_base_main);
  EXPECT_EQ(ideal.true_vehicle().track_separation_m, k.track_separation_m);
}

// The IMU's true mounting: a pitched IMU at rest reads gravity in its own
// axes, and its attitude filter reports its own pitch, not base_link's.
TEST(TwinCalibration, AMisalignedImuReportsItsOwnTilt) {
  TwinParams p;
  p.calibration.imu_mount_sigma_deg = 1.0;
  Twin twin(p, {}, {0.0, 0.0, 0.0}, test::bare_site());
  time::Time now{0};
  test::drive(twin, now, 5.0, 0.0, 0.0);
  const auto samples = twin.imu()->poll();
  ASSERT_FALSE(samples.empty());
  const double mount_pitch = geometry::rpy_from_rotation(twin.true_params().imu.R_base_imu).pitch;
  ASSERT_GT(std::abs(mount_pitch), geometry::deg_to_rad(0.05));
  const double reported =
      geometry::rpy_from_rotation(samples.back().orientation.toRotationMatrix()).pitch;
  EXPECT_NEAR(reported, mount_pitch, geometry::deg_to_rad(0.05));
}

}  // namespace
}  // namespace we::sim
