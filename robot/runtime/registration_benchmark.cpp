#include "robot/runtime/registration_benchmark.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

#include "robot/geometry/angles.hpp"

namespace we::runtime {

namespace {

struct Accumulator {
  std::vector<double> pos_mm, rot_deg, overlap, time_ms, pos_all_mm, pos_common_mm, map_mm;
  int frames = 0, successes = 0, truth_successes = 0;
};

// One method's answer for one frame, graded against the truth.
struct Graded {
  bool detected = false, registered = false, has_pose = false;
  double pos_mm = 0.0, rot_deg = 0.0, map_mm = 0.0;
};

double mean(const std::vector<double>& v) {
  if (v.empty()) return std::nan("");
  double s = 0.0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}

double median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

std::vector<RegistrationRow> run_registration_benchmark(const RegistrationBenchmarkOptions& opt) {
  if (opt.setups < 1 || opt.runs < 1)
    throw std::invalid_argument("registration benchmark: setups and runs must be >= 1");
  const perception::RingPoseEstimator estimator(opt.pose);
  const perception::RegistrationMethod methods[] = {perception::RegistrationMethod::kIcp,
                                                    perception::RegistrationMethod::kGlobal,
                                                    perception::RegistrationMethod::kGlobalIcp};
  std::vector<RegistrationRow> rows;
  for (const auto& env : opt.environments) {
    if (env.twin.cameras.empty())
      throw std::invalid_argument("registration benchmark: environment '" + env.name +
                                  "' has no camera");
    Accumulator acc[3];
    std::mt19937_64 rng(opt.seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int s = 0; s < opt.setups; ++s) {
      // Around the staging pose (chamber 0.45 m short of the collar); the
      // last three setups turn the robot so the collar sits at the border.
      site::Site site;
      site.name = "bench";
      site.datum = {56.2295, 9.5810, 62.0};
      site::Ring ring{"R", {0.0, 0.0}, 0.05, 0.20};
      ring.tilt_rad = geometry::deg_to_rad(2.0 * std::abs(u(rng)));
      site.rings.push_back(ring);
      const bool border = s >= opt.setups - 3;
      const double yaw =
          geometry::deg_to_rad(border ? std::copysign(28.0, u(rng)) + 3.0 * u(rng) : 8.0 * u(rng));
      const geometry::Pose2 base{-1.05 + 0.06 * u(rng), 0.06 * u(rng), yaw};
      for (int r = 0; r < opt.runs; ++r) {
        sim::TwinParams tp = env.twin;
        tp.seed =
            opt.seed * 100000 + static_cast<std::uint64_t>(s) * 100 + static_cast<std::uint64_t>(r);
        sim::Twin twin(tp, {}, base, site);
        const auto frame = twin.cameras().front()->capture();
        // Ground truth (the renderer's collar pose: the twin's true collar,
        // not the survey, through the camera's true mounting) and what the
        // robot would know of gravity: the attitude through the calibrated
        // mount.
        const geometry::Isometry3 T_map_base = twin.ground_truth().T_map_base_3d();
        const geometry::Isometry3 T_map_camera =
            T_map_base * twin.true_params().cameras.front().T_base_camera;
        const site::Ring& true_ring = *twin.true_ring(ring.name);
        const geometry::Vec2 p_true = true_ring.p_map;
        const geometry::Isometry3 T_map_ring = geometry::make_isometry(
            {p_true.x(), p_true.y(), twin.terrain().height(p_true.x(), p_true.y())},
            {ring.tilt_rad, 0.0, 0.0});
        const geometry::Isometry3 T_camera_ring = T_map_camera.inverse() * T_map_ring;
        // The camera where the robot believes it is: its (here exact) pose
        // through the calibrated mount. Gravity comes that way, and so does
        // where it would put the rim in map.
        const geometry::Isometry3 T_map_camera_believed =
            T_map_base * tp.cameras.front().T_base_camera;
        const geometry::Vec3 up =
            T_map_camera_believed.linear().transpose() * geometry::Vec3::UnitZ();
        // Graded at the rim's centre, where the chamber seats: the template
        // has the site file's height, the true collar its own.
        const geometry::Vec3 p_camera_rim =
            T_camera_ring * geometry::Vec3(0.0, 0.0, true_ring.collar_height_m);
        const geometry::Vec3 p_map_rim = T_map_camera * p_camera_rim;
        Graded graded[3];
        for (int m = 0; m < 3; ++m) {
          const auto res = estimator.estimate(*frame, methods[m], up);
          auto& a = acc[m];
          auto& g = graded[m];
          ++a.frames;
          g.detected = res.detected;
          g.registered = res.registered;
          // A detection gives a pose, registered or the flagged centroid fallback.
          g.has_pose = res.detected && (res.registered || res.used_fallback);
          if (res.detected) {
            a.time_ms.push_back(res.time_ms);  // frames that reached registration
            a.overlap.push_back(res.overlap);
          }
          if (!g.has_pose) continue;
          const geometry::Vec3 rim_seen =
              res.T_camera_ring * geometry::Vec3(0.0, 0.0, ring.collar_height_m);
          g.pos_mm = 1e3 * (rim_seen - p_camera_rim).norm();
          const double c = std::clamp(
              res.T_camera_ring.linear().col(2).dot(T_camera_ring.linear().col(2)), -1.0, 1.0);
          g.rot_deg = geometry::rad_to_deg(std::acos(c));
          g.map_mm = 1e3 * (T_map_camera_believed * rim_seen - p_map_rim).norm();
          a.pos_all_mm.push_back(g.pos_mm);
          if (g.pos_mm < opt.truth_pos_mm && g.rot_deg < opt.truth_rot_deg) ++a.truth_successes;
          if (!res.registered) continue;
          ++a.successes;
          a.pos_mm.push_back(g.pos_mm);
          a.rot_deg.push_back(g.rot_deg);
          a.map_mm.push_back(g.map_mm);
        }
        if (graded[0].registered && graded[1].registered && graded[2].registered)
          for (int m = 0; m < 3; ++m) acc[m].pos_common_mm.push_back(graded[m].pos_mm);
      }
    }
    for (int m = 0; m < 3; ++m) {
      RegistrationRow row;
      row.env = env.name;
      row.method = std::string(perception::to_string(methods[m]));
      row.pos_err_mm = mean(acc[m].pos_mm);
      row.rot_err_deg = mean(acc[m].rot_deg);
      row.overlap = mean(acc[m].overlap);
      row.success = 100.0 * acc[m].successes / std::max(1, acc[m].frames);
      row.truth_success = 100.0 * acc[m].truth_successes / std::max(1, acc[m].frames);
      row.pos_err_all_mm = mean(acc[m].pos_all_mm);
      row.pos_err_common_mm = mean(acc[m].pos_common_mm);
      row.pos_err_map_mm = mean(acc[m].map_mm);
      row.time_ms_median = median(acc[m].time_ms);
      row.frames = acc[m].frames;
      rows.push_back(row);
    }
  }
  return rows;
}

}  // namespace we::runtime
