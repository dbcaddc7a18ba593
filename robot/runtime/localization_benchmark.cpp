#include "robot/runtime/localization_benchmark.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <optional>
#include <stdexcept>

#include "robot/geometry/angles.hpp"
#include "robot/sim/route_runner.hpp"

namespace we::runtime {

namespace {

struct Accumulator {
  std::vector<double> pos, head;
  void add(double p, double h_rad) {
    pos.push_back(p);
    head.push_back(geometry::rad_to_deg(std::abs(h_rad)));
  }
};

double mean_of(const std::vector<double>& v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  double m = 0.0;
  for (double x : v) m += x;
  return m / static_cast<double>(v.size());
}

// A method without samples has no error: NaN (null in the JSON), not 0.
void mean_std(const std::vector<double>& v, double& mean, double& sd) {
  mean = sd = mean_of(v);
  if (v.empty()) return;
  sd = 0.0;
  for (double x : v) sd += (x - mean) * (x - mean);
  sd = std::sqrt(sd / static_cast<double>(v.size()));
}

// Where each method puts the main antenna (base_link through the lever
// arm), at the output rate.
struct Sample {
  time::Time stamp;
  geometry::Vec3 kin, odom, fused;
};

// The RTK reading of a fixed epoch (the antenna), waiting for the sample
// after its time of validity to be graded against.
struct RtkReference {
  time::Time stamp;
  geometry::Vec3 p_map_antenna;
};

}  // namespace

double chi_square_quantile(double dof, double z) {
  const double a = 2.0 / (9.0 * dof);
  const double c = 1.0 - a + z * std::sqrt(a);
  return dof * c * c * c;
}

LocalizationBenchmarkResult run_localization_benchmark(const LocalizationBenchmarkOptions& opt) {
  if (opt.runs < 1) throw std::invalid_argument("localization benchmark: runs must be >= 1");
  const kinematics::TrackedKinematics kinematics(opt.kinematics);
  Accumulator kin, odom, fused, raw;
  std::vector<double> kin_rtk, odom_rtk, fused_rtk, nees, tilt, rtk_fix_err;
  std::size_t fixed_epochs = 0, float_epochs = 0, no_fix_epochs = 0;
  LocalizationBenchmarkResult result;
  double update_us_sum = 0.0;
  const geometry::Vec3 lever = opt.localization.position.p_base_gnss_main;

  for (int run = 0; run < opt.runs; ++run) {
    sim::TwinParams tp = opt.twin;
    tp.seed = opt.seed + static_cast<std::uint64_t>(run);
    sim::Twin twin(tp, opt.kinematics, opt.site.start_pose, opt.site);
    const geometry::Vec3 p_base_antenna_true = twin.true_params().gnss.p_base_main;
    // Every method starts from the surveyed start pose (the twin's truth at t = 0).
    LocalizationPipeline loc(opt.localization, kinematics, opt.site.datum,
                             twin.ground_truth().T_map_base_3d());
    hal::drivers::GnssDecoder decoder;
    std::deque<std::pair<time::Time, geometry::Isometry3>> truth_history;
    time::Time next_sample = time::from_seconds(opt.warmup_s);
    const auto sample_period = time::from_seconds(1.0 / opt.sample_hz);
    time::Time last_raw_stamp{-1};
    const double z0 = twin.ground_truth().z_m;
    std::deque<Sample> samples;  // the last 2 s
    std::deque<RtkReference> references;
    std::optional<time::Time> last_epoch;
    time::Time next_nees = time::from_seconds(opt.warmup_s);
    const auto nees_period = time::from_seconds(opt.nees_interval_s);
    auto truth_at = [&](time::Time stamp) -> const geometry::Isometry3* {
      for (auto it = truth_history.rbegin(); it != truth_history.rend(); ++it)
        if (it->first <= stamp) return &it->second;
      return nullptr;
    };

    sim::RouteObserver obs;
    obs.on_encoders = [&](const hal::EncoderSample& s) { loc.on_encoders(s); };
    obs.on_imu = [&](const std::vector<hal::ImuSample>& s) { loc.on_imu(s); };
    obs.on_gnss = [&](const std::vector<std::uint8_t>& bytes, time::Time now) {
      loc.on_gnss(decoder.feed(bytes), now);
      const auto& fix = loc.last_fix();
      if (!fix || (last_epoch && fix->stamp == *last_epoch)) return;
      last_epoch = fix->stamp;
      if (fix->stamp < time::from_seconds(opt.warmup_s)) return;
      // What the receiver said, as the robot decoded it.
      if (!fix->position_valid)
        ++no_fix_epochs;
      else if (fix->carr_soln == 2)
        ++fixed_epochs;
      else
        ++float_epochs;
      if (fix->position_valid && fix->carr_soln == 2) {
        references.push_back({fix->stamp, fix->p_map_antenna});
        // The receiver's own error: against where the true antenna was.
        if (const auto* T = truth_at(fix->stamp))
          rtk_fix_err.push_back((fix->p_map_antenna - *T * p_base_antenna_true).norm());
      }
    };
    obs.on_step = [&](const sim::GroundTruth& t) {
      const geometry::Isometry3 T_true = t.T_map_base_3d();
      truth_history.emplace_back(t.stamp, T_true);
      while (truth_history.size() > 500) truth_history.pop_front();
      if (t.stamp < next_sample) return;
      next_sample += sample_period;
      const double yaw_true = t.T_map_base.yaw;
      const auto e = loc.estimate(t.stamp);
      // The filter's own consistency, against the truth at the filter's time.
      const auto& ukf = loc.position_ukf();
      if (t.stamp >= next_nees) {
        if (const auto* T = truth_at(ukf.time())) {
          next_nees += nees_period;
          const geometry::Vec3 err = ukf.state().head<3>() - T->translation();
          const Eigen::Matrix3d P = ukf.covariance().topLeftCorner<3, 3>();
          nees.push_back(err.dot(P.ldlt().solve(err)));
        }
      }
      fused.add((e.T_map_base.translation() - T_true.translation()).norm(),
                geometry::angle_diff(geometry::to_pose2(e.T_map_base).yaw, yaw_true));
      const geometry::Vec3 up_true = T_true.linear().transpose() * geometry::Vec3::UnitZ();
      const geometry::Vec3 up_est = e.T_map_base.linear().transpose() * geometry::Vec3::UnitZ();
      tilt.push_back(geometry::rad_to_deg(std::acos(std::clamp(up_true.dot(up_est), -1.0, 1.0))));
      const auto To = loc.T_odom_base();
      odom.add((To.translation() - T_true.translation()).norm(),
               geometry::angle_diff(geometry::to_pose2(To).yaw, yaw_true));
      const auto& k = loc.T_map_base_kinematics();
      const geometry::Vec3 p_k(k.x, k.y, z0);  // planar: the height stays the start's
      kin.add((p_k - T_true.translation()).norm(), geometry::angle_diff(k.yaw, yaw_true));
      // Against the RTK reading: each method between the samples around the
      // epoch's time of validity (the epoch arrives after it).
      const geometry::Isometry3 T_k =
          geometry::make_isometry(p_k, {0.0, 0.0, k.yaw});  // planar, as it is
      samples.push_back({t.stamp, T_k * lever, To * lever, e.T_map_base * lever});
      while (samples.size() > 40) samples.pop_front();
      while (!references.empty() && references.front().stamp <= t.stamp) {
        const RtkReference& ref = references.front();
        for (std::size_t i = 1; i < samples.size(); ++i) {
          const Sample &a = samples[i - 1], &b = samples[i];
          if (ref.stamp < a.stamp || ref.stamp > b.stamp) continue;
          const double u = time::to_seconds(ref.stamp - a.stamp) /
                           std::max(1e-9, time::to_seconds(b.stamp - a.stamp));
          auto err = [&](const geometry::Vec3& pa, const geometry::Vec3& pb) {
            return ((1.0 - u) * pa + u * pb - ref.p_map_antenna).norm();
          };
          kin_rtk.push_back(err(a.kin, b.kin));
          odom_rtk.push_back(err(a.odom, b.odom));
          fused_rtk.push_back(err(a.fused, b.fused));
          break;
        }
        references.pop_front();
      }
      // Raw GPS: base_link from the main antenna through the lever arm,
      // turned by the moving-base heading (no attitude: that is the point).
      const auto& fix = loc.last_fix();
      if (fix && fix->position_valid && fix->heading_valid && fix->stamp != last_raw_stamp) {
        last_raw_stamp = fix->stamp;
        if (const auto* T = truth_at(fix->stamp)) {
          const geometry::Isometry3 T_fix =
              geometry::make_isometry(geometry::Vec3::Zero(), {0.0, 0.0, fix->yaw_baseline_rad});
          const geometry::Vec3 p_base = fix->p_map_antenna - T_fix.linear() * lever;
          raw.add((p_base - T->translation()).norm(),
                  geometry::angle_diff(fix->yaw_baseline_rad, geometry::to_pose2(*T).yaw));
        }
      }
    };
    sim::run_route(twin, kinematics, sim::scripted_route(opt.route, opt.site.start_pose),
                   opt.duration_s, {}, obs);
    update_us_sum += loc.position_update_us();
    result.distance_m += twin.ground_truth().distance_m;
    result.gnss_rejected += loc.position_ukf().stats().gnss_rejected;
  }
  result.ukf_update_us = update_us_sum / opt.runs;
  auto row = [](const char* name, const Accumulator& a) {
    LocalizationRow r;
    r.method = name;
    mean_std(a.pos, r.pos_err_m, r.pos_std_m);
    mean_std(a.head, r.head_err_deg, r.head_std_deg);
    r.samples = a.pos.size();
    return r;
  };
  result.rows = {row("kinematics", kin), row("odom_imu", odom), row("odom_imu_gps", fused),
                 row("gps_raw", raw)};
  result.rows[0].pos_err_vs_rtk_m = mean_of(kin_rtk);
  result.rows[1].pos_err_vs_rtk_m = mean_of(odom_rtk);
  result.rows[2].pos_err_vs_rtk_m = mean_of(fused_rtk);
  result.rows[3].pos_err_vs_rtk_m = std::numeric_limits<double>::quiet_NaN();
  result.tilt_err_deg = mean_of(tilt);
  result.rtk_fix_err_m = mean_of(rtk_fix_err);
  auto& f = result.rtk_time_fraction;
  f.epochs = fixed_epochs + float_epochs + no_fix_epochs;
  if (f.epochs > 0) {
    const auto n = static_cast<double>(f.epochs);
    f.fixed = static_cast<double>(fixed_epochs) / n;
    f.rtk_float = static_cast<double>(float_epochs) / n;
    f.none = static_cast<double>(no_fix_epochs) / n;
  }
  auto& ns = result.nees;
  ns.samples = nees.size();
  ns.mean = mean_of(nees);
  if (!nees.empty()) {
    // The mean of K draws of chi-square(3) is chi-square(3K) / K.
    const double k = static_cast<double>(nees.size()), dof = ns.dof * k;
    ns.lower = chi_square_quantile(dof, -1.959964) / k;
    ns.upper = chi_square_quantile(dof, 1.959964) / k;
  }
  return result;
}

}  // namespace we::runtime
