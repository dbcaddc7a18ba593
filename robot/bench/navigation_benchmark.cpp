#include "robot/bench/navigation_benchmark.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <random>

#include "robot/geometry/angles.hpp"
#include "robot/mapping/footprint_checker.hpp"

namespace we::bench {

namespace {

using std::chrono::milliseconds;

struct Stats {
  std::vector<double> v;
  void add(double x) { v.push_back(x); }
  double mean() const {
    if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
    double s = 0.0;
    for (double x : v) s += x;
    return s / static_cast<double>(v.size());
  }
  double sigma() const {
    if (v.size() < 2) return std::numeric_limits<double>::quiet_NaN();
    const double m = mean();
    double s = 0.0;
    for (double x : v) s += (x - m) * (x - m);
    return std::sqrt(s / static_cast<double>(v.size() - 1));
  }
  double max() const {
    return v.empty() ? std::numeric_limits<double>::quiet_NaN()
                     : *std::max_element(v.begin(), v.end());
  }
};

// A seeded start where the footprint is free at every heading, at least a
// metre from the target ring, within the rings' extent grown by `margin`.
bool draw_start(std::mt19937_64& rng, const mapping::FootprintChecker& checker,
                const site::Site& site, const site::Ring& ring, double margin,
                geometry::Pose2& out) {
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
  for (const auto& r : site.rings) {
    x0 = std::min(x0, r.p_map.x());
    y0 = std::min(y0, r.p_map.y());
    x1 = std::max(x1, r.p_map.x());
    y1 = std::max(y1, r.p_map.y());
  }
  std::uniform_real_distribution<double> ux(x0 - margin, x1 + margin), uy(y0 - margin, y1 + margin),
      uyaw(-geometry::kPi, geometry::kPi);
  const auto& map = checker.map();
  for (int tries = 0; tries < 100000; ++tries) {
    const geometry::Pose2 p{ux(rng), uy(rng), uyaw(rng)};
    int cx = 0, cy = 0;
    if (!map.world_to_cell(p.x, p.y, cx, cy) || map.cost(cx, cy) >= map.possibly_inscribed_cost())
      continue;
    if (checker.collides(p.x, p.y, p.yaw)) continue;
    if (std::hypot(p.x - ring.p_map.x(), p.y - ring.p_map.y()) < 1.0) continue;
    out = p;
    return true;
  }
  return false;
}

}  // namespace

NavigationBenchmarkResult run_navigation_benchmark(const NavigationBenchmarkOptions& opt) {
  const auto wall0 = std::chrono::steady_clock::now();
  NavigationBenchmarkResult res;
  const auto costmap =
      mapping::Costmap::from_site(opt.site, opt.robot.costmap, opt.robot.footprint);
  const mapping::FootprintChecker checker(costmap, 72);
  Stats staging, straight, length, tcp, truth;
  int clean = 0, reached = 0, within = 0, sealed = 0;
  for (int i = 0; i < opt.missions && !opt.site.rings.empty(); ++i) {
    std::mt19937_64 rng(opt.seed * 0x9e3779b97f4a7c15ULL + static_cast<std::uint64_t>(i));
    NavigationMission m;
    const auto& ring =
        opt.site
            .rings[std::uniform_int_distribution<std::size_t>(0, opt.site.rings.size() - 1)(rng)];
    m.ring = ring.name;
    if (!draw_start(rng, checker, opt.site, ring, opt.start_margin_m, m.start)) continue;
    site::Site site = opt.site;
    site.start_pose = m.start;
    sim::TwinParams tp = opt.twin;
    tp.seed = opt.seed + static_cast<std::uint64_t>(i);
    runtime::RobotParams rp = opt.robot;
    rp.executor = {time::ExecutorMode::kLockstep, 1.0};
    rp.demo_on_start = false;
    time::SimClock clock;
    auto twin_owned = std::make_unique<sim::Twin>(tp, rp.kinematics, site.start_pose, site);
    const sim::Twin& twin = *twin_owned;
    runtime::Robot robot(rp, site, std::move(twin_owned), clock, nullptr);
    const auto h = robot.handle();
    robot.run_for(std::chrono::seconds(3));  // the lift homes, the estimate settles

    h.post(runtime::NavigateTo{ring.name, std::nullopt, true});
    robot.run_for(milliseconds(50));
    double t = 0.0;
    double target_set_s = -2.0;
    geometry::Vec2 true_target = ring.p_map;
    while (t < opt.mission_timeout_s && h.telemetry().mode == runtime::RobotMode::kNavigating) {
      robot.run_for(milliseconds(50));
      t += 0.05;
      const auto n = h.telemetry().navigation;
      if (n.target_set_s != target_set_s && n.target_set_s >= 0.0) {
        // Where the commanded target truly is: the odom point mapped by the
        // true pose and the estimated odom pose of this instant.
        target_set_s = n.target_set_s;
        const geometry::Isometry3 T_world_odom =
            twin.ground_truth().T_map_base_3d() *
            robot.frames().lookup("odom", "base_link")->inverse();
        true_target =
            (T_world_odom * geometry::Vec3(n.target_odom.x(), n.target_odom.y(), 0.0)).head<2>();
      }
    }
    const auto nav = h.telemetry().navigation;
    m.outcome = h.telemetry().mode == runtime::RobotMode::kNavigating ? "timeout" : nav.outcome;
    m.targeting = nav.targeting;
    m.message = nav.message;
    m.staging_time_s = nav.staging_time_s;
    m.replans = nav.replans;
    if (nav.has_goal)
      m.straight_distance_m = std::hypot(nav.goal.x - m.start.x, nav.goal.y - m.start.y);
    m.path_length_m = nav.path_length_m;
    if (m.outcome == "reached") {
      // The chamber comes down: where it rests is the placement.
      h.post(runtime::Sample{ring.name});
      for (int k = 0; k < 400 && !twin.ground_truth().chamber_resting; ++k)
        robot.run_for(milliseconds(100));
      if (twin.ground_truth().chamber_resting) {
        const auto& g = twin.ground_truth();
        // Against where the ring truly is, not the survey the robot knows.
        m.tcp_truth_error_mm = 1e3 * (g.p_map_chamber - twin.true_ring(ring.name)->p_map).norm();
        m.tcp_error_mm = 1e3 * (g.p_map_chamber - true_target).norm();
        m.sealed = g.chamber_sealed;
      }
    }
    m.collisions = twin.ground_truth().collisions;
    m.no_go_entries = twin.ground_truth().no_go_entries;
    m.sim_s = time::to_seconds(clock.now());
    robot.stop();

    ++res.missions_run;
    clean += m.collisions == 0 && m.no_go_entries == 0;
    res.collisions += m.collisions;
    res.no_go_entries += m.no_go_entries;
    res.replans += m.replans;
    res.sim_s += m.sim_s;
    if (m.staging_time_s >= 0.0) {
      staging.add(m.staging_time_s);
      straight.add(m.straight_distance_m);
      length.add(m.path_length_m);
    }
    if (m.tcp_truth_error_mm >= 0.0) {
      ++reached;
      tcp.add(m.tcp_error_mm);
      truth.add(m.tcp_truth_error_mm);
      within += m.tcp_truth_error_mm <= 70.0;
      sealed += m.sealed;
    }
    res.missions.push_back(m);
    if (opt.progress) opt.progress(i + 1, opt.missions);
  }
  const double n = std::max(1, res.missions_run);
  res.obstacle_avoidance_success = clean / n;
  res.reached = reached / n;
  res.within_70mm = within / n;
  res.sealed = sealed / n;
  res.time_to_staging_s_mean = staging.mean();
  res.time_to_staging_s_sigma = staging.sigma();
  res.straight_distance_m_mean = straight.mean();
  res.path_length_m_mean = length.mean();
  res.tcp_error_mm_mean = tcp.mean();
  res.tcp_error_mm_sigma = tcp.sigma();
  res.tcp_truth_error_mm_mean = truth.mean();
  res.tcp_truth_error_mm_sigma = truth.sigma();
  res.tcp_truth_error_mm_max = truth.max();
  res.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return res;
}

}  // namespace we::bench
