#include "robot/runtime/localization_benchmark.hpp"

#include <cmath>
#include <deque>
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

void mean_std(const std::vector<double>& v, double& mean, double& sd) {
  mean = sd = 0.0;
  if (v.empty()) return;
  for (double x : v) mean += x;
  mean /= static_cast<double>(v.size());
  for (double x : v) sd += (x - mean) * (x - mean);
  sd = std::sqrt(sd / static_cast<double>(v.size()));
}

}  // namespace

LocalizationBenchmarkResult run_localization_benchmark(const LocalizationBenchmarkOptions& opt) {
  if (opt.runs < 1) throw std::invalid_argument("localization benchmark: runs must be >= 1");
  const kinematics::TrackedKinematics kinematics(opt.kinematics);
  Accumulator kin, odom, fused, raw;
  LocalizationBenchmarkResult result;
  double update_us_sum = 0.0;
  const geometry::Vec3 lever = opt.localization.position.p_base_gnss_main;

  for (int run = 0; run < opt.runs; ++run) {
    sim::TwinParams tp = opt.twin;
    tp.seed = opt.seed + static_cast<std::uint64_t>(run);
    sim::Twin twin(tp, opt.kinematics, opt.site.start_pose, opt.site);
    // Every method starts from the surveyed start pose (the twin's truth at t = 0).
    LocalizationPipeline loc(opt.localization, kinematics, opt.site.datum,
                             twin.ground_truth().T_map_base_3d());
    hal::drivers::GnssDecoder decoder;
    std::deque<std::pair<time::Time, geometry::Isometry3>> truth_history;
    time::Time next_sample = time::from_seconds(opt.warmup_s);
    const auto sample_period = time::from_seconds(1.0 / opt.sample_hz);
    time::Time last_raw_stamp{-1};
    const double z0 = twin.ground_truth().z_m;

    sim::RouteObserver obs;
    obs.on_encoders = [&](const hal::EncoderSample& s) { loc.on_encoders(s); };
    obs.on_imu = [&](const std::vector<hal::ImuSample>& s) { loc.on_imu(s); };
    obs.on_gnss = [&](const std::vector<std::uint8_t>& bytes, time::Time now) {
      loc.on_gnss(decoder.feed(bytes), now);
    };
    obs.on_step = [&](const sim::GroundTruth& t) {
      const geometry::Isometry3 T_true = t.T_map_base_3d();
      truth_history.emplace_back(t.stamp, T_true);
      while (truth_history.size() > 500) truth_history.pop_front();
      if (t.stamp < next_sample) return;
      next_sample += sample_period;
      const double yaw_true = t.T_map_base.yaw;
      const auto e = loc.estimate(t.stamp);
      fused.add((e.T_map_base.translation() - T_true.translation()).norm(),
                geometry::angle_diff(geometry::to_pose2(e.T_map_base).yaw, yaw_true));
      const auto To = loc.T_odom_base();
      odom.add((To.translation() - T_true.translation()).norm(),
               geometry::angle_diff(geometry::to_pose2(To).yaw, yaw_true));
      const auto& k = loc.T_map_base_kinematics();
      const geometry::Vec3 p_k(k.x, k.y, z0);  // planar: the height stays the start's
      kin.add((p_k - T_true.translation()).norm(), geometry::angle_diff(k.yaw, yaw_true));
      // Raw GPS: base_link from the main antenna through the lever arm,
      // turned by the moving-base heading (no attitude: that is the point).
      const auto& fix = loc.last_fix();
      if (fix && fix->position_valid && fix->heading_valid && fix->stamp != last_raw_stamp) {
        last_raw_stamp = fix->stamp;
        for (auto it = truth_history.rbegin(); it != truth_history.rend(); ++it) {
          if (it->first > fix->stamp) continue;
          const geometry::Isometry3 T_fix =
              geometry::make_isometry(geometry::Vec3::Zero(), {0.0, 0.0, fix->yaw_baseline_rad});
          const geometry::Vec3 p_base = fix->p_map_antenna - T_fix.linear() * lever;
          raw.add((p_base - it->second.translation()).norm(),
                  geometry::angle_diff(fix->yaw_baseline_rad, geometry::to_pose2(it->second).yaw));
          break;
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
  return result;
}

}  // namespace we::runtime
