#include "robot/config/robot_config.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

#include "robot/gas/flux.hpp"
#include "robot/geometry/geodesy.hpp"

namespace we::config {

namespace {

using geometry::Vec2;

void read_cameras(YamlReader& r, const YAML::Node& n,
                  const std::vector<runtime::StaticFrame>& frames,
                  std::vector<runtime::CameraConfig>& out) {
  if (!n.IsDefined()) return;
  if (!is_sequence(n)) return r.add("robot.cameras", "expected a list of cameras", n);
  out.clear();
  for (std::size_t i = 0; i < n.size(); ++i) {
    const std::string p = "robot.cameras[" + std::to_string(i) + "]";
    if (!r.expect_map(n[i], p)) continue;
    runtime::CameraConfig c;
    auto& k = c.intrinsics;
    r.read_fields(n[i], p,
                  {{"name", &c.name},
                   {"frame", &c.frame_id},
                   {"width_px", &k.width},
                   {"height_px", &k.height},
                   {"fx_px", &k.fx},
                   {"fy_px", &k.fy},
                   {"cx_px", &k.cx},
                   {"cy_px", &k.cy},
                   {"min_range_m", &k.min_range_m},
                   {"max_range_m", &k.max_range_m}});
    if (c.name.empty()) r.add(p + ".name", "is required", n[i]);
    const bool mounted = std::any_of(frames.begin(), frames.end(), [&](const auto& f) {
      return f.parent == "base_link" && f.child == c.frame_id;
    });
    if (!mounted)
      r.add(p + ".frame",
            "must name a child of base_link in robot.frames (got '" + c.frame_id + "')",
            n[i]["frame"]);
    r.add_validation(n[i], p, k.validate());
    out.push_back(c);
  }
}

// robot.localization; the GNSS lever arms come from the gps_main and gps_aux frames.
void read_localization(YamlReader& r, const YAML::Node& n,
                       const std::vector<runtime::StaticFrame>& frames,
                       runtime::LocalizationParams& out) {
  for (const auto& f : frames) {
    if (f.parent != "base_link") continue;
    if (f.child == "gps_main") out.position.p_base_gnss_main = f.T_parent_child.translation();
    if (f.child == "gps_aux") out.position.p_base_gnss_aux = f.T_parent_child.translation();
  }
  if (!r.expect_map(n, "robot.localization") || !n.IsDefined()) {
    r.add_validation(n, "robot.localization", out.validate());
    return;
  }
  const std::string p = "robot.localization";
  r.read_fields(n, p,
                {{"output_rate_hz", &out.output_rate_hz},
                 {"twist_rate_hz", &out.twist_rate_hz},
                 {"stationary_twist_rate_hz", &out.stationary_twist_rate_hz},
                 {"stationary_after_s", &out.stationary_after_s},
                 {"stationary_max_speed_mps", &out.stationary_max_speed_mps},
                 {"stationary_max_yaw_rate_rps", &out.stationary_max_yaw_rate_rps},
                 {"accel_range_mps2", &out.accel_range_mps2},
                 {"encoder_accel_tau_s", &out.encoder_accel_tau_s},
                 {"gnss_latency_s", &out.gnss_latency_s}},
                {"velocity_ukf", "position_ukf", "ring_landmarks", "attitude"});
  const YAML::Node attitude = child(n, "attitude");
  if (r.expect_map(attitude, p + ".attitude")) {
    r.read_fields(attitude, p + ".attitude",
                  {{"kp", &out.attitude.kp},
                   {"ki", &out.attitude.ki},
                   {"max_bias_dps", &out.attitude.max_bias_dps},
                   {"accel_gate_mps2", &out.attitude.accel_gate_mps2}},
                  {"source"});
    std::string source = "own";
    r.get(attitude, "source", p + ".attitude", source);
    if (source == "own" || source == "device")
      out.device_attitude = source == "device";
    else
      r.add(p + ".attitude.source", "must be own or device (got '" + source + "')",
            attitude["source"]);
  }
  r.read_fields(child(n, "ring_landmarks"), p + ".ring_landmarks",
                {{"enabled", &out.ring_landmarks.enabled},
                 {"sigma_m", &out.ring_landmarks.sigma_m},
                 {"sigma_per_m", &out.ring_landmarks.sigma_per_m}});
  auto& v = out.velocity;
  r.read_fields(child(n, "velocity_ukf"), p + ".velocity_ukf",
                {{"odom_vx_sigma_mps", &v.odom_vx_sigma_mps},
                 {"odom_vx_sigma_per_mps", &v.odom_vx_sigma_per_mps},
                 {"odom_vx_sigma_per_rps", &v.odom_vx_sigma_per_rps},
                 {"odom_vy_sigma_mps", &v.odom_vy_sigma_mps},
                 {"odom_vy_sigma_per_mps2", &v.odom_vy_sigma_per_mps2},
                 {"odom_vz_sigma_mps", &v.odom_vz_sigma_mps},
                 {"odom_wz_sigma_rps", &v.odom_wz_sigma_rps},
                 {"odom_wz_sigma_per_rps", &v.odom_wz_sigma_per_rps},
                 {"gyro_sigma_dps", &v.gyro_sigma_dps},
                 {"accel_sigma_mps2", &v.accel_sigma_mps2},
                 {"accel_bias_sigma_mps2", &v.accel_bias_sigma_mps2},
                 {"accel_bias_random_walk", &v.accel_bias_random_walk},
                 {"odometry_timeout_s", &v.odometry_timeout_s},
                 {"imu_timeout_s", &v.imu_timeout_s}});
  auto& q = out.position;
  r.read_fields(child(n, "position_ukf"), p + ".position_ukf",
                {{"attitude_sigma_deg", &q.attitude_sigma_deg},
                 {"gnss_correlated_sigma_m", &q.gnss_correlated_sigma_m},
                 {"gnss_correlated_vertical_sigma_m", &q.gnss_correlated_vertical_sigma_m},
                 {"float_inflation", &q.float_inflation},
                 {"gate_position", &q.gate_position},
                 {"gate_heading", &q.gate_heading},
                 {"gate_landmark", &q.gate_landmark},
                 {"gate_after_outage", &q.gate_after_outage},
                 {"recovery_window_s", &q.recovery_window_s},
                 {"gnss_timeout_s", &q.gnss_timeout_s},
                 {"reinit_after_s", &q.reinit_after_s},
                 {"twist_timeout_s", &q.twist_timeout_s},
                 {"history_s", &q.history_s},
                 {"max_output_step_m", &q.max_output_step_m},
                 {"position_random_walk", &q.position_random_walk},
                 {"velocity_random_walk", &q.velocity_random_walk},
                 {"accel_sigma_mps2", &q.accel_sigma_mps2},
                 {"scale_random_walk", &q.scale_random_walk},
                 {"turn_slip_random_walk", &q.turn_slip_random_walk},
                 {"lateral_slip_random_walk", &q.lateral_slip_random_walk}});
  r.add_validation(n, p, out.validate());
}

// robot.perception: when to look, the detector (classical, or an ONNX model
// whose path is relative to the config folder) and the registration method.
void read_perception(YamlReader& r, const YAML::Node& n, const std::filesystem::path& config_dir,
                     runtime::RingPerceptionParams& out) {
  const std::string p = "robot.perception";
  if (!r.expect_map(n, p) || !n.IsDefined()) {
    r.add_validation(n, p, out.validate());
    return;
  }
  std::string method(perception::to_string(out.method));
  r.read_fields(n, p,
                {{"enabled", &out.enabled},
                 {"camera", &out.camera},
                 {"rate_hz", &out.rate_hz},
                 {"max_range_m", &out.max_range_m},
                 {"max_survey_offset_m", &out.max_survey_offset_m},
                 {"while_following", &out.while_following},
                 {"method", &method},
                 {"min_overlap", &out.pose.min_overlap}},
                {"detector", "model"});
  if (!perception::registration_method_from_string(method, out.method))
    r.add(p + ".method", "must be icp, global or global_icp (got '" + method + "')", n["method"]);
  auto& d = out.pose.detector;
  r.read_fields(child(n, "detector"), p + ".detector",
                {{"max_saturation", &d.max_saturation},
                 {"min_relative_value", &d.min_relative_value},
                 {"seed_max_saturation", &d.seed_max_saturation},
                 {"grow_relative_value", &d.grow_relative_value},
                 {"grow_depth_step_m", &d.grow_depth_step_m},
                 {"diameter_tolerance", &d.diameter_tolerance},
                 {"min_area_px", &d.min_area_px},
                 {"min_confidence", &d.min_confidence}});
  auto& m = out.pose.model;
  r.read_fields(child(n, "model"), p + ".model",
                {{"path", &m.model_path},
                 {"input_size", &m.input_size},
                 {"ring_class", &m.ring_class},
                 {"score_threshold", &m.score_threshold},
                 {"nms_iou", &m.nms_iou},
                 {"mask_threshold", &m.mask_threshold}});
  if (!m.model_path.empty() && std::filesystem::path(m.model_path).is_relative())
    m.model_path = (config_dir / m.model_path).lexically_normal().string();
  r.add_validation(n, p, out.validate());
}

// robot.navigation (the navigator, its pure pursuit and the TCP alignment)
// and robot.velocity_loop. The TCP's lever comes from the tcp frame.
void read_navigation(YamlReader& r, const YAML::Node& nav, const YAML::Node& vel,
                     const std::vector<runtime::StaticFrame>& frames, runtime::RobotParams& out) {
  auto& n = out.navigation;
  for (const auto& f : frames)
    if (f.parent == "base_link" && f.child == "tcp")
      n.aligner.tcp_offset_x_m = f.T_parent_child.translation().x();
  const std::string p = "robot.navigation";
  if (r.expect_map(nav, p) && nav.IsDefined()) {
    r.read_fields(nav, p,
                  {{"max_replans", &n.max_replans},
                   {"replan_tracking_error_m", &n.replan_tracking_error_m},
                   {"blocked_replan_after_s", &n.blocked_replan_after_s},
                   {"timeout_s", &n.timeout_s},
                   {"ring_wait_s", &n.ring_wait_s},
                   {"ring_frames", &n.ring_frames},
                   {"retarget_until_m", &n.retarget_until_m},
                   {"ring_max_offset_m", &n.ring_max_offset_m},
                   {"backout_max_m", &n.backout_max_m},
                   {"backout_speed_mps", &n.backout_speed_mps},
                   {"after_closure_backout_m", &n.after_closure_backout_m}},
                  {"pure_pursuit", "alignment"});
    auto& q = n.rpp;
    r.read_fields(child(nav, "pure_pursuit"), p + ".pure_pursuit",
                  {{"desired_speed_mps", &q.desired_speed_mps},
                   {"lookahead_time_s", &q.lookahead_time_s},
                   {"min_lookahead_m", &q.min_lookahead_m},
                   {"max_lookahead_m", &q.max_lookahead_m},
                   {"rotate_to_heading_angle_rad", &q.rotate_to_heading_angle_rad},
                   {"rotate_to_heading_rate_rps", &q.rotate_to_heading_rate_rps},
                   {"rotate_exit_fraction", &q.rotate_exit_fraction},
                   {"rotate_gain", &q.rotate_gain},
                   {"max_yaw_rate_rps", &q.max_yaw_rate_rps},
                   {"max_linear_accel_mps2", &q.max_linear_accel_mps2},
                   {"max_angular_accel_rps2", &q.max_angular_accel_rps2},
                   {"regulated_min_radius_m", &q.regulated_min_radius_m},
                   {"regulated_min_speed_mps", &q.regulated_min_speed_mps},
                   {"cost_scaling_dist_m", &q.cost_scaling_dist_m},
                   {"cost_scaling_gain", &q.cost_scaling_gain},
                   {"approach_scaling_dist_m", &q.approach_scaling_dist_m},
                   {"min_approach_speed_mps", &q.min_approach_speed_mps},
                   {"goal_tolerance_m", &q.goal_tolerance_m},
                   {"goal_yaw_tolerance_rad", &q.goal_yaw_tolerance_rad},
                   {"cusp_tolerance_m", &q.cusp_tolerance_m},
                   {"collision_lookahead_s", &q.collision_lookahead_s},
                   {"use_curvature_regulation", &q.use_curvature_regulation},
                   {"use_cost_regulation", &q.use_cost_regulation}});
    auto& a = n.aligner;
    r.read_fields(child(nav, "alignment"), p + ".alignment",
                  {{"kp_along", &a.kp_along},
                   {"ki_along", &a.ki_along},
                   {"kp_across", &a.kp_across},
                   {"ki_across", &a.ki_across},
                   {"integral_limit_m_s", &a.integral_limit_m_s},
                   {"max_speed_mps", &a.max_speed_mps},
                   {"max_yaw_rate_rps", &a.max_yaw_rate_rps},
                   {"max_accel_mps2", &a.max_accel_mps2},
                   {"min_speed_mps", &a.min_speed_mps},
                   {"tolerance_m", &a.tolerance_m},
                   {"settle_m", &a.settle_m},
                   {"settle_s", &a.settle_s},
                   {"timeout_s", &a.timeout_s},
                   {"gravity_correction", &a.gravity_correction},
                   {"pivot_above_rim_m", &a.pivot_above_rim_m}});
  }
  r.add_validation(nav, p, n.validate());
  auto& v = out.velocity_loop;
  if (r.expect_map(vel, "robot.velocity_loop") && vel.IsDefined()) {
    r.read_fields(vel, "robot.velocity_loop",
                  {{"enabled", &v.enabled},
                   {"kp", &v.kp},
                   {"ki", &v.ki},
                   {"kd", &v.kd},
                   {"max_correction_rpm", &v.max_correction_rpm},
                   {"stop_rpm", &v.stop_rpm}});
  }
  r.add_validation(vel, "robot.velocity_loop", v.validate());
}

// `sim.profile` names a noise profile (config/sim/<name>.yaml, or a path
// relative to the config folder) holding sim keys; the config's own sim keys
// are laid over it, so a profile sets the scene and the config tunes it.
// A profile file, with the profile it `extends` (one file may build on
// another: wetland_edge is outdoor with trees) laid under it.
std::optional<YAML::Node> load_profile(YamlReader& r, const std::string& profile,
                                       const YAML::Node& where,
                                       const std::filesystem::path& config_dir, int depth) {
  std::filesystem::path file = profile;
  if (file.extension() != ".yaml" && file.extension() != ".yml")
    file = std::filesystem::path("sim") / (profile + ".yaml");
  if (file.is_relative()) file = config_dir / file;
  if (!std::filesystem::exists(file)) {
    r.add("sim.profile",
          "no profile file " + file.string() +
              " (expected indoor, outdoor, wetland_edge or a .yaml path)",
          where);
    return std::nullopt;
  }
  YAML::Node base;
  try {
    base = load_yaml_file(file);
  } catch (const ConfigError& e) {
    r.add("sim.profile", e.what(), where);
    return std::nullopt;
  }
  if (!is_map(base)) {
    r.add("sim.profile", file.string() + " must be a map of sim keys", where);
    return std::nullopt;
  }
  if (base["profile"]) r.add("sim.profile", file.string() + " must not name another profile");
  const YAML::Node extends = base["extends"];
  if (!extends) return base;
  if (!extends.IsScalar() || extends.Scalar().empty()) {
    r.add("sim.profile", file.string() + ": extends must name a profile", where);
    return std::nullopt;
  }
  if (depth >= 4) {
    r.add("sim.profile", file.string() + ": profiles extend each other more than 4 deep (a cycle?)",
          where);
    return std::nullopt;
  }
  const std::string parent = extends.Scalar();
  base.remove("extends");
  const auto under = load_profile(r, parent, where, config_dir, depth + 1);
  if (!under) return std::nullopt;
  return merge_over(*under, base);
}

YAML::Node with_profile(YamlReader& r, const YAML::Node& sim,
                        const std::filesystem::path& config_dir) {
  std::string profile;
  if (!r.get(sim, "profile", "sim", profile) || profile.empty()) return sim;
  const auto base = load_profile(r, profile, sim["profile"], config_dir, 0);
  if (!base) return sim;
  return merge_over(*base, sim);
}

void read_frames(YamlReader& r, const YAML::Node& n, const std::string& path,
                 std::vector<runtime::StaticFrame>& out) {
  if (!n.IsDefined()) return;
  if (!is_sequence(n)) {
    r.add(path, "expected a list of frames", n);
    return;
  }
  out.clear();
  for (std::size_t i = 0; i < n.size(); ++i) {
    const auto& f = n[i];
    const std::string p = path + "[" + std::to_string(i) + "]";
    if (!r.expect_map(f, p)) continue;
    r.expect_keys(f, p, {"parent", "child", "xyz_m", "rpy_rad"});
    runtime::StaticFrame sf;
    r.get(f, "parent", p, sf.parent);
    r.get(f, "child", p, sf.child);
    if (sf.parent.empty() || sf.child.empty()) r.add(p, "needs parent and child frame names", f);
    std::vector<double> xyz{0, 0, 0};
    std::vector<double> rpy{0, 0, 0};
    if (f["xyz_m"]) read_vec(r, f["xyz_m"], p + ".xyz_m", 3, xyz);
    if (f["rpy_rad"]) read_vec(r, f["rpy_rad"], p + ".rpy_rad", 3, rpy);
    sf.T_parent_child = geometry::make_isometry(geometry::Vec3(xyz[0], xyz[1], xyz[2]),
                                                geometry::Rpy{rpy[0], rpy[1], rpy[2]});
    out.push_back(sf);
  }
}

void read_executor(YamlReader& r, const YAML::Node& n, const std::string& path,
                   time::ExecutorParams& out) {
  if (!r.expect_map(n, path)) return;
  r.expect_keys(n, path, {"mode", "sim_speed", "realtime_priority"});
  std::string mode;
  if (r.get(n, "mode", path, mode)) {
    if (mode == "paced") {
      out.mode = time::ExecutorMode::kPaced;
    } else if (mode == "lockstep") {
      out.mode = time::ExecutorMode::kLockstep;
    } else {
      r.add(path + ".mode", "expected 'paced' or 'lockstep' (got '" + mode + "')", n["mode"]);
    }
  }
  r.get(n, "sim_speed", path, out.speed_factor);
  r.get(n, "realtime_priority", path, out.realtime_priority);
  std::vector<std::string> errors;
  for (auto e : out.validate()) {
    if (e.rfind("speed_factor", 0) == 0) e.replace(0, 12, "sim_speed");
    errors.push_back(e);
  }
  r.add_validation(n, path, errors);
}

void read_lift_and_sampling(YamlReader& r, const YAML::Node& l, const YAML::Node& sm,
                            runtime::RobotParams& out) {
  if (r.expect_map(l, "lift") && l.IsDefined()) {
    auto& p = out.lift;
    r.read_fields(l, "lift",
                  {{"steps_per_mm", &p.steps_per_mm},
                   {"max_speed_mm_s", &p.max_speed_mm_s},
                   {"accel_mm_s2", &p.accel_mm_s2},
                   {"soft_limit_mm", &p.soft_limit_mm},
                   {"lower_max_mm", &p.lower_max_mm},
                   {"overtravel_mm", &p.overtravel_mm},
                   {"home_timeout_s", &p.home_timeout_s},
                   {"move_margin_s", &p.move_margin_s},
                   {"link_timeout_s", &p.link_timeout_s},
                   {"top_clear_mm", &p.top_clear_mm},
                   {"fault_retry_interval_s", &p.fault_retry_interval_s},
                   {"fault_retries", &p.fault_retries}});
    r.add_validation(l, "lift", p.validate());
  }
  if (r.expect_map(sm, "sampling") && sm.IsDefined()) {
    auto& p = out.sampling;
    double area_cm2 = p.chamber.area_m2 * 1e4, volume_l = p.chamber.volume_m3 * 1e3;
    double p_kpa = p.chamber.pressure_pa * 1e-3, t_c = p.chamber.temperature_k - 273.15;
    std::string hm_method(gas::to_string(p.flux.hm_method));
    r.read_fields(sm, "sampling",
                  {{"closure_s", &p.closure_s},
                   {"max_tcp_ring_distance_m", &p.max_tcp_ring_distance_m},
                   {"chamber_area_cm2", &area_cm2},
                   {"chamber_volume_l", &volume_l},
                   {"chamber_pressure_kpa", &p_kpa},
                   {"chamber_temperature_c", &t_c},
                   {"dead_band_s", &p.flux.dead_band_s},
                   {"crop_end_s", &p.flux.crop_end_s},
                   {"hm_method", &hm_method},
                   {"gas_poll_hz", &p.gas_poll_hz},
                   {"analyzer_silence_s", &p.analyzer_silence_s},
                   {"lift_timeout_s", &p.lift_timeout_s}},
                  {"steps"});
    const YAML::Node steps = sm["steps"];
    if (r.expect_map(steps, "sampling.steps")) {
      auto& st = p.flux.steps;
      r.read_fields(steps, "sampling.steps",
                    {{"enabled", &st.enabled},
                     {"window_s", &st.window_s},
                     {"min_window_s", &st.min_window_s},
                     {"gap_s", &st.gap_s},
                     {"response_tau_s", &st.response_tau_s},
                     {"threshold_sigma", &st.threshold_sigma},
                     {"min_precisions", &st.min_precisions},
                     {"remove_rises", &st.remove_rises}});
    }
    if (const auto m = gas::hm_method_from_string(hm_method)) {
      p.flux.hm_method = *m;
    } else {
      r.add("sampling.hm_method", "must be goflux or licor (got '" + hm_method + "')",
            sm["hm_method"]);
    }
    p.chamber = {area_cm2 * 1e-4, volume_l * 1e-3, p_kpa * 1e3, t_c + 273.15};
    std::vector<std::string> errors;
    for (auto e : p.validate()) {
      for (const auto& [from, to] : {std::pair{"chamber.area_m2", "chamber_area_cm2"},
                                     {"chamber.volume_m3", "chamber_volume_l"},
                                     {"chamber.pressure_pa", "chamber_pressure_kpa"},
                                     {"chamber.temperature_k", "chamber_temperature_c"},
                                     {"flux.dead_band_s", "dead_band_s"},
                                     {"flux.crop_end_s", "crop_end_s"},
                                     {"flux.steps.", "steps."}}) {
        if (e.rfind(from, 0) == 0) e.replace(0, std::string(from).size(), to);
      }
      errors.push_back(e);
    }
    r.add_validation(sm, "sampling", errors);
  }
}

void read_mission(YamlReader& r, const YAML::Node& n, mission::MissionParams& p) {
  if (!r.expect_map(n, "mission") || !n.IsDefined()) return;
  r.read_fields(n, "mission",
                {{"require_rtk", &p.require_rtk},
                 {"positioning_timeout_s", &p.positioning_timeout_s},
                 {"max_position_sigma_m", &p.max_position_sigma_m},
                 {"navigation_timeout_s", &p.navigation_timeout_s},
                 {"sampling_margin_s", &p.sampling_margin_s},
                 {"gnss_wait_timeout_s", &p.gnss_wait_timeout_s},
                 {"return_timeout_s", &p.return_timeout_s},
                 {"low_battery_fraction", &p.low_battery_fraction},
                 {"max_pause_s", &p.max_pause_s},
                 {"battery_capacity_wh", &p.battery_capacity_wh},
                 {"idle_power_w", &p.idle_power_w},
                 {"drive_energy_wh_per_m", &p.drive_energy_wh_per_m},
                 {"tour_speed_mps", &p.tour_speed_mps},
                 {"tour_path_factor", &p.tour_path_factor},
                 {"ring_overhead_s", &p.ring_overhead_s},
                 {"reseat_on_bad_closure", &p.reseat_on_bad_closure},
                 {"qc_min_co2_r2", &p.qc_min_co2_r2},
                 {"qc_fit_min_flux_over_mdf", &p.qc_fit_min_flux_over_mdf},
                 {"qc_max_g_factor", &p.qc_max_g_factor},
                 {"qc_max_co2_drop_ppm", &p.qc_max_co2_drop_ppm}});
  r.add_validation(n, "mission", p.validate());
}

void read_planning(YamlReader& r, const YAML::Node& n, PlanningConfig& out) {
  if (!r.expect_map(n, "planning") || !n.IsDefined()) return;
  r.expect_keys(n, "planning", {"costmap", "hybrid_astar", "smoother", "staging"});
  const YAML::Node c = n["costmap"];
  if (r.expect_map(c, "planning.costmap")) {
    const std::string p = "planning.costmap";
    auto& cm = out.costmap;
    r.read_fields(c, p,
                  {{"resolution_m", &cm.resolution_m},
                   {"padding_m", &cm.padding_m},
                   {"inflation_radius_m", &cm.inflation_radius_m},
                   {"cost_scaling_factor", &cm.cost_scaling_factor},
                   {"collar_radius_m", &cm.collar_radius_m},
                   {"max_side_m", &cm.max_side_m}});
    std::vector<std::string> errors;
    for (const auto& e : cm.validate(out.footprint)) {
      if (e.rfind("footprint.", 0) != 0) errors.push_back(e);  // reported under robot.footprint
    }
    r.add_validation(c, p, errors);
  }
  const YAML::Node h = n["hybrid_astar"];
  if (r.expect_map(h, "planning.hybrid_astar")) {
    const std::string p = "planning.hybrid_astar";
    auto& ha = out.hybrid;
    r.read_fields(h, p,
                  {{"angle_bins", &ha.angle_bins},
                   {"min_turning_radius_m", &ha.min_turning_radius_m},
                   {"cost_penalty", &ha.cost_penalty},
                   {"reverse_penalty", &ha.reverse_penalty},
                   {"non_straight_penalty", &ha.non_straight_penalty},
                   {"change_penalty", &ha.change_penalty},
                   {"retrospective_penalty", &ha.retrospective_penalty},
                   {"allow_reverse", &ha.allow_reverse},
                   {"max_iterations", &ha.max_iterations},
                   {"max_planning_time_s", &ha.max_planning_time_s},
                   {"analytic_expansion_ratio", &ha.analytic_expansion_ratio},
                   {"analytic_expansion_max_length_m", &ha.analytic_expansion_max_length_m},
                   {"lookup_table_half_window_m", &ha.lookup_table_half_window_m},
                   {"goal_tolerance_m", &ha.goal_tolerance_m},
                   {"footprint_margin_m", &ha.footprint_margin_m},
                   {"relax_after_iterations", &ha.relax_after_iterations},
                   {"relaxed_heuristic_weight", &ha.relaxed_heuristic_weight}});
    r.add_validation(h, p, ha.validate());
    if (ha.min_turning_radius_m < out.costmap.resolution_m) {
      r.add(
          p + ".min_turning_radius_m",
          "must be at least one costmap cell (" + std::to_string(out.costmap.resolution_m) + " m)",
          h["min_turning_radius_m"]);
    }
  }
  const YAML::Node sm = n["smoother"];
  if (r.expect_map(sm, "planning.smoother")) {
    const std::string p = "planning.smoother";
    auto& so = out.smoother;
    r.read_fields(sm, p,
                  {{"w_smooth", &so.w_smooth},
                   {"w_data", &so.w_data},
                   {"tolerance", &so.tolerance},
                   {"max_iterations", &so.max_iterations},
                   {"spacing_m", &so.spacing_m}});
    r.add_validation(sm, p, out.smoother.validate());
  }
  const YAML::Node st = n["staging"];
  if (r.expect_map(st, "planning.staging")) {
    const std::string p = "planning.staging";
    auto& sg = out.staging;
    r.read_fields(st, p,
                  {{"tcp_distance_m", &sg.tcp_distance_m},
                   {"tcp_offset_x_m", &sg.tcp_offset_x_m},
                   {"final_tcp_distance_m", &sg.final_tcp_distance_m},
                   {"headings", &sg.headings},
                   {"approach_step_m", &sg.approach_step_m},
                   {"heading_weight", &sg.heading_weight}});
    r.add_validation(st, p, out.staging.validate());
  }
}

}  // namespace

RobotConfig read_robot_config(const YAML::Node& root, const std::filesystem::path& config_dir,
                              YamlReader& r) {
  RobotConfig cfg;
  std::string site_file;
  if (r.get(root, "site_file", "", site_file)) {
    std::filesystem::path p(site_file);
    cfg.site_file = p.is_absolute() ? p : (config_dir / p).lexically_normal();
  } else {
    r.add("site_file", "is required (path of the site YAML file)");
  }

  const YAML::Node robot = root["robot"];
  if (r.expect_map(robot, "robot") && robot.IsDefined()) {
    r.expect_keys(robot, "robot",
                  {"kinematics", "footprint", "frames", "cameras", "loop", "demo", "teleop",
                   "watchdog", "localization", "perception", "navigation", "velocity_loop"});
    const YAML::Node fp = robot["footprint"];
    if (r.expect_map(fp, "robot.footprint")) {
      auto& f = cfg.planning.footprint;
      r.read_fields(fp, "robot.footprint",
                    {{"length_m", &f.length_m},
                     {"width_m", &f.width_m},
                     {"center_offset_x_m", &f.center_offset_x_m}});
      r.add_validation(fp, "robot.footprint", f.validate());
    }
    auto& p = cfg.robot;

    const YAML::Node k = robot["kinematics"];
    if (r.expect_map(k, "robot.kinematics")) {
      auto& kin = p.kinematics;
      r.read_fields(k, "robot.kinematics",
                    {{"track_separation_m", &kin.track_separation_m},
                     {"sprocket_radius_m", &kin.sprocket_radius_m},
                     {"gear_ratio", &kin.gear_ratio},
                     {"max_motor_rpm", &kin.max_motor_rpm}});
      r.add_validation(k, "robot.kinematics", kin.validate());
    }

    read_frames(r, robot["frames"], "robot.frames", p.frames);
    read_cameras(r, robot["cameras"], p.frames, p.cameras);
    read_localization(r, robot["localization"], p.frames, p.localization);
    read_perception(r, robot["perception"], config_dir, p.perception);
    read_navigation(r, robot["navigation"], robot["velocity_loop"], p.frames, p);

    const YAML::Node loop = robot["loop"];
    if (r.expect_map(loop, "robot.loop")) {
      r.expect_keys(loop, "robot.loop", {"executor", "rates_hz"});
      read_executor(r, child(loop, "executor"), "robot.loop.executor", p.executor);
      const YAML::Node rates = child(loop, "rates_hz");
      if (r.expect_map(rates, "robot.loop.rates_hz")) {
        const std::string rp = "robot.loop.rates_hz";
        auto& rt = p.rates;
        r.read_fields(rates, rp,
                      {{"encoders", &rt.encoders_hz},
                       {"control", &rt.control_hz},
                       {"telemetry", &rt.telemetry_hz},
                       {"battery", &rt.battery_hz},
                       {"pose_log", &rt.pose_log_hz},
                       {"imu", &rt.imu_hz},
                       {"gnss", &rt.gnss_hz}});
        r.add_validation(rates, rp, rt.validate());
      }
    }

    const YAML::Node demo = robot["demo"];
    if (r.expect_map(demo, "robot.demo")) {
      const std::string dp = "robot.demo";
      r.read_fields(demo, dp,
                    {{"on_start", &p.demo_on_start},
                     {"cruise_speed_mps", &p.demo.cruise_speed_mps},
                     {"max_yaw_rate_rps", &p.demo.max_yaw_rate_rps},
                     {"heading_gain", &p.demo.heading_gain},
                     {"arrive_radius_m", &p.demo.arrive_radius_m},
                     {"rotate_in_place_rad", &p.demo.rotate_in_place_rad}});
      r.add_validation(demo, dp, p.demo.validate());
    }

    const YAML::Node teleop = robot["teleop"];
    if (r.expect_map(teleop, "robot.teleop")) {
      const std::string tp = "robot.teleop";
      r.read_fields(teleop, tp,
                    {{"timeout_s", &p.teleop.timeout_s},
                     {"max_speed_mps", &p.teleop.max_speed_mps},
                     {"max_yaw_rate_rps", &p.teleop.max_yaw_rate_rps}});
      r.add_validation(teleop, tp, p.teleop.validate());
    }

    const YAML::Node watchdog = robot["watchdog"];
    if (r.expect_map(watchdog, "robot.watchdog")) {
      r.read_fields(watchdog, "robot.watchdog", {{"imu_timeout_s", &p.watchdog.imu_timeout_s}});
      r.add_validation(watchdog, "robot.watchdog", p.watchdog.validate());
    }
  }

  read_planning(r, root["planning"], cfg.planning);
  read_lift_and_sampling(r, root["lift"], root["sampling"], cfg.robot);
  read_mission(r, root["mission"], cfg.robot.mission);
  cfg.robot.footprint = cfg.planning.footprint;
  cfg.robot.costmap = cfg.planning.costmap;
  cfg.robot.planning = {cfg.planning.hybrid, cfg.planning.smoother, cfg.planning.staging};
  // The staging pose is placed for the chamber the aligner drives: one lever for both.
  if (std::abs(cfg.planning.staging.tcp_offset_x_m - cfg.robot.navigation.aligner.tcp_offset_x_m) >
      1e-3) {
    r.add("planning.staging.tcp_offset_x_m",
          "must equal the tcp frame's x in robot.frames (" +
              std::to_string(cfg.robot.navigation.aligner.tcp_offset_x_m) + " m; got " +
              std::to_string(cfg.planning.staging.tcp_offset_x_m) + ")");
  }

  const YAML::Node sim = with_profile(r, root["sim"], config_dir);
  if (r.expect_map(sim, "sim") && sim.IsDefined()) {
    const std::string sp = "sim";
    r.expect_keys(sim, sp,
                  {"enabled",
                   "seed",
                   "physics_rate_hz",
                   "motor_time_constant_s",
                   "encoder_rate_hz",
                   "encoder_counts_per_rev",
                   "encoder_rpm_noise",
                   "drive_watchdog_s",
                   "motor_load_droop",
                   "motor_grade_droop",
                   "battery",
                   "slip",
                   "imu",
                   "gnss",
                   "terrain",
                   "body",
                   "profile",
                   "camera",
                   "seat_leak_probability",
                   "ring_survey_sigma_m",
                   "calibration",
                   "gas"});
    const YAML::Node gas = sim["gas"];
    if (r.expect_map(gas, "sim.gas")) {
      auto& g = cfg.twin.gas;
      r.read_fields(gas, "sim.gas",
                    {{"volume_m3", &g.volume_m3},
                     {"area_m2", &g.area_m2},
                     {"pressure_pa", &g.pressure_pa},
                     {"ambient_co2_ppm", &g.ambient_co2_ppm},
                     {"ambient_ch4_ppb", &g.ambient_ch4_ppb},
                     {"ambient_n2o_ppb", &g.ambient_n2o_ppb},
                     {"h2o_ppm", &g.h2o_ppm},
                     {"air_temperature_k", &g.air_temperature_k},
                     {"air_temperature_sigma_k", &g.air_temperature_sigma_k},
                     {"air_temperature_tau_s", &g.air_temperature_tau_s},
                     {"sun_warming_k", &g.sun_warming_k},
                     {"warming_tau_s", &g.warming_tau_s},
                     {"thermistor_noise_k", &g.thermistor_noise_k},
                     {"water_table_min_m", &g.water_table_min_m},
                     {"water_table_max_m", &g.water_table_max_m},
                     {"air_porosity_min", &g.air_porosity_min},
                     {"air_porosity_max", &g.air_porosity_max},
                     {"total_porosity", &g.total_porosity},
                     {"co2_free_air_diffusivity_m2_s", &g.co2_free_air_diffusivity_m2_s},
                     {"production_depth_m", &g.production_depth_m},
                     {"ch4_production_depth_m", &g.ch4_production_depth_m},
                     {"soil_layers", &g.soil_layers},
                     {"kappa_leak_per_s", &g.kappa_leak_per_s},
                     {"leak_base_per_s", &g.leak_base_per_s},
                     {"leak_at_seal_radius_per_s", &g.leak_at_seal_radius_per_s},
                     {"leak_at_compliance_per_s", &g.leak_at_compliance_per_s},
                     {"tubing_delay_s", &g.tubing_delay_s},
                     {"mixing_tau_s", &g.mixing_tau_s},
                     {"ebullition_per_h", &g.ebullition_per_h},
                     {"ebullition_rate_sigma_log", &g.ebullition_rate_sigma_log},
                     {"ebullition_median_ppb", &g.ebullition_median_ppb},
                     {"ebullition_sigma_log", &g.ebullition_sigma_log},
                     {"ebullition_min_ppb", &g.ebullition_min_ppb},
                     {"co2_noise_ppm", &g.co2_noise_ppm},
                     {"ch4_noise_ppb", &g.ch4_noise_ppb},
                     {"n2o_noise_ppb", &g.n2o_noise_ppb},
                     {"h2o_noise_ppm", &g.h2o_noise_ppm},
                     {"report_rate_hz", &g.report_rate_hz}});
    }
    const YAML::Node calibration = sim["calibration"];
    if (r.expect_map(calibration, "sim.calibration")) {
      auto& ce = cfg.twin.calibration;
      r.read_fields(calibration, "sim.calibration",
                    {{"antenna_sigma_m", &ce.antenna_sigma_m},
                     {"imu_mount_sigma_deg", &ce.imu_mount_sigma_deg},
                     {"camera_position_sigma_m", &ce.camera_position_sigma_m},
                     {"camera_rotation_sigma_deg", &ce.camera_rotation_sigma_deg},
                     {"track_separation_sigma", &ce.track_separation_sigma},
                     {"sprocket_radius_sigma", &ce.sprocket_radius_sigma},
                     {"tcp_offset_sigma_m", &ce.tcp_offset_sigma_m},
                     {"collar_diameter_sigma_m", &ce.collar_diameter_sigma_m},
                     {"collar_height_sigma_m", &ce.collar_height_sigma_m}});
    }
    const YAML::Node camera = sim["camera"];
    if (r.expect_map(camera, "sim.camera")) {
      auto& cn = cfg.twin.camera_noise;
      r.read_fields(camera, "sim.camera",
                    {{"depth_noise_per_m2", &cn.depth_noise_per_m2},
                     {"hole_fraction", &cn.hole_fraction},
                     {"edge_hole_fraction", &cn.edge_hole_fraction},
                     {"edge_threshold", &cn.edge_threshold},
                     {"sun_variation", &cn.sun_variation},
                     {"sun_elevation_deg", &cn.sun_elevation_deg},
                     {"rgb_noise", &cn.rgb_noise}});
    }
    const YAML::Node terrain = sim["terrain"];
    if (r.expect_map(terrain, "sim.terrain")) {
      auto& te = cfg.twin.terrain;
      r.read_fields(terrain, "sim.terrain",
                    {{"bump_amplitude_m", &te.bump_amplitude_m},
                     {"bump_wavelength_m", &te.bump_wavelength_m},
                     {"resolution_m", &te.resolution_m},
                     {"margin_m", &te.margin_m}});
    }
    const YAML::Node body = sim["body"];
    if (r.expect_map(body, "sim.body")) {
      r.read_fields(body, "sim.body",
                    {{"length_m", &cfg.twin.body_length_m},
                     {"width_m", &cfg.twin.body_width_m},
                     {"track_length_m", &cfg.twin.track_length_m}});
    }
    const YAML::Node slip = sim["slip"];
    if (r.expect_map(slip, "sim.slip")) {
      auto& sl = cfg.twin.slip;
      r.read_fields(slip, "sim.slip",
                    {{"icr_factor", &sl.icr_factor},
                     {"longitudinal_slip", &sl.longitudinal_slip},
                     {"slip_noise", &sl.slip_noise},
                     {"lateral_gain", &sl.lateral_gain},
                     {"turn_slip_per_rps", &sl.turn_slip_per_rps}});
    }
    const YAML::Node imu = sim["imu"];
    if (r.expect_map(imu, "sim.imu")) {
      auto& im = cfg.twin.imu;
      r.read_fields(imu, "sim.imu",
                    {{"rate_hz", &im.rate_hz},
                     {"gyro_bias_dps", &im.gyro_bias_dps},
                     {"gyro_noise_dps", &im.gyro_noise_dps},
                     {"gyro_bias_walk_dps", &im.gyro_bias_walk_dps},
                     {"gyro_scale_sigma", &im.gyro_scale_sigma},
                     {"accel_noise_g", &im.accel_noise_g},
                     {"accel_bias_g", &im.accel_bias_g},
                     {"accel_bias_walk_g", &im.accel_bias_walk_g},
                     {"accel_scale_sigma", &im.accel_scale_sigma},
                     {"vibration_g_per_mps", &im.vibration_g_per_mps},
                     {"vibration_dps_per_mps", &im.vibration_dps_per_mps},
                     {"track_pitch_m", &im.track_pitch_m},
                     {"ahrs_kp", &im.ahrs_kp},
                     {"ahrs_ki", &im.ahrs_ki}});
    }
    const YAML::Node gnss = sim["gnss"];
    if (r.expect_map(gnss, "sim.gnss")) {
      const std::string gp = "sim.gnss";
      auto& g = cfg.twin.gnss;
      r.read_fields(gnss, gp,
                    {{"rate_hz", &g.rate_hz},
                     {"horizontal_sigma_m", &g.horizontal_sigma_m},
                     {"vertical_sigma_m", &g.vertical_sigma_m},
                     {"relative_sigma_m", &g.relative_sigma_m},
                     {"float_sigma_m", &g.float_sigma_m},
                     {"float_tau_s", &g.float_tau_s},
                     {"multipath_sigma_m", &g.multipath_sigma_m},
                     {"multipath_tau_s", &g.multipath_tau_s},
                     {"multipath_length_m", &g.multipath_length_m},
                     {"atmosphere_sigma_m", &g.atmosphere_sigma_m},
                     {"atmosphere_tau_s", &g.atmosphere_tau_s},
                     {"velocity_sigma_mps", &g.velocity_sigma_mps},
                     {"latency_s", &g.latency_s},
                     {"latency_jitter_s", &g.latency_jitter_s},
                     {"float_spells_per_h", &g.float_spells_per_h},
                     {"float_spell_mean_s", &g.float_spell_mean_s},
                     {"outages_per_h", &g.outages_per_h},
                     {"outage_mean_s", &g.outage_mean_s},
                     {"reconvergence_s", &g.reconvergence_s},
                     {"wrong_fixes_per_h", &g.wrong_fixes_per_h},
                     {"wrong_fix_offset_m", &g.wrong_fix_offset_m},
                     {"wrong_fix_mean_s", &g.wrong_fix_mean_s}},
                    {"outages_s", "float_windows_s"});
      auto windows = [&](const char* key, std::vector<std::pair<double, double>>& out) {
        const YAML::Node w = child(gnss, key);
        if (!w.IsDefined()) return;
        if (!is_sequence(w)) return r.add(gp + "." + key, "expected a list of [start_s, end_s]", w);
        out.clear();
        for (std::size_t i = 0; i < w.size(); ++i) {
          std::vector<double> ab;
          if (read_vec(r, w[i], gp + "." + key + "[" + std::to_string(i) + "]", 2, ab)) {
            if (!(ab[1] > ab[0]))
              r.add(gp + "." + key + "[" + std::to_string(i) + "]", "end must be after start",
                    w[i]);
            out.emplace_back(ab[0], ab[1]);
          }
        }
      };
      windows("outages_s", g.outages);
      windows("float_windows_s", g.float_windows);
    }
    auto& t = cfg.twin;
    r.get(sim, "enabled", sp, cfg.simulate);
    r.get(sim, "seed", sp, t.seed);
    r.get(sim, "physics_rate_hz", sp, t.physics_rate_hz);
    r.get(sim, "motor_time_constant_s", sp, t.motor_time_constant_s);
    r.get(sim, "encoder_rate_hz", sp, t.encoder_rate_hz);
    r.get(sim, "encoder_counts_per_rev", sp, t.encoder_counts_per_rev);
    r.get(sim, "encoder_rpm_noise", sp, t.encoder_rpm_noise);
    r.get(sim, "drive_watchdog_s", sp, t.drive_watchdog_s);
    r.get(sim, "seat_leak_probability", sp, t.seat_leak_probability);
    r.get(sim, "ring_survey_sigma_m", sp, t.ring_survey_sigma_m);
    r.get(sim, "motor_load_droop", sp, t.motor_load_droop);
    r.get(sim, "motor_grade_droop", sp, t.motor_grade_droop);
    const YAML::Node b = sim["battery"];
    std::vector<std::string> battery_errors;
    if (r.expect_map(b, "sim.battery")) {
      const std::string bp = "sim.battery";
      r.expect_keys(b, bp,
                    {"capacity_ah", "full_v", "empty_v", "internal_ohm", "idle_current_a",
                     "drive_current_a_per_mps", "initial_state_of_charge"});
      r.get(b, "capacity_ah", bp, t.battery_capacity_ah);
      r.get(b, "full_v", bp, t.battery_full_v);
      r.get(b, "empty_v", bp, t.battery_empty_v);
      r.get(b, "internal_ohm", bp, t.battery_internal_ohm);
      r.get(b, "idle_current_a", bp, t.idle_current_a);
      r.get(b, "drive_current_a_per_mps", bp, t.drive_current_a_per_mps);
      r.get(b, "initial_state_of_charge", bp, t.initial_state_of_charge);
    }
    // Some TwinParams fields are named apart from their YAML keys (battery_*,
    // body_*, camera_noise); map each message's leading field or section back.
    std::vector<std::string> sim_errors;
    for (auto e : t.validate()) {
      static const std::pair<const char*, const char*> kYamlKeys[] = {
          {"battery_capacity_ah", "battery.capacity_ah"},
          {"battery_full_v", "battery.full_v"},
          {"battery_empty_v", "battery.empty_v"},
          {"battery_internal_ohm", "battery.internal_ohm"},
          {"idle_current_a", "battery.idle_current_a"},
          {"drive_current_a_per_mps", "battery.drive_current_a_per_mps"},
          {"initial_state_of_charge", "battery.initial_state_of_charge"},
          {"body_length_m", "body.length_m"},
          {"body_width_m", "body.width_m"},
          {"track_length_m", "body.track_length_m"},
          {"camera_noise", "camera"}};
      for (const auto& [field, key] : kYamlKeys) {
        const std::string f(field);
        if (e.rfind(f + ":", 0) == 0 || e.rfind(f + ".", 0) == 0) {
          e.replace(0, f.size(), key);
          break;
        }
      }
      sim_errors.push_back(e);
    }
    r.add_validation(sim, sp, sim_errors);
  }
  // The twin is built to the calibration (its antennas and cameras where the
  // frames put them); sim.calibration then draws how far the true robot is off.
  cfg.twin.gnss.p_base_main = cfg.robot.localization.position.p_base_gnss_main;
  cfg.twin.gnss.p_base_aux = cfg.robot.localization.position.p_base_gnss_aux;
  for (const auto& c : cfg.robot.cameras) {
    for (const auto& f : cfg.robot.frames) {
      if (f.parent == "base_link" && f.child == c.frame_id && c.intrinsics.validate().empty())
        cfg.twin.cameras.push_back({c.name, c.frame_id, c.intrinsics, f.T_parent_child});
    }
  }
  return cfg;
}

}  // namespace we::config
