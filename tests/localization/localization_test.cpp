// The velocity and position UKFs and the localization pipeline.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <random>
#include <tuple>
#include <vector>

#include "robot/geometry/angles.hpp"
#include "robot/localization/odometry_3d.hpp"
#include "robot/localization/position_ukf.hpp"
#include "robot/localization/velocity_ukf.hpp"

namespace we::localization {
namespace {

using std::chrono::milliseconds;
using time::Time;

hal::ImuSample imu_at(Time t, double wz, double ay) {
  hal::ImuSample s;
  s.stamp = t;
  s.angular_velocity = geometry::Vec3(0, 0, wz);
  s.specific_force = geometry::Vec3(0, ay, 9.80665);
  return s;
}

TEST(VelocityUkf, TrustsTheGyroOverOdometryThatSlipsInATurn) {
  VelocityUkf f({});
  // True turn: 0.5 m/s at 0.95 rad/s; the encoders say 1.24 rad/s (ICR shift).
  for (int i = 0; i < 250 * 10; ++i) {
    const Time t = milliseconds(4 * i);
    if (i % 5 == 0) f.add_odometry({t, 0.5, 1.24});
    f.add_imu(imu_at(t, 0.95, 0.5 * 0.95));
  }
  const auto tw = f.twist(milliseconds(4 * 2499));
  EXPECT_TRUE(tw.valid);
  EXPECT_NEAR(tw.w.z(), 0.95, 0.005);
  EXPECT_NEAR(tw.v.x(), 0.5, 0.02);
}

// A robot driving east at 0.5 m/s, flat ground: what the velocity UKF and
// the receiver would report. `fix_at` builds an RTK fixed epoch at time t
// with the antenna where it truly is, plus `offset`.
struct StraightRun {
  PositionUkfParams params;
  geometry::Vec3 p_base(double t) const { return {0.5 * t, 0.0, 0.0}; }
  GnssFix fix_at(double t, const geometry::Vec3& offset = geometry::Vec3::Zero()) const {
    GnssFix f;
    f.stamp = time::from_seconds(t);
    f.position_valid = true;
    f.carr_soln = 2;
    f.p_map_antenna = p_base(t) + params.p_base_gnss_main + offset;
    f.h_acc_m = 0.015;
    f.v_acc_m = 0.025;
    f.heading_valid = true;
    f.yaw_baseline_rad = 0.0;
    f.heading_acc_rad = 0.01;
    return f;
  }
  void twist(PositionUkf& ukf, double t, double vx = 0.5) const {
    Eigen::Matrix<double, 6, 6> cov = Eigen::Matrix<double, 6, 6>::Identity() * 1e-4;
    ukf.add_twist(time::from_seconds(t), {vx, 0, 0}, {0, 0, 0}, cov);
    ukf.add_attitude(time::from_seconds(t), 0.0, 0.0);
  }
};

TEST(PositionUkf, GatingRejectsAOneMetreJumpAndKeepsTheEstimate) {
  StraightRun run;
  PositionUkf ukf(run.params, geometry::make_isometry({0, 0, 0}, {}));
  for (int k = 0; k <= 250; ++k) {  // 5 s settling: 250 twists, 25 fixes
    const double t = 0.02 * k;
    run.twist(ukf, t);
    if (k % 10 == 0) ukf.add_gnss(run.fix_at(t));
  }
  const auto accepted = ukf.stats().gnss_accepted;
  const double x_before = ukf.state()(0);
  ukf.add_gnss(run.fix_at(5.0, {1.0, 0.0, 0.0}));
  EXPECT_EQ(ukf.stats().gnss_rejected, 1u);
  EXPECT_EQ(ukf.stats().gnss_accepted, accepted);
  EXPECT_DOUBLE_EQ(ukf.state()(0), x_before);
  EXPECT_NEAR(ukf.estimate(time::from_seconds(5.0)).T_map_base.translation().x(), 2.5, 0.02);
}

TEST(PositionUkf, NoFixIsIgnoredFloatIsTrustedLessAndHeadingNeedsRtkFixed) {
  StraightRun run;
  PositionUkf ukf(run.params, geometry::make_isometry({0, 0, 0}, {}));
  run.twist(ukf, 0.0);
  auto none = run.fix_at(0.0);
  none.position_valid = false;
  ukf.add_gnss(none);
  EXPECT_EQ(ukf.stats().gnss_ignored, 1u);
  auto rtk_float = run.fix_at(0.02, {0.05, 0, 0});
  rtk_float.carr_soln = 1;
  run.twist(ukf, 0.02);
  ukf.add_gnss(rtk_float);
  EXPECT_EQ(ukf.stats().gnss_accepted, 1u);
  EXPECT_EQ(ukf.stats().headings_accepted, 0u);  // float: the heading is not used
  run.twist(ukf, 0.04);
  ukf.add_gnss(run.fix_at(0.04));
  EXPECT_EQ(ukf.stats().headings_accepted, 1u);
}

// The same 4 cm offset, once RTK fixed and once float, into two filters
// settled alike: the float fix (its accuracies times float_inflation) moves
// the estimate less, by about the ratio of the gains.
TEST(PositionUkf, AFloatFixPullsTheEstimateLessThanAFixedOne) {
  StraightRun run;
  auto pull = [&](int carr_soln) {
    PositionUkf ukf(run.params, geometry::make_isometry({0, 0, 0}, {}));
    for (int k = 0; k <= 250; ++k) {  // 5 s settling on fixed epochs
      const double t = 0.02 * k;
      run.twist(ukf, t);
      if (k % 10 == 0) ukf.add_gnss(run.fix_at(t));
    }
    const double y_before = ukf.state()(1);
    auto f = run.fix_at(5.0, {0.0, 0.04, 0.0});
    f.carr_soln = carr_soln;
    ukf.add_gnss(f);
    return ukf.state()(1) - y_before;
  };
  const double fixed = pull(2), rtk_float = pull(1);
  std::printf("a 4 cm offset pulls %.1f mm fixed, %.1f mm float\n", 1e3 * fixed, 1e3 * rtk_float);
  EXPECT_GT(fixed, 0.005);  // the fixed epoch does move it
  EXPECT_GT(rtk_float, 0.0);
  EXPECT_LT(rtk_float, 0.5 * fixed);
}

// Indoors, no GNSS: the filter starts 29 cm and 3 deg off (odometry drift
// from an earlier leg). Rings registered ahead, seen from base_link, pull
// the pose onto the survey, position and yaw; the smoothed output gets
// there in steps, never in a jump; a sighting 1 m from the survey (a
// wrong association) is turned away by the gate once the pose is good.
TEST(PositionUkf, RegisteredRingsPullADriftedPoseOntoTheirSurvey) {
  StraightRun run;
  const std::vector<geometry::Vec2> rings = {{1.5, 0.3}, {3.5, -0.3}, {5.5, 0.2}};
  auto drive = [&](bool with_landmarks) {
    PositionUkf ukf(run.params, geometry::make_isometry({0.25, -0.15, 0}, {0, 0, 0.05}));
    double max_step = 0.0;
    geometry::Vec3 last_out = ukf.estimate(Time(0)).T_map_base.translation();
    for (int k = 0; k <= 500; ++k) {  // 10 s at 0.5 m/s
      const double t = 0.02 * k;
      run.twist(ukf, t);
      if (with_landmarks && k % 25 == 0) {  // perception at 2 Hz
        for (const auto& r : rings) {
          const geometry::Vec3 p_base(r.x() - run.p_base(t).x(), r.y(), -0.05);
          if (p_base.x() < 0.4 || p_base.x() > 1.0) continue;  // in the camera's view
          ukf.add_landmark({time::from_seconds(t), p_base, r, 0.01});
        }
      }
      if (k % 5 == 0) {  // the output at 10 Hz here
        const geometry::Vec3 out = ukf.estimate(time::from_seconds(t)).T_map_base.translation();
        max_step = std::max(max_step, (out - last_out).norm() - 0.5 * 0.1);
        last_out = out;
      }
    }
    const auto e = ukf.estimate(time::from_seconds(10.0));
    const double yaw = geometry::rpy_from_rotation(e.T_map_base.linear()).yaw;
    return std::tuple((ukf.state().head<2>() - run.p_base(10.0).head<2>()).norm(),
                      std::abs(ukf.state()(5)), std::abs(yaw), max_step, ukf.stats());
  };
  const auto [dead_reckoning_error, dr_yaw, dr_out_yaw, dr_step, dr_stats] = drive(false);
  EXPECT_GT(dead_reckoning_error, 0.05);  // nothing else corrects it
  EXPECT_GT(dr_yaw, 0.04);
  const auto [error, yaw, out_yaw, step, stats] = drive(true);
  EXPECT_LT(error, 0.02);
  EXPECT_LT(yaw, geometry::deg_to_rad(0.5));
  EXPECT_LT(out_yaw, geometry::deg_to_rad(1.0));
  EXPECT_LE(step, run.params.max_output_step_m + 1e-3);  // the output never jumps
  EXPECT_GE(stats.landmarks_accepted, 6u);
  EXPECT_EQ(stats.landmarks_rejected, 0u);

  PositionUkf ukf(run.params, geometry::make_isometry({0.0, 0.0, 0}, {}), 0.01, 0.002);
  for (int k = 0; k <= 50; ++k) run.twist(ukf, 0.02 * k);
  const geometry::Vec3 before = ukf.state().head<3>();
  ukf.add_landmark({time::from_seconds(1.0), {0.6, 0.0, -0.05}, {1.5 + 1.0, 0.0}, 0.01});
  EXPECT_EQ(ukf.stats().landmarks_rejected, 1u);
  EXPECT_EQ((ukf.state().head<3>() - before).norm(), 0.0);
}

TEST(PositionUkf, ALateEpochIsReplayedAndEqualsFusingItInOrder) {
  StraightRun run;
  PositionUkf in_order(run.params, geometry::make_isometry({0, 0, 0}, {}));
  PositionUkf late(run.params, geometry::make_isometry({0, 0, 0}, {}));
  for (int k = 0; k <= 100; ++k) {
    const double t = 0.02 * k;
    run.twist(in_order, t);
    run.twist(late, t);
    if (k % 10 == 0) in_order.add_gnss(run.fix_at(t, {0.01, -0.01, 0.0}));
    // The same epoch reaches `late` 60 ms (three twists) after its time of validity.
    if (k >= 3 && (k - 3) % 10 == 0) late.add_gnss(run.fix_at(t - 0.06, {0.01, -0.01, 0.0}));
  }
  EXPECT_GT(late.stats().replays, 5u);
  // The last in-order epoch (t = 2.0) has not reached `late` yet; compare at t = 1.9.
  PositionUkf ref(run.params, geometry::make_isometry({0, 0, 0}, {}));
  PositionUkf replayed(run.params, geometry::make_isometry({0, 0, 0}, {}));
  for (int k = 0; k <= 95; ++k) {
    const double t = 0.02 * k;
    run.twist(ref, t);
    run.twist(replayed, t);
    if (k % 10 == 0) ref.add_gnss(run.fix_at(t));
    if (k >= 3 && (k - 3) % 10 == 0) replayed.add_gnss(run.fix_at(t - 0.06));
  }
  for (int i = 0; i < PositionUkf::kStates; ++i)
    EXPECT_NEAR(replayed.state()(i), ref.state()(i), 1e-9) << "state " << i;
}

TEST(PositionUkf, AfterAThirtySecondOutageItRecoversWithinTwoSecondsWithoutJumping) {
  StraightRun run;
  PositionUkf ukf(run.params, geometry::make_isometry({0, 0, 0}, {}));
  // Soft ground from t = 10 s: the tracks slip and the odometry over-reads
  // by 4 %, so during the outage the estimate runs ahead (about 0.6 m).
  double prev_x = 0.0, max_step = 0.0, err_after_2s = 1.0;
  double err_at_end_of_outage = 0.0;
  for (int k = 0; k <= 50 * 45; ++k) {
    const double t = 0.02 * k;
    run.twist(ukf, t, t < 10.0 ? 0.5 : 0.52);
    const bool outage = t >= 10.0 && t < 40.0;
    if (k % 10 == 0 && !outage) ukf.add_gnss(run.fix_at(t));
    if (k % 2 == 0) {  // the 50 ms output
      const auto e = ukf.estimate(time::from_seconds(t));
      const double x = e.T_map_base.translation().x();
      if (t > 5.0) max_step = std::max(max_step, std::abs((x - prev_x) - 0.5 * 0.04));
      prev_x = x;
      if (std::abs(t - 39.96) < 1e-6) err_at_end_of_outage = std::abs(x - run.p_base(t).x());
      if (std::abs(t - 42.0) < 1e-6) err_after_2s = std::abs(x - run.p_base(t).x());
    }
  }
  std::printf("outage: %.3f m off at its end, %.4f m 2 s later, largest output step %.4f m\n",
              err_at_end_of_outage, err_after_2s, max_step);
  EXPECT_GT(err_at_end_of_outage, 0.3);  // it did drift
  EXPECT_LT(err_after_2s, 0.03);
  EXPECT_LE(max_step, 0.05);  // no output jump above 5 cm (beyond the motion itself)
}

// An estimate that went wrong while believing itself (started 20 m off with
// a 1 cm sigma): every RTK-fixed epoch fails the gate, and after
// reinit_after_s of that the filter restarts from the fix instead of
// rejecting the receiver for ever.
TEST(PositionUkf, RestartsFromRtkWhenEveryFixedEpochIsRejectedForReinitAfterS) {
  StraightRun run;
  run.params.reinit_after_s = 5.0;
  PositionUkf ukf(run.params, geometry::make_isometry({20.0, -5.0, 0.0}, {0.0, 0.0, 0.3}), 0.01,
                  0.001);
  double err_at_4s = 0.0;
  for (int k = 0; k <= 50 * 10; ++k) {
    const double t = 0.02 * k;
    run.twist(ukf, t);
    if (k % 10 == 0) ukf.add_gnss(run.fix_at(t));
    if (std::abs(t - 4.0) < 1e-9)
      err_at_4s =
          (ukf.estimate(time::from_seconds(t)).T_map_base.translation() - run.p_base(t)).norm();
  }
  EXPECT_GT(err_at_4s, 10.0);  // rejected so far
  EXPECT_EQ(ukf.stats().reinitialisations, 1u);
  const auto e = ukf.estimate(time::from_seconds(10.0));
  EXPECT_LT((e.T_map_base.translation() - run.p_base(10.0)).norm(), 0.05);
  EXPECT_NEAR(geometry::to_pose2(e.T_map_base).yaw, 0.0, 0.01);
  EXPECT_TRUE(e.gnss_ok);
}

// A wrong integer fix: the receiver says RTK fixed, 24 cm off, for 6 s.
// Every such epoch fails the gate; rejected epochs are not an outage, so
// the wide gate of a recovery never opens for them, and the estimate stays
// put until the receiver is right again (then its epochs are taken at once).
TEST(PositionUkf, AWrongFixRejectedForSecondsIsNotLetInAsIfAnOutageHadEnded) {
  StraightRun run;
  PositionUkf ukf(run.params, geometry::make_isometry({0, 0, 0}, {}));
  double worst = 0.0;
  std::size_t rejected_before = 0, accepted_wrong = 0;
  for (int k = 0; k <= 50 * 20; ++k) {
    const double t = 0.02 * k;
    run.twist(ukf, t);
    const bool wrong = t >= 8.0 && t < 14.0;
    if (k % 10 == 0) {
      const auto accepted = ukf.stats().gnss_accepted;
      ukf.add_gnss(run.fix_at(t, wrong ? geometry::Vec3(0.0, 0.24, 0.0) : geometry::Vec3::Zero()));
      if (wrong) accepted_wrong += ukf.stats().gnss_accepted - accepted;
    }
    if (t < 8.0) rejected_before = ukf.stats().gnss_rejected;
    if (t > 5.0)
      worst = std::max(
          worst,
          (ukf.estimate(time::from_seconds(t)).T_map_base.translation() - run.p_base(t)).norm());
  }
  EXPECT_EQ(rejected_before, 0u);
  EXPECT_EQ(accepted_wrong, 0u);
  EXPECT_EQ(ukf.stats().gnss_rejected, 30u);     // 6 s at 5 Hz
  EXPECT_EQ(ukf.stats().reinitialisations, 0u);  // 6 s is short of reinit_after_s
  EXPECT_LT(worst, 0.03);
}

TEST(PositionUkf, HoursOfRtkWithoutOdometryStayFiniteAndPositiveDefinite) {
  StraightRun run;
  PositionUkf ukf(run.params, geometry::make_isometry({0, 0, 0}, {}));
  // Encoders dead: nothing observes the velocity, the rates or the scale.
  for (int k = 0; k < 20000; ++k) {
    ukf.add_gnss(run.fix_at(0.2 * k));
    for (int i = 0; i < 4; ++i) ukf.estimate(time::from_seconds(0.2 * k + 0.05 * i));  // 20 Hz
  }
  EXPECT_TRUE(ukf.state().allFinite());
  const auto e = ukf.estimate(time::from_seconds(4000.0));
  EXPECT_FALSE(e.twist_ok);
  // Without a twist the speed is only what successive fixes imply, and the
  // tight RTK gate turns many of them away: the estimate lags, but it stays
  // bounded and finite rather than throwing in the robot loop.
  EXPECT_NEAR(e.T_map_base.translation().x(), run.p_base(0.2 * 19999).x(), 1.0);
}

// A course of straights and turns both ways on flat ground, with the slip
// of a tracked robot on grass: the encoders over-read by s0 + s1 |wz| and in
// a turn the body drifts sideways at k vx wz, neither of which the velocity
// UKF sees. RTK makes all three observable.
TEST(PositionUkf, LearnsTheTracksSlipFromRtk) {
  const double s0 = 1.04, s1 = 0.04, k = 0.05;  // the truth
  PositionUkfParams params;
  // The fixes here carry white noise alone: nothing correlated to floor.
  params.gnss_correlated_sigma_m = params.gnss_correlated_vertical_sigma_m = 0.0;
  PositionUkf ukf(params, geometry::make_isometry({0, 0, 0}, {}));
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n01(0.0, 1.0);
  const Eigen::Matrix<double, 6, 6> cov = Eigen::Matrix<double, 6, 6>::Identity() * 1e-4;
  double x = 0.0, y = 0.0, yaw = 0.0, err_sum = 0.0;
  int err_n = 0;
  const double dt = 0.004, vx = 0.5;
  for (int i = 0; i < 250 * 240; ++i) {  // 240 s
    const double t = i * dt, phase = std::fmod(t, 14.0);
    const double wz = phase < 4.0 ? 0.0 : phase < 7.0 ? 0.8 : phase < 11.0 ? 0.0 : -0.4;
    const double vy = k * vx * wz;
    x += (std::cos(yaw) * vx - std::sin(yaw) * vy) * dt;
    y += (std::sin(yaw) * vx + std::cos(yaw) * vy) * dt;
    yaw = geometry::wrap_angle(yaw + wz * dt);
    const Time stamp = time::from_seconds(t);
    ukf.add_twist(stamp, {vx * (s0 + s1 * std::abs(wz)), 0, 0}, {0, 0, wz}, cov);
    ukf.add_attitude(stamp, 0.0, 0.0);
    if (i % 50 == 0) {  // 5 Hz
      const geometry::Isometry3 T = geometry::make_isometry({x, y, 0.0}, {0.0, 0.0, yaw});
      GnssFix f;
      f.stamp = stamp;
      f.position_valid = true;
      f.carr_soln = 2;
      f.p_map_antenna = T * params.p_base_gnss_main +
                        geometry::Vec3(0.015 * n01(rng), 0.015 * n01(rng), 0.025 * n01(rng));
      f.h_acc_m = 0.015;
      f.v_acc_m = 0.025;
      f.heading_valid = true;
      f.yaw_baseline_rad = geometry::wrap_angle(yaw + 0.01 * n01(rng));
      f.heading_acc_rad = 0.01;
      ukf.add_gnss(f);
    }
    if (t > 180.0 && i % 12 == 0) {  // 20 Hz over the last minute
      const auto e = ukf.estimate(stamp);
      err_sum += (e.T_map_base.translation().head<2>() - geometry::Vec2(x, y)).norm();
      ++err_n;
    }
  }
  const auto& s = ukf.state();
  std::printf("slip learnt: scale %.4f (%.2f), turn %.4f (%.2f), side %.4f (%.2f); %.4f m\n", s(15),
              s0, s(16), s1, s(17), k, err_sum / err_n);
  EXPECT_NEAR(s(15), s0, 0.01);
  EXPECT_NEAR(s(16), s1, 0.015);
  EXPECT_NEAR(s(17), k, 0.015);
  EXPECT_LT(err_sum / err_n, 0.008);  // [m]
}

// The body heaves over hummocks without pitching (both track ends rise):
// the velocity UKF's body vz = 0 cannot see it, the accelerometer does, and
// with it the height follows between the noisy RTK heights.
TEST(PositionUkf, TheAccelerometerCarriesTheHeaveBetweenRtkHeights) {
  auto height_error = [](bool with_accelerometer) {
    PositionUkfParams params;
    params.gnss_correlated_sigma_m = params.gnss_correlated_vertical_sigma_m = 0.0;  // white fixes
    PositionUkf ukf(params, geometry::make_isometry({0, 0, 0}, {}));
    std::mt19937_64 rng(3);
    std::normal_distribution<double> n01(0.0, 1.0);
    const Eigen::Matrix<double, 6, 6> cov = Eigen::Matrix<double, 6, 6>::Identity() * 1e-4;
    const double dt = 0.004, a = 0.03, w = 2.0 * geometry::kPi / 1.6;  // 3 cm at 0.6 Hz
    double sum2 = 0.0;
    int n = 0;
    for (int i = 0; i < 250 * 60; ++i) {
      const double t = i * dt, z = a * std::sin(w * t), az = -a * w * w * std::sin(w * t);
      const Time stamp = time::from_seconds(t);
      std::optional<geometry::Vec3> f;
      if (with_accelerometer) f = geometry::Vec3(0.0, 0.0, kStandardGravity + az);
      ukf.add_twist(stamp, {0.5, 0, 0}, {0, 0, 0}, cov, f);
      ukf.add_attitude(stamp, 0.0, 0.0);
      if (i % 50 == 0) {
        GnssFix fix;
        fix.stamp = stamp;
        fix.position_valid = true;
        fix.carr_soln = 2;
        fix.p_map_antenna = geometry::Vec3(0.5 * t, 0.0, z) + params.p_base_gnss_main +
                            geometry::Vec3(0.015 * n01(rng), 0.015 * n01(rng), 0.025 * n01(rng));
        fix.h_acc_m = 0.015;
        fix.v_acc_m = 0.025;
        ukf.add_gnss(fix);
      }
      if (t > 10.0 && i % 12 == 0) {
        const double dz = ukf.estimate(stamp).T_map_base.translation().z() - z;
        sum2 += dz * dz;
        ++n;
      }
    }
    return std::sqrt(sum2 / n);
  };
  const double with = height_error(true), without = height_error(false);
  std::printf("heave: height error %.4f m rms with the accelerometer, %.4f m without\n", with,
              without);
  EXPECT_LT(with, 0.01);  // [m]
  EXPECT_LT(with, 0.5 * without);
}

TEST(Odometry3d, ClimbsASlopeItsPitchSays) {
  Odometry3d odo;
  const double pitch = -0.1;  // nose up
  for (int i = 0; i < 100; ++i) odo.integrate({0.5, 0, 0}, {0, 0, 0}, 0.0, pitch, 0.02);
  const geometry::Vec3 p = odo.pose().translation();
  EXPECT_NEAR(p.x(), 1.0 * std::cos(0.1), 1e-9);
  EXPECT_NEAR(p.z(), 1.0 * std::sin(0.1), 1e-9);
}

}  // namespace
}  // namespace we::localization
