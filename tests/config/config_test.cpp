#include <gtest/gtest.h>

#include <algorithm>

#include "robot/config/robot_config.hpp"
#include "server/app_config.hpp"
#include "tests/test_paths.hpp"

namespace we {
namespace {

using config::ConfigError;

bool has_error(const ConfigError& e, const std::string& needle) {
  return std::any_of(e.errors().begin(), e.errors().end(),
                     [&](const std::string& s) { return s.find(needle) != std::string::npos; });
}

std::string site_yaml() {
  return "name: t\n"
         "datum: {lat_deg: 56.0, lon_deg: 10.0, alt_m: 0}\n"
         "rings:\n  - {name: A, x_m: 1, y_m: 2}\n";
}

TEST(AppConfig, TheShippedConfigLoads) {
  const auto cfg = server::load_app_config(test::source_dir() / "config" / "wetexplorer.yaml");
  EXPECT_DOUBLE_EQ(cfg.robot.robot.kinematics.gear_ratio, 30.0);
  EXPECT_EQ(cfg.server.port, 8080);
  EXPECT_EQ(cfg.robot.robot.frames.size(), 6u);
  EXPECT_TRUE(std::filesystem::exists(cfg.robot.site_file));
  const auto site = config::load_site_file(cfg.robot.site_file);
  EXPECT_EQ(site.rings.size(), 6u);
  EXPECT_GE(site.no_go_zones.size(), 3u);
  EXPECT_EQ(site.time_zone, "Europe/Copenhagen");
  EXPECT_DOUBLE_EQ(cfg.scheduler.tick_s, 1.0);
}

TEST(AppConfig, OverridesApplyInOrderAndAreTyped) {
  const auto cfg =
      server::load_app_config(test::source_dir() / "config" / "wetexplorer.yaml",
                              {"server.port=9001", "robot.loop.executor.sim_speed=12.5",
                               "robot.loop.executor.mode=lockstep", "server.port=9002"});
  EXPECT_EQ(cfg.server.port, 9002);
  EXPECT_DOUBLE_EQ(cfg.robot.robot.executor.speed_factor, 12.5);
  EXPECT_EQ(cfg.robot.robot.executor.mode, time::ExecutorMode::kLockstep);
}

TEST(AppConfig, AMinimalFileTakesEveryDefault) {
  test::TempDir dir;
  dir.write("site.yaml", site_yaml());
  const auto f = dir.write(
      "c.yaml", "site_file: site.yaml\nrobot: {kinematics: {gear_ratio: 30}}\nsim: {seed: 4}\n");
  const auto cfg = server::load_app_config(f);
  EXPECT_EQ(cfg.robot.twin.seed, 4u);
  EXPECT_DOUBLE_EQ(cfg.robot.robot.rates.control_hz, 30.0);
  EXPECT_DOUBLE_EQ(cfg.robot.twin.gnss.rate_hz, 5.0);
  EXPECT_EQ(cfg.server.port, 8080);
}

TEST(AppConfig, BrokenYamlNamesFileAndLine) {
  test::TempDir dir;
  const auto f =
      dir.write("bad.yaml", "site_file: x.yaml\nrobot:\n  kinematics: [1, 2\n  other: 3\n");
  try {
    server::load_app_config(f);
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.yaml"), std::string::npos) << e.what();
    EXPECT_TRUE(has_error(e, "line ")) << e.what();
  }
}

TEST(AppConfig, EveryOutOfRangeValueIsReportedWithPathAndValue) {
  test::TempDir dir;
  dir.write("site.yaml", site_yaml());
  const auto f = dir.write("c.yaml",
                           "site_file: site.yaml\n"
                           "robot:\n"
                           "  kinematics: {track_separation_m: -0.5, gear_ratio: 0}\n"
                           "  loop: {rates_hz: {control: 5000}, executor: {mode: fast}}\n"
                           "  demo: {cruise_speed_mps: abc}\n"
                           "  teleop: {timeout_s: 0, max_speed_mps: 0.5}\n"
                           "server: {port: 70000, address: not-an-ip}\n"
                           "database: {batch_max: 0}\n"
                           "scheduler: {tick_s: 0}\n"
                           "sim: {battery: {empty_v: 30}}\n"
                           "typo_section: 1\n");
  try {
    server::load_app_config(f);
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    const std::string all = e.what();
    EXPECT_TRUE(has_error(e, "robot.kinematics.track_separation_m")) << all;
    EXPECT_TRUE(has_error(e, "-0.5")) << all;
    EXPECT_TRUE(has_error(e, "robot.kinematics.gear_ratio")) << all;
    EXPECT_TRUE(has_error(
        e, "robot.loop.rates_hz.control: must be within (0, 1000] Hz (got 5000) [line 4]"))
        << all;
    EXPECT_TRUE(has_error(e, "robot.teleop.timeout_s: must be a positive number (got 0) [line 6]"))
        << all;
    EXPECT_FALSE(has_error(e, "robot.teleop.max_speed_mps")) << all;
    EXPECT_TRUE(has_error(e, "robot.loop.executor.mode")) << all;
    EXPECT_TRUE(has_error(e, "robot.demo.cruise_speed_mps: expected a number (got 'abc')")) << all;
    EXPECT_TRUE(has_error(e, "server.port")) << all;
    EXPECT_TRUE(has_error(e, "70000")) << all;
    EXPECT_TRUE(has_error(e, "server.address")) << all;
    EXPECT_TRUE(has_error(e, "database.batch_max")) << all;
    EXPECT_TRUE(has_error(e, "scheduler.tick_s")) << all;
    EXPECT_TRUE(has_error(e, "sim.battery.empty_v")) << all;
    EXPECT_TRUE(has_error(e, "typo_section: unknown key")) << all;
    EXPECT_EQ(e.errors().size(), 12u) << all;
    // The offending line is given where the field is in the file.
    EXPECT_TRUE(has_error(
        e, "robot.kinematics.track_separation_m: must be a positive number (got -0.5) [line 3]"))
        << all;
  }
}

TEST(AppConfig, ThePerceptionSectionIsReadAndChecked) {
  const auto cfg = server::load_app_config(
      test::source_dir() / "config" / "wetexplorer.yaml",
      {"robot.perception.method=icp", "robot.perception.model.path=models/ring-seg.onnx"});
  const auto& p = cfg.robot.robot.perception;
  EXPECT_TRUE(p.enabled);
  EXPECT_EQ(p.camera, "target");
  EXPECT_EQ(p.method, perception::RegistrationMethod::kIcp);
  // A relative model path is the config folder's.
  EXPECT_EQ(
      p.pose.model.model_path,
      (test::source_dir() / "config" / "models" / "ring-seg.onnx").lexically_normal().string());
  try {
    server::load_app_config(test::source_dir() / "config" / "wetexplorer.yaml",
                            {"robot.perception.method=predator", "robot.perception.rate_hz=0",
                             "robot.perception.detector.max_saturation=2"});
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    const std::string all = e.what();
    EXPECT_TRUE(
        has_error(e, "robot.perception.method: must be icp, global or global_icp (got 'predator')"))
        << all;
    EXPECT_TRUE(has_error(e, "rate_hz")) << all;
    EXPECT_TRUE(has_error(e, "detector.max_saturation")) << all;
  }
}

TEST(AppConfig, TheExponentialReadingIsChosenByName) {
  const auto shipped = test::source_dir() / "config" / "wetexplorer.yaml";
  EXPECT_EQ(server::load_app_config(shipped).robot.robot.sampling.flux.hm_method,
            gas::HmMethod::kGoflux);
  EXPECT_EQ(server::load_app_config(shipped, {"sampling.hm_method=licor"})
                .robot.robot.sampling.flux.hm_method,
            gas::HmMethod::kLicor);
  try {
    server::load_app_config(shipped, {"sampling.hm_method=hutchinson"});
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_TRUE(has_error(e, "sampling.hm_method: must be goflux or licor (got 'hutchinson')"))
        << e.what();
  }
}

TEST(AppConfig, MalformedOverridesAreRejected) {
  const auto f = test::source_dir() / "config" / "wetexplorer.yaml";
  EXPECT_THROW(server::load_app_config(f, {"no-equals-sign"}), ConfigError);
  EXPECT_THROW(server::load_app_config(f, {"server..port=1"}), ConfigError);
  EXPECT_THROW(server::load_app_config(f, {"server.port.deeper=1"}), ConfigError);
  EXPECT_THROW(server::load_app_config(f, {"server.port=[1, 2"}), ConfigError);
  EXPECT_THROW(server::load_app_config(f, {"server.port=abc"}), ConfigError);
}

TEST(SiteFile, RingsMayBeGivenInWgs84) {
  const auto s =
      config::read_site(YAML::Load("name: t\n"
                                   "datum: {lat_deg: 56.0, lon_deg: 10.0, alt_m: 0}\n"
                                   "rings:\n  - {name: A, lat_deg: 56.0001, lon_deg: 10.0}\n"),
                        "inline");
  ASSERT_EQ(s.rings.size(), 1u);
  EXPECT_NEAR(s.rings[0].p_map.y(), 11.134, 0.005);  // 1e-4 deg of latitude at 56 N
  EXPECT_NEAR(s.rings[0].p_map.x(), 0.0, 1e-6);
}

TEST(SiteFile, ProblemsAreAllReported) {
  try {
    config::read_site(YAML::Load("name: t\n"
                                 "datum: {lat_deg: 56.0, lon_deg: 10.0}\n"
                                 "time_zone: Europe/Silkeborg\n"
                                 "rings:\n"
                                 "  - {name: A, x_m: 1, y_m: 2}\n"
                                 "  - {name: A, x_m: 1, y_m: 2, lat_deg: 3}\n"
                                 "  - {name: B, x_m: 1, y_m: 2, inner_diameter_m: 3}\n"
                                 "no_go_zones:\n"
                                 "  - {name: z, kind: lava, polygon_m: [[0, 0], [1, 0]]}\n"
                                 "  - {name: y, kind: pond, polygon_m: [[0, 0], [1, x]]}\n"),
                      "inline");
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    const std::string all = e.what();
    EXPECT_TRUE(has_error(e, "rings[1]: give the position either as x_m/y_m or as lat_deg/lon_deg"))
        << all;
    EXPECT_TRUE(has_error(
        e,
        "no_go_zones[0].kind: expected vegetation, pond, collar, boundary or other (got 'lava')"))
        << all;
    EXPECT_TRUE(has_error(e, "no_go_zones[1].polygon_m[1][1]: expected a number (got 'x')")) << all;
    EXPECT_TRUE(has_error(e, "time_zone: must be an IANA time zone")) << all;
    EXPECT_TRUE(has_error(e, "Europe/Silkeborg")) << all;
  }
  // Validation errors (after parsing succeeded) are reported too.
  try {
    config::read_site(
        YAML::Load(
            "name: t\n"
            "datum: {lat_deg: 56.0, lon_deg: 10.0}\n"
            "rings: [{name: A, x_m: 1, y_m: 2}, {name: A, x_m: 2, y_m: 2, inner_diameter_m: 3}]\n"
            "no_go_zones: [{name: z, kind: pond, polygon_m: [[0, 0], [1, 0]]}]\n"),
        "inline");
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_TRUE(has_error(e, "rings[1].name: duplicate ring name 'A'")) << e.what();
    EXPECT_TRUE(has_error(e, "rings[1].inner_diameter_m")) << e.what();
    EXPECT_TRUE(has_error(e, "no_go_zones[0].polygon: needs at least 3 vertices (got 2)"))
        << e.what();
  }
}

// The hardening issue's bad sites: a zone that crosses itself (not only a
// symmetric bow-tie, whose area is zero), a repeated vertex, a ring in a
// pond or outside the boundary, a start in a zone, a non-finite point.
TEST(SiteFile, CrossedZonesAndRingsOrAStartWhereTheRobotCannotBeAreRefused) {
  const std::string head =
      "name: t\n"
      "datum: {lat_deg: 56.0, lon_deg: 10.0}\n"
      "start_pose: {x_m: 1, y_m: 1, yaw_rad: 0}\n";
  try {
    config::read_site(
        YAML::Load(head +
                   "rings: [{name: A, x_m: 5, y_m: 5}, {name: B, x_m: 30, y_m: 5},"
                   " {name: C, x_m: 8, y_m: 8}]\n"
                   "no_go_zones:\n"
                   "  - {name: fence, kind: boundary, polygon_m: [[0, 0], [20, 0], [20, 20], "
                   "[0, 20]]}\n"
                   "  - {name: pond, kind: pond, polygon_m: [[4, 4], [6, 4], [6, 6], [4, 6]]}\n"
                   "  - {name: kink, kind: vegetation, polygon_m: [[10, 10], [14, 10], [10, 14], "
                   "[15, 12]]}\n"
                   "  - {name: twice, kind: other, polygon_m: [[15, 1], [16, 1], [16, 1], [16, "
                   "2]]}\n"
                   "  - {name: collar C, kind: collar, polygon_m: [[7.8, 7.8], [8.2, 7.8], [8.2, "
                   "8.2], [7.8, 8.2]]}\n"),
        "inline");
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    const std::string all = e.what();
    EXPECT_TRUE(has_error(e, "rings[0]: ring 'A' lies inside no_go_zones[1] ('pond', pond)"))
        << all;
    EXPECT_TRUE(has_error(e, "rings[1]: ring 'B' lies outside the site's boundary")) << all;
    EXPECT_TRUE(has_error(e, "no_go_zones[2].polygon: crosses itself")) << all;
    EXPECT_TRUE(has_error(e, "no_go_zones[3].polygon[1]: repeats the next vertex")) << all;
    EXPECT_EQ(all.find("rings[2]"), std::string::npos)
        << "a ring in its own collar disc is fine: " << all;
  }
  try {
    config::read_site(
        YAML::Load("name: t\n"
                   "datum: {lat_deg: 56.0, lon_deg: 10.0}\n"
                   "start_pose: {x_m: 5, y_m: 5, yaw_rad: 0}\n"
                   "rings: [{name: A, x_m: 1, y_m: 1}]\n"
                   "no_go_zones: [{name: reeds, kind: vegetation, polygon_m: [[4, 4], [6, 4], "
                   "[6, 6], [4, 6]]}]\n"
                   "demo_route_m: [[0, 0], [.inf, 1]]\n"),
        "inline");
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_TRUE(
        has_error(e, "start_pose: the start lies inside no_go_zones[0] ('reeds', vegetation)"))
        << e.what();
    EXPECT_TRUE(has_error(e, "demo_route_m[1]") || has_error(e, "demo_route[1]")) << e.what();
  }
}

// Found by site_file_fuzz: a validation error about a key the file does not
// have (no name:, no start_pose:) threw yaml-cpp's InvalidNode out of the
// reader instead of a ConfigError.
TEST(SiteFile, AProblemWithAKeyTheFileLacksIsAConfigError) {
  try {
    config::read_site(YAML::Load("datum: {lat_deg: 56, lon_deg: 10}\n"
                                 "no_go_zones: [{name: z, kind: pond, polygon_m: [[-1, -1], "
                                 "[1, -1], [1, 1], [-1, 1]]}]\n"),
                      "inline");
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_TRUE(has_error(e, "name: must not be empty")) << e.what();
    EXPECT_TRUE(has_error(e, "start_pose: the start lies inside no_go_zones[0]")) << e.what();
  }
}

// Found by fault_file_fuzz and site_file_fuzz: a flow map used as a key
// (`{kind: x}: 1` is valid YAML) threw yaml-cpp's BadConversion out of the
// unknown-key check.
TEST(SiteFile, AKeyThatIsAMapOrAListIsNamedNotThrown) {
  try {
    config::read_site(YAML::Load("name: t\ndatum: {lat_deg: 56, lon_deg: 10}\n{a: 1}: 2\n"),
                      "inline");
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_TRUE(has_error(e, "(root): a key must be a plain name (got '{a: 1}')")) << e.what();
  }
  try {
    config::read_faults(YAML::Load("faults:\n  - {kind: lift_stall, [1, 2]: 3}\n"), "inline");
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_TRUE(has_error(e, "faults[0]: a key must be a plain name")) << e.what();
  }
}

TEST(SiteFile, MissingFileIsAClearError) {
  try {
    config::load_site_file("/nonexistent/site.yaml");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/site.yaml"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("cannot open"), std::string::npos);
  }
}

TEST(SimProfile, OutdoorAndIndoorSetTheSceneAndTheConfigTunesIt) {
  const auto file = test::source_dir() / "config" / "wetexplorer.yaml";
  const auto outdoor = server::load_app_config(file, {"sim.profile=outdoor"});
  EXPECT_DOUBLE_EQ(outdoor.robot.twin.terrain.bump_amplitude_m, 0.10);
  EXPECT_DOUBLE_EQ(outdoor.robot.twin.slip.icr_factor, 1.25);
  EXPECT_TRUE(outdoor.robot.twin.gnss.outages.empty());
  EXPECT_DOUBLE_EQ(outdoor.robot.twin.camera_noise.depth_noise_per_m2, 0.006);
  const auto indoor = server::load_app_config(file, {"sim.profile=indoor"});
  EXPECT_DOUBLE_EQ(indoor.robot.twin.terrain.bump_amplitude_m, 0.0);
  ASSERT_EQ(indoor.robot.twin.gnss.outages.size(), 1u);  // no sky indoors
  EXPECT_LT(indoor.robot.twin.slip.icr_factor, outdoor.robot.twin.slip.icr_factor);
  // A key in the config wins over the profile's.
  const auto tuned =
      server::load_app_config(file, {"sim.profile=outdoor", "sim.slip.icr_factor=1.4"});
  EXPECT_DOUBLE_EQ(tuned.robot.twin.slip.icr_factor, 1.4);
  EXPECT_DOUBLE_EQ(tuned.robot.twin.slip.longitudinal_slip, 0.03);
  // The twin's cameras are the configured ones, mounted where the frames say.
  ASSERT_EQ(outdoor.robot.twin.cameras.size(), 2u);
  EXPECT_EQ(outdoor.robot.twin.cameras[0].frame_id, "camera_target");
  EXPECT_NEAR(outdoor.robot.twin.cameras[0].T_base_camera.translation().x(), 0.45, 1e-12);
}

TEST(SimProfile, AnUnknownProfileOrBadNoiseIsReported) {
  const auto file = test::source_dir() / "config" / "wetexplorer.yaml";
  try {
    server::load_app_config(file, {"sim.profile=lunar"});
    FAIL() << "expected ConfigError";
  } catch (const config::ConfigError& e) {
    EXPECT_TRUE(has_error(e, "sim.profile: no profile file")) << e.what();
  }
  try {
    server::load_app_config(file, {"sim.camera.hole_fraction=1.5",
                                   "sim.terrain.bump_amplitude_m=-1", "robot.cameras[0]=5"});
    FAIL() << "expected ConfigError";
  } catch (const config::ConfigError& e) {
    EXPECT_TRUE(has_error(e, "sim.camera.hole_fraction")) << e.what();
    EXPECT_TRUE(has_error(e, "sim.terrain.bump_amplitude_m")) << e.what();
  }
}

// The wetland edge builds on the outdoor profile: the fen's terrain and
// slip, its own receiver spells; every new twin section reaches the params.
TEST(SimProfile, AProfileExtendsAnotherAndTheTwinsErrorSourcesAreRead) {
  const auto file = test::source_dir() / "config" / "wetexplorer.yaml";
  const auto outdoor = server::load_app_config(file, {"sim.profile=outdoor"}).robot.twin;
  const auto edge = server::load_app_config(file, {"sim.profile=wetland_edge"}).robot.twin;
  EXPECT_DOUBLE_EQ(edge.terrain.bump_amplitude_m, outdoor.terrain.bump_amplitude_m);
  EXPECT_DOUBLE_EQ(edge.slip.icr_factor, outdoor.slip.icr_factor);
  EXPECT_DOUBLE_EQ(edge.gnss.latency_s, outdoor.gnss.latency_s);
  EXPECT_GT(edge.gnss.outages_per_h, 4.0 * outdoor.gnss.outages_per_h);
  EXPECT_GT(edge.gnss.multipath_sigma_m, outdoor.gnss.multipath_sigma_m);
  EXPECT_GT(outdoor.gnss.float_spells_per_h, 0.0);
  EXPECT_GT(outdoor.gnss.atmosphere_sigma_m, 0.0);
  EXPECT_GT(outdoor.imu.gyro_bias_walk_dps, 0.0);
  EXPECT_GT(outdoor.imu.vibration_g_per_mps, 0.0);
  EXPECT_GT(outdoor.calibration.antenna_sigma_m, 0.0);
  EXPECT_GT(outdoor.calibration.tcp_offset_sigma_m, 0.0);
  // The twin's antennas are where the frames say; the draw moves them.
  const auto cfg = server::load_app_config(file);
  EXPECT_EQ(cfg.robot.twin.gnss.p_base_main,
            cfg.robot.robot.localization.position.p_base_gnss_main);
  const auto tuned = server::load_app_config(
      file, {"sim.profile=wetland_edge", "sim.gnss.outages_per_h=0",
             "sim.calibration.antenna_sigma_m=0.01", "robot.localization.attitude.source=device"});
  EXPECT_DOUBLE_EQ(tuned.robot.twin.gnss.outages_per_h, 0.0);
  EXPECT_DOUBLE_EQ(tuned.robot.twin.calibration.antenna_sigma_m, 0.01);
  EXPECT_TRUE(tuned.robot.robot.localization.device_attitude);
}

TEST(SimProfile, ACycleOfProfilesOrBadErrorSourcesAreReported) {
  test::TempDir dir;
  dir.write("sim/a.yaml", "extends: b\n");
  dir.write("sim/b.yaml", "extends: a\n");
  const auto cfg = dir.write("c.yaml", "sim:\n  profile: a\n");
  try {
    server::load_app_config(cfg);
    FAIL() << "expected ConfigError";
  } catch (const config::ConfigError& e) {
    EXPECT_TRUE(has_error(e, "more than 4 deep (a cycle?)")) << e.what();
  }
  const auto file = test::source_dir() / "config" / "wetexplorer.yaml";
  try {
    server::load_app_config(
        file,
        {"sim.gnss.multipath_tau_s=0", "sim.gnss.latency_s=2", "sim.imu.gyro_scale_sigma=0.5",
         "sim.calibration.imu_mount_sigma_deg=-1", "robot.localization.attitude.source=magic"});
    FAIL() << "expected ConfigError";
  } catch (const config::ConfigError& e) {
    EXPECT_TRUE(has_error(e, "sim.gnss.multipath_tau_s")) << e.what();
    EXPECT_TRUE(has_error(e, "sim.gnss.latency_s")) << e.what();
    EXPECT_TRUE(has_error(e, "sim.imu.gyro_scale_sigma")) << e.what();
    EXPECT_TRUE(has_error(e, "sim.calibration.imu_mount_sigma_deg")) << e.what();
    EXPECT_TRUE(has_error(e, "robot.localization.attitude.source: must be own or device"))
        << e.what();
  }
}

TEST(SiteFile, TheTwinOnlySimSectionIsReadAndChecked) {
  test::TempDir dir;
  const auto good = dir.write("good.yaml", site_yaml() +
                                               "sim:\n"
                                               "  slope: {north_m_per_m: 0.02}\n"
                                               "  obstacles:\n"
                                               "    - {name: p, kind: post, x_m: 1, y_m: 1, "
                                               "radius_m: 0.05, height_m: 1.2}\n"
                                               "  ground:\n"
                                               "    - {name: bog, kind: water, polygon_m: [[0, 0], "
                                               "[1, 0], [1, 1]], slip_factor: 3}\n");
  const auto s = config::load_site_file(good);
  ASSERT_EQ(s.sim.obstacles.size(), 1u);
  EXPECT_EQ(s.sim.obstacles[0].kind, site::ObstacleKind::kPost);
  ASSERT_EQ(s.sim.ground.size(), 1u);
  EXPECT_EQ(s.sim.ground[0].kind, site::GroundKind::kWater);
  EXPECT_DOUBLE_EQ(s.sim.ground[0].slip_factor, 3.0);
  EXPECT_DOUBLE_EQ(s.sim.slope_north, 0.02);

  const auto bad = dir.write("bad.yaml", site_yaml() +
                                             "sim:\n"
                                             "  obstacles:\n"
                                             "    - {name: p, kind: tree, x_m: 1, radius_m: -1}\n"
                                             "  ground:\n"
                                             "    - {name: g, kind: soft, polygon_m: [[0, 0]], "
                                             "slip_factor: 0.5}\n"
                                             "  wind: 3\n");
  try {
    config::load_site_file(bad);
    FAIL() << "expected ConfigError";
  } catch (const config::ConfigError& e) {
    EXPECT_TRUE(has_error(e, "sim.obstacles[0].kind: expected vegetation or post (got 'tree')"))
        << e.what();
    EXPECT_TRUE(has_error(e, "sim.obstacles[0]: needs x_m and y_m")) << e.what();
    EXPECT_TRUE(has_error(e, "sim.wind: unknown key")) << e.what();
  }
}

}  // namespace
}  // namespace we
