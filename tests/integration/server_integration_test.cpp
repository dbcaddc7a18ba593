// The server on an ephemeral loopback port with a temporary database, talked
// to over real HTTP and WebSocket (Beast's synchronous client).
#include <gtest/gtest.h>
#include <png.h>
#include <sqlite3.h>
#include <yaml-cpp/yaml.h>

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <sstream>
#include <thread>

#include "db/record_writer.hpp"
#include "robot/mapping/costmap.hpp"
#include "robot/mission/schedule.hpp"
#include "robot/sim/site_generator.hpp"
#include "server/app.hpp"
#include "server/app_config.hpp"
#include "tests/integration/http_client.hpp"
#include "tests/integration/wetland_site.hpp"
#include "tests/test_paths.hpp"

namespace we::server {
namespace {

using namespace we::test::http_client;
using nlohmann::json;

std::int64_t sql_count(const std::filesystem::path& db, const std::string& sql) {
  sqlite3* h = nullptr;
  sqlite3_open_v2(db.c_str(), &h, SQLITE_OPEN_READONLY, nullptr);
  sqlite3_stmt* st = nullptr;
  sqlite3_prepare_v2(h, sql.c_str(), -1, &st, nullptr);
  std::int64_t n = -1;
  if (st && sqlite3_step(st) == SQLITE_ROW) n = sqlite3_column_int64(st, 0);
  sqlite3_finalize(st);
  sqlite3_close(h);
  return n;
}

class ServerIntegration : public ::testing::Test {
 protected:
  void SetUp() override {
    db_path_ = dir_.path() / "it.db";
    auto cfg = load_app_config(
        test::source_dir() / "config" / "wetexplorer.yaml",
        {"server.address=127.0.0.1", "server.port=0", "database.path=" + db_path_.string(),
         "robot.loop.executor.sim_speed=4", "logging.level=warn",
         std::string("server.web_root=") + WE_BUILD_DIR + "/web"});
    default_token() = grant(db_path_, "olga", db::Role::kOperator);
    app_config_ = cfg;
    app_ = std::make_unique<App>(cfg, WE_BUILD_DIR);
    port_ = app_->start();
  }
  void TearDown() override { app_.reset(); }

  test::TempDir dir_;
  std::filesystem::path db_path_;
  AppConfig app_config_;
  std::unique_ptr<App> app_;
  std::uint16_t port_ = 0;
};

TEST_F(ServerIntegration, TheConfigInEffectIsJsonWithItsOverridesAndTypes) {
  const auto r = request(port_, http::verb::get, "/api/v1/config");
  ASSERT_EQ(r.status, 200u) << r.body;
  const auto c = json::parse(r.body);
  EXPECT_NE(c["file"].get<std::string>().find("wetexplorer.yaml"), std::string::npos);
  const auto& server = c["config"]["server"];
  EXPECT_EQ(server["port"], 0);  // the override, as a number
  EXPECT_EQ(server["address"], "127.0.0.1");
  EXPECT_TRUE(server["io_threads"].is_number_integer()) << server.dump();
  EXPECT_TRUE(server["telemetry_max_rate_hz"].is_number()) << server.dump();
  EXPECT_TRUE(server["host_names"].is_array()) << server.dump();
  EXPECT_EQ(c["config"]["database"]["path"], db_path_.string());
  EXPECT_EQ(request(port_, http::verb::post, "/api/v1/config", "{}").status, 405u);
}

// The zones as GeoJSON: [lon, lat], closed, counterclockwise, each vertex
// where the site's map metres put it (checked against an equirectangular
// approximation, good to millimetres this close to the datum).
TEST_F(ServerIntegration, TheZonesAreGeoJsonInWgs84ClosedAndCounterclockwise) {
  const auto r = request(port_, http::verb::get, "/api/v1/zones");
  ASSERT_EQ(r.status, 200u) << r.body;
  EXPECT_EQ(r.content_type, "application/geo+json");
  const auto fc = json::parse(r.body);
  const auto site = json::parse(request(port_, http::verb::get, "/api/v1/site").body);
  ASSERT_EQ(fc["type"], "FeatureCollection");
  ASSERT_EQ(fc["features"].size(), site["no_go_zones"].size());
  const double lat0 = site["datum"]["lat_deg"].get<double>();
  const double lon0 = site["datum"]["lon_deg"].get<double>();
  constexpr double kPi = 3.14159265358979323846;
  // Metres per degree on WGS84 at lat0 (the usual series to cos 5 phi).
  const double phi = lat0 * kPi / 180.0;
  const double m_per_deg_lat = 111132.954 - 559.822 * std::cos(2 * phi) + 1.175 * std::cos(4 * phi);
  const double m_per_deg_lon =
      111412.84 * std::cos(phi) - 93.5 * std::cos(3 * phi) + 0.118 * std::cos(5 * phi);
  for (std::size_t i = 0; i < fc["features"].size(); ++i) {
    const auto& f = fc["features"][i];
    const auto& zone = site["no_go_zones"][i];
    EXPECT_EQ(f["properties"]["name"], zone["name"]);
    const auto& ring = f["geometry"]["coordinates"][0];
    ASSERT_EQ(ring.size(), zone["polygon_m"].size() + 1) << zone["name"];
    EXPECT_EQ(ring.front(), ring.back()) << "not closed: " << zone["name"];
    double twice_area = 0.0;
    for (std::size_t k = 0; k + 1 < ring.size(); ++k)
      twice_area += ring[k][0].get<double>() * ring[k + 1][1].get<double>() -
                    ring[k + 1][0].get<double>() * ring[k][1].get<double>();
    EXPECT_GT(twice_area, 0.0) << "clockwise: " << zone["name"];
    // Every map vertex is one of the ring's.
    for (const auto& v : zone["polygon_m"]) {
      double best = 1e9;
      for (const auto& c : ring) {
        const double x = (c[0].get<double>() - lon0) * m_per_deg_lon;
        const double y = (c[1].get<double>() - lat0) * m_per_deg_lat;
        best = std::min(best, std::hypot(x - v[0].get<double>(), y - v[1].get<double>()));
      }
      EXPECT_LT(best, 0.005) << zone["name"] << " vertex " << v.dump();
    }
  }
}

TEST_F(ServerIntegration, TheCostmapIsAPngOfTheGridNorthUpPlacedByItsHeaders) {
  const auto r = request(port_, http::verb::get, "/api/v1/costmap.png");
  ASSERT_EQ(r.status, 200u) << r.body;
  EXPECT_EQ(r.content_type, "image/png");
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  ASSERT_TRUE(png_image_begin_read_from_memory(&image, r.body.data(), r.body.size()))
      << image.message;
  image.format = PNG_FORMAT_GRAY;
  std::vector<std::uint8_t> pixels(PNG_IMAGE_SIZE(image));
  ASSERT_TRUE(png_image_finish_read(&image, nullptr, pixels.data(), 0, nullptr)) << image.message;
  const double res = std::stod(r.headers.at("x-costmap-resolution-m"));
  const double ox = std::stod(r.headers.at("x-costmap-origin-x-m"));
  const double oy = std::stod(r.headers.at("x-costmap-origin-y-m"));
  ASSERT_GT(res, 0.0);
  const int w = static_cast<int>(image.width);
  const int h = static_cast<int>(image.height);
  // The pixel of a map point: column from x, row from the top (largest y).
  auto at = [&](double x, double y) {
    const int cx = static_cast<int>(std::floor((x - ox) / res));
    const int cy = static_cast<int>(std::floor((y - oy) / res));
    EXPECT_TRUE(cx >= 0 && cy >= 0 && cx < w && cy < h) << x << ", " << y;
    return pixels[static_cast<std::size_t>(h - 1 - cy) * static_cast<std::size_t>(w) +
                  static_cast<std::size_t>(cx)];
  };
  const auto site = json::parse(request(port_, http::verb::get, "/api/v1/site").body);
  // A no-go zone's centre is lethal; where the robot starts is free.
  bool zone = false;
  for (const auto& z : site["no_go_zones"]) {
    if (z["kind"] == "boundary") continue;  // the area to stay inside
    double cx = 0.0, cy = 0.0;
    for (const auto& v : z["polygon_m"]) {
      cx += v[0].get<double>();
      cy += v[1].get<double>();
    }
    cx /= static_cast<double>(z["polygon_m"].size());
    cy /= static_cast<double>(z["polygon_m"].size());
    EXPECT_EQ(at(cx, cy), 254) << z["name"];
    zone = true;
  }
  ASSERT_TRUE(zone) << "the demo site has no no-go zone to check";
  EXPECT_LT(at(site["start_pose"]["x_m"].get<double>(), site["start_pose"]["y_m"].get<double>()),
            253);
  // Every pixel is the robot's own grid's cell, the rows flipped (north up).
  const auto grid = app_->robot().costmap();
  ASSERT_EQ(grid->width(), w);
  ASSERT_EQ(grid->height(), h);
  EXPECT_DOUBLE_EQ(grid->origin_y(), oy);
  int mismatches = 0;
  for (int cy = 0; cy < h; ++cy)
    for (int cx = 0; cx < w; ++cx)
      mismatches += pixels[static_cast<std::size_t>(h - 1 - cy) * static_cast<std::size_t>(w) +
                           static_cast<std::size_t>(cx)] != grid->cost(cx, cy);
  EXPECT_EQ(mismatches, 0);
  // HEAD: the same headers, no body.
  EXPECT_EQ(request(port_, http::verb::head, "/api/v1/costmap.png").body, "");
}

TEST_F(ServerIntegration, StatusHealthAndSite) {
  ASSERT_NE(port_, 0);
  const auto health = request(port_, http::verb::get, "/healthz");
  EXPECT_EQ(health.status, 200u);
  EXPECT_EQ(json::parse(health.body)["status"], "ok");

  const auto status = request(port_, http::verb::get, "/api/v1/status");
  ASSERT_EQ(status.status, 200u);
  EXPECT_EQ(status.content_type, "application/json");
  const auto s = json::parse(status.body);
  EXPECT_EQ(s["mode"], "sim");
  EXPECT_EQ(s["site"], "demo");
  EXPECT_EQ(s["version"], "0.1.0");
  for (const char* key : {"x_m", "y_m", "z_m", "yaw_rad"})
    EXPECT_TRUE(s["pose"][key].is_number()) << key;
  EXPECT_NEAR(s["wgs84"]["lat_deg"].get<double>(), 56.2295, 0.001);
  EXPECT_NEAR(s["wgs84"]["lon_deg"].get<double>(), 9.5810, 0.001);
  EXPECT_TRUE(s["twist"]["vx_mps"].is_number());
  EXPECT_GT(s["battery"]["voltage_v"].get<double>(), 20.0);
  EXPECT_GE(s["uptime_s"].get<double>(), 0.0);
  EXPECT_GE(s["sim_time_s"].get<double>(), 0.0);

  const auto site = json::parse(request(port_, http::verb::get, "/api/v1/site").body);
  EXPECT_EQ(site["rings"].size(), 6u);
  EXPECT_EQ(site["name"], "demo");
}

// A closure written into the running server's file (by a second writer, as
// the robot's would) comes back through the history routes, page by page.
TEST_F(ServerIntegration, HistoryRoutesReadWhatWasStored) {
  {
    db::RecordWriter w(db_path_, {});
    w.offer(runtime::RunRecord{"it-run", "demo", "", "running", "", false});
    runtime::VisitRecord v;
    v.run_key = "it-run";
    v.visit_key = "it-run-R2";
    v.site = "demo";
    v.ring = "R2";
    v.status = "sampling";
    v.tcp_error_m = 0.003;
    w.offer(v);
    for (int i = 0; i < 30; ++i) {
      runtime::GasSampleRecord g;
      g.visit_key = "it-run-R2";
      g.analyzer = "LI-7810";
      g.t_s = i;
      g.co2_ppm = 420.0 + i;
      w.offer(g);
    }
    for (const char* gas : {"co2", "ch4", "n2o"})
      w.offer(runtime::FluxRecord{"it-run-R2", gas, "lm", 1.5, "umol m-2 s-1", 0.99, 0.1, 1e-6,
                                  0.01, 1.0, 0.002, 30, true, ""});
    v.status = "done";
    v.final = true;
    w.offer(v);
    w.offer(runtime::RunRecord{"it-run", "demo", "", "completed", "sampled R2", true});
    ASSERT_TRUE(w.flush());
  }
  auto get = [&](const std::string& target) {
    const auto r = request(port_, http::verb::get, target);
    return std::pair{r.status, json::parse(r.body)};
  };
  auto [st, runs] = get("/api/v1/runs?ring=R2");
  ASSERT_EQ(st, 200u) << runs.dump();
  ASSERT_EQ(runs["rows"].size(), 1u) << runs.dump();
  EXPECT_EQ(runs["rows"][0]["run_key"], "it-run");
  EXPECT_EQ(runs["rows"][0]["status"], "completed");
  EXPECT_TRUE(runs["next_after"].is_null());
  const auto id = runs["rows"][0]["id"].get<std::int64_t>();

  auto [st_run, run] = get("/api/v1/runs/" + std::to_string(id));
  ASSERT_EQ(st_run, 200u);
  ASSERT_EQ(run["visits"].size(), 1u);
  EXPECT_EQ(run["visits"][0]["ring"], "R2");
  EXPECT_EQ(run["visits"][0]["fluxes"].size(), 3u);

  auto [st_f, fluxes] = get("/api/v1/fluxes?ring=R2&limit=2");
  ASSERT_EQ(st_f, 200u);
  ASSERT_EQ(fluxes["rows"].size(), 2u);
  ASSERT_TRUE(fluxes["next_after"].is_number());
  auto [st_f2, rest] = get("/api/v1/fluxes?ring=R2&limit=2&after=" + fluxes["next_after"].dump());
  EXPECT_EQ(rest["rows"].size(), 1u);
  EXPECT_TRUE(rest["next_after"].is_null());

  // Percent-encoded times; every sample of the run.
  auto [st_s, samples] = get("/api/v1/samples?run=" + std::to_string(id) +
                             "&from=2020-01-01T00%3A00%3A00Z&limit=1000");
  ASSERT_EQ(st_s, 200u) << samples.dump();
  EXPECT_EQ(samples["rows"].size(), 30u);
  EXPECT_EQ(samples["rows"][29]["co2_ppm"], 449.0);

  // The robot's own pose log, committed every 0.2 s while the test runs.
  json poses;
  for (int i = 0; i < 100; ++i) {
    poses = get("/api/v1/poses?limit=2").second;
    if (poses["rows"].size() == 2u) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ASSERT_EQ(poses["rows"].size(), 2u) << poses.dump();
  EXPECT_TRUE(poses["rows"][0]["x_m"].is_number());
  EXPECT_EQ(poses["next_after"], poses["rows"][1]["id"]);

  auto [st_e, events] = get("/api/v1/events?since=0&limit=3");
  ASSERT_EQ(st_e, 200u);
  EXPECT_LE(events["rows"].size(), 3u);

  // Downloads: the exporter's files, streamed from disk, named for saving.
  const auto csv = request(port_, http::verb::get, "/api/v1/exports/fluxes-csv?ring=R2");
  ASSERT_EQ(csv.status, 200u) << csv.body;
  EXPECT_EQ(csv.content_type, "text/csv; charset=utf-8");
  EXPECT_NE(csv.disposition.find("attachment; filename=\"wetexplorer-all-"), std::string::npos)
      << csv.disposition;
  EXPECT_NE(csv.disposition.find("fluxes.csv\""), std::string::npos) << csv.disposition;
  EXPECT_EQ(csv.export_rows, "3");
  EXPECT_EQ(std::count(csv.body.begin(), csv.body.end(), '\n'), 4);  // header + 3 gases
  EXPECT_EQ(csv.body.rfind("visit,run,site,ring,", 0), 0u);
  const auto samples_csv =
      request(port_, http::verb::get, "/api/v1/exports/csv?run=" + std::to_string(id));
  ASSERT_EQ(samples_csv.status, 200u);
  EXPECT_EQ(samples_csv.export_rows, "30");
  const auto geo = request(port_, http::verb::get, "/api/v1/exports/geojson?site=demo");
  ASSERT_EQ(geo.status, 200u);
  EXPECT_EQ(geo.content_type, "application/geo+json");
  EXPECT_EQ(json::parse(geo.body)["features"].size(), 6u);
  const auto unknown_ring = request(port_, http::verb::get, "/api/v1/exports/csv?ring=R99");
  EXPECT_EQ(unknown_ring.status, 400u);
  EXPECT_NE(unknown_ring.body.find("no ring named 'R99'"), std::string::npos);
  EXPECT_EQ(request(port_, http::verb::get, "/api/v1/exports/xlsx").status, 404u);
  // No export file is left behind in the temporary directory.
  for (const auto& entry :
       std::filesystem::directory_iterator(std::filesystem::temp_directory_path()))
    EXPECT_EQ(entry.path().filename().string().rfind("wetexplorer-export-", 0), std::string::npos)
        << entry.path();

  // Clear refusals, named.
  auto expect_error = [&](const std::string& target, unsigned status, const std::string& text) {
    const auto r = request(port_, http::verb::get, target);
    EXPECT_EQ(r.status, status) << target;
    EXPECT_NE(r.body.find(text), std::string::npos) << target << ": " << r.body;
  };
  expect_error("/api/v1/fluxes?colour=red", 400, "unknown query parameter 'colour'");
  EXPECT_EQ(json::parse(request(port_, http::verb::get, "/api/v1/fluxes?limit=x").body)["field"],
            "limit");
  expect_error("/api/v1/fluxes?limit=0", 400, "'limit' must be an integer within [1, 1000]");
  expect_error("/api/v1/samples?from=noon", 400, "'from' must be an ISO 8601 time");
  expect_error("/api/v1/events?since=-3", 400, "'since' must be a non-negative integer");
  expect_error("/api/v1/runs?ring=R2&ring=R3", 400, "given twice");
  expect_error("/api/v1/runs/99999", 404, "no run with id 99999");
  expect_error("/api/v1/runs/abc", 404, "an {id} of /api/v1/runs/{id} is a positive integer");
  expect_error("/api/v1/missions/0", 404, "an {id} of /api/v1/missions/{id} is a positive integer");
  expect_error("/api/v1/poses?ring=R1", 400, "unknown query parameter 'ring'");
  const auto post = request(port_, http::verb::post, "/api/v1/runs", "{}");
  EXPECT_EQ(post.status, 405u);
}

// HEAD answers the GET's headers without its body: a GET on the same
// connection right after it parses cleanly, which it would not if body
// bytes had followed the HEAD's headers.
TEST_F(ServerIntegration, HeadAnswersHeadersWithoutABody) {
  net::io_context ioc;
  beast::tcp_stream stream(ioc);
  stream.connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), port_));
  beast::flat_buffer buffer;
  for (const char* target : {"/api/v1/site", "/api/v1/runs", "/api/v1/exports/geojson"}) {
    http::request<http::empty_body> head{http::verb::head, target, 11};
    head.set(http::field::host, "127.0.0.1");
    head.set(http::field::authorization, "Bearer " + default_token());
    http::write(stream, head);
    http::response_parser<http::string_body> p;
    p.skip(true);  // a HEAD response's Content-Length describes the GET's body
    http::read(stream, buffer, p);
    EXPECT_EQ(p.get().result_int(), 200u) << target;
    EXPECT_GT(std::stoul(std::string(p.get()[http::field::content_length])), 10u) << target;
    EXPECT_TRUE(p.get().body().empty());
  }
  http::request<http::empty_body> get{http::verb::get, "/healthz", 11};
  get.set(http::field::host, "127.0.0.1");
  http::write(stream, get);
  http::response<http::string_body> res;
  http::read(stream, buffer, res);
  EXPECT_EQ(res.result_int(), 200u);
  EXPECT_EQ(json::parse(res.body())["status"], "ok");
}

// Stored missions and schedules through the REST routes, down to the
// scheduler starting the stored mission on the robot on the wall clock.
TEST_F(ServerIntegration, AStoredScheduleStartsItsStoredMissionOnTheRobot) {
  const auto created = request(port_, http::verb::post, "/api/v1/missions",
                               R"({"name": "stored", "rings": ["R1"], "closure_s": 60})");
  ASSERT_EQ(created.status, 201u) << created.body;
  const auto mission_id = json::parse(created.body)["id"].get<std::int64_t>();
  EXPECT_EQ(json::parse(created.body)["rings"], json::array({"R1"}));
  for (const auto& [body, status, field] :
       {std::tuple{R"({"name": "stored", "rings": ["R1"]})", 409u, ""},
        std::tuple{R"({"rings": ["R1"]})", 400u, "name"},
        std::tuple{R"({"name": "x", "rings": ["R9"]})", 404u, "rings"},
        std::tuple{R"({"name": "x", "rings": ["R1"], "closure_s": "long"})", 400u, "closure_s"}}) {
    const auto r = request(port_, http::verb::post, "/api/v1/missions", body);
    EXPECT_EQ(r.status, status) << body << ": " << r.body;
    if (*field) {
      EXPECT_EQ(json::parse(r.body)["field"], field) << body << ": " << r.body;
    }
  }
  const auto list = json::parse(request(port_, http::verb::get, "/api/v1/missions").body);
  ASSERT_EQ(list["missions"].size(), 1u);
  EXPECT_EQ(list["missions"][0]["name"], "stored");
  EXPECT_EQ(request(port_, http::verb::get, "/api/v1/missions/999").status, 404u);
  EXPECT_EQ(request(port_, http::verb::get, "/api/v1/missions/abc").status, 404u);
  EXPECT_EQ(request(port_, http::verb::patch, "/api/v1/missions/1").status, 405u);

  const std::string mid = std::to_string(mission_id);
  for (const auto& [body, field, says] :
       {std::tuple{
            R"({"name": "s", "mission_id": )" + mid + R"(, "kind": "cron", "cron": "0 25 * * *"})",
            "cron", "hour"},
        std::tuple{R"({"name": "s", "mission_id": )" + mid +
                       R"(, "kind": "interval", "anchor": "2026-03-29T02:30", "every_s": 3600})",
                   "anchor", "does not exist in Europe/Copenhagen"},
        std::tuple{R"({"name": "s", "mission_id": )" + mid +
                       R"(, "kind": "interval", "anchor": "2026-06-01T00:00", "every_s": 5})",
                   "every_s", "every_s"},
        std::tuple{R"({"name": "s", "mission_id": )" + mid +
                       R"(, "kind": "cron", "cron": "0 1 * * *", "window": {"start": "9pm"}})",
                   "window.start", "HH:MM"},
        std::tuple{R"({"name": "s", "mission_id": )" + mid +
                       R"(, "kind": "cron", "cron": "0 1 * * *", "catch_up": "maybe"})",
                   "catch_up", "run_once"}}) {
    const auto r = request(port_, http::verb::post, "/api/v1/schedules", body);
    EXPECT_EQ(r.status, 400u) << body << ": " << r.body;
    const auto j = json::parse(r.body);
    EXPECT_EQ(j["field"], field) << r.body;
    EXPECT_NE(j["detail"].get<std::string>().find(says), std::string::npos) << r.body;
  }
  EXPECT_EQ(request(port_, http::verb::post, "/api/v1/schedules",
                    R"({"name": "s", "mission_id": 999, "kind": "cron", "cron": "0 1 * * *"})")
                .status,
            404u);

  // Due five seconds from now (creating it takes milliseconds; an anchor
  // already past at creation would never fire), then hourly.
  const auto now = std::chrono::duration_cast<std::chrono::seconds>(
                       std::chrono::system_clock::now().time_since_epoch())
                       .count();
  const std::string anchor = mission::format_utc(now + 5);
  const auto made =
      request(port_, http::verb::post, "/api/v1/schedules",
              R"({"name": "soon", "mission_id": )" + mid + R"(, "kind": "interval", "anchor": ")" +
                  anchor + R"(", "every_s": 3600, "window": {"start": "00:00", "end": "24:00"}})");
  ASSERT_EQ(made.status, 201u) << made.body;
  const auto schedule = json::parse(made.body);
  EXPECT_EQ(schedule["time_zone"], "Europe/Copenhagen");
  EXPECT_EQ(schedule["mission"], "stored");
  ASSERT_FALSE(schedule["next_runs"].empty()) << made.body;
  EXPECT_EQ(schedule["next_runs"][0]["utc"], anchor);
  const std::string sid = std::to_string(schedule["id"].get<std::int64_t>());
  const auto next = json::parse(
      request(port_, http::verb::get, "/api/v1/schedules/" + sid + "/next?count=3").body);
  ASSERT_EQ(next["next"].size(), 3u);
  EXPECT_EQ(next["next"][1]["utc"], mission::format_utc(now + 5 + 3600));
  EXPECT_EQ(request(port_, http::verb::get, "/api/v1/schedules/" + sid + "/next?count=0").status,
            400u);
  EXPECT_EQ(request(port_, http::verb::get, "/api/v1/schedules/" + sid + "/next?n=2").status, 400u);

  json firing;
  for (int i = 0; i < 250; ++i) {
    const auto f = json::parse(
        request(port_, http::verb::get, "/api/v1/schedules/" + sid + "/firings").body)["firings"];
    if (!f.empty() && f[0]["outcome"] != "requested") {
      firing = f[0];
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  ASSERT_FALSE(firing.is_null()) << "the schedule did not fire";
  EXPECT_EQ(firing["outcome"], "started") << firing.dump();
  EXPECT_EQ(firing["due_utc"], anchor);
  const auto status = json::parse(request(port_, http::verb::get, "/api/v1/status").body);
  EXPECT_EQ(status["mission"]["run_key"], firing["run_key"]);
  EXPECT_EQ(status["mission"]["name"], "stored");
  ASSERT_EQ(request(port_, http::verb::post, "/api/v1/missions/abort", "").status, 200u);
  const std::string run_sql = "SELECT count(*) FROM runs WHERE schedule_id = " + sid +
                              " AND mission_id = " + mid + " AND run_key = '" +
                              firing["run_key"].get<std::string>() + "'";
  for (int i = 0; i < 50 && sql_count(db_path_, run_sql) != 1; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_EQ(sql_count(db_path_, run_sql), 1);

  // The mission has a run now: it stays. The schedule goes.
  EXPECT_EQ(request(port_, http::verb::delete_, "/api/v1/missions/" + mid).status, 409u);
  EXPECT_EQ(request(port_, http::verb::delete_, "/api/v1/schedules/" + sid).status, 200u);
  EXPECT_EQ(request(port_, http::verb::get, "/api/v1/schedules/" + sid).status, 404u);
}

// A mission through the REST routes: bad bodies are refused naming the
// field, a good one starts on the robot, abort ends it, and the run and its
// visits are in the database.
TEST_F(ServerIntegration, MissionRoutesStartAndAbortARunThatIsStored) {
  for (const auto& [body, status, field] :
       {std::tuple{R"({"ringz": ["R1"]})", 400u, "ringz"},
        std::tuple{R"({"rings": "R1"})", 400u, "rings"},
        std::tuple{R"({"rings": ["R1"], "closure_s": -5})", 400u, "closure_s"},
        std::tuple{R"({"rings": ["R1", "R1"]})", 400u, "rings"},
        std::tuple{R"({"rings": ["R1"], "on_ring_failure": "panic"})", 400u, "on_ring_failure"},
        std::tuple{R"({"rings": ["R9"]})", 404u, "rings"}}) {
    const auto r = request(port_, http::verb::post, "/api/v1/missions/run", body);
    EXPECT_EQ(r.status, status) << body << ": " << r.body;
    EXPECT_EQ(json::parse(r.body)["field"], field) << body << ": " << r.body;
  }
  const auto get = request(port_, http::verb::get, "/api/v1/missions/run");
  EXPECT_EQ(get.status, 405u);

  auto mission = [&] {
    return json::parse(request(port_, http::verb::get, "/api/v1/status").body)["mission"];
  };
  const auto started = request(port_, http::verb::post, "/api/v1/missions/run",
                               R"({"rings": ["R1", "R2"], "closure_s": 60, "name": "it"})");
  ASSERT_EQ(started.status, 200u) << started.body;
  json m;
  for (int i = 0; i < 100; ++i) {
    m = mission();
    if (m["state"] == "navigating" || m["state"] == "targeting") break;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  ASSERT_TRUE(m["state"] == "navigating" || m["state"] == "targeting") << m.dump();
  EXPECT_EQ(m["name"], "it");
  ASSERT_EQ(m["rings"].size(), 2u);
  EXPECT_EQ(m["rings"][0]["ring"], "R1");
  EXPECT_EQ(m["current"], 0);
  ASSERT_EQ(request(port_, http::verb::post, "/api/v1/missions/abort", "").status, 200u);
  for (int i = 0; i < 50 && mission()["state"] != "aborted"; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_EQ(mission()["state"], "aborted");
  const std::string key = m["run_key"].get<std::string>();
  bool stored = false;
  for (int i = 0; i < 50 && !stored; ++i) {
    stored = sql_count(db_path_,
                       "SELECT count(*) FROM runs WHERE status = 'aborted' AND "
                       "ended_utc IS NOT NULL AND run_key = '" +
                           key + "'") == 1;
    if (!stored) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  EXPECT_TRUE(stored);
  EXPECT_EQ(sql_count(db_path_,
                      "SELECT count(*) FROM ring_visits WHERE status = 'skipped' AND "
                      "ended_utc IS NOT NULL"),
            2)
      << sql_count(db_path_, "SELECT count(*) FROM ring_visits WHERE ended_utc IS NULL")
      << " visits without an end";
}

TEST_F(ServerIntegration, BadRequestsGetClearErrors) {
  auto r = request(port_, http::verb::post, "/api/v1/robot/demo", "{not json");
  EXPECT_EQ(r.status, 400u);
  EXPECT_NE(json::parse(r.body)["error"].get<std::string>().find("JSON"), std::string::npos);
  r = request(port_, http::verb::post, "/api/v1/robot/demo", R"({"enabled": "yes"})");
  EXPECT_EQ(r.status, 400u);
  // An RFC 9457 problem naming the field at fault.
  EXPECT_EQ(r.content_type, "application/problem+json");
  const auto problem = json::parse(r.body);
  EXPECT_EQ(problem["status"], 400);
  EXPECT_EQ(problem["title"], "Bad Request");
  EXPECT_EQ(problem["field"], "enabled");
  EXPECT_NE(problem["detail"].get<std::string>().find("enabled"), std::string::npos);
  // A typo is refused, not ignored: {"enabled": true, "enabeld": false} is a 400.
  for (const auto& [target, body, field] :
       {std::tuple{"/api/v1/robot/demo", R"({"enabled": true, "enabeld": false})", "enabeld"},
        std::tuple{"/api/v1/robot/sample", R"({"rign": "R1"})", "rign"},
        std::tuple{"/api/v1/robot/navigate", R"({"goal": {"x_m": 1, "y_m": 1, "yaw": 0}})",
                   "goal.yaw"},
        std::tuple{"/api/v1/plan", R"({"ring": "R1", "speed": 2})", "speed"}}) {
    const auto refused = request(port_, http::verb::post, target, body);
    EXPECT_EQ(refused.status, 400u) << target;
    EXPECT_EQ(json::parse(refused.body)["field"], field) << target << ": " << refused.body;
  }
  r = request(port_, http::verb::get, "/api/v1/nope");
  EXPECT_EQ(r.status, 404u);
  r = request(port_, http::verb::delete_, "/api/v1/status");
  EXPECT_EQ(r.status, 405u);
  EXPECT_NE(r.body.find("DELETE is not allowed here: use GET, HEAD"), std::string::npos) << r.body;
  r = request(port_, http::verb::post, "/api/v1/robot/demo", std::string(100 * 1024, 'x'));
  EXPECT_EQ(r.status, 413u);
  EXPECT_NE(r.body.find("65536"), std::string::npos);
  r = request(port_, http::verb::get, "/../../etc/passwd");
  EXPECT_NE(r.status, 200u);
  // The server is still healthy after all of that.
  EXPECT_EQ(request(port_, http::verb::get, "/healthz").status, 200u);
}

TEST_F(ServerIntegration, WebSocketStreamsTelemetryAndPosesReachTheDatabase) {
  WsClient client(port_);
  auto& ws = client.ws;
  EXPECT_EQ(client.next()["type"], "hello");

  int telemetry = 0;
  double last_t = -1.0;
  std::uint64_t last_seq = 0;
  while (telemetry < 10) {
    const auto m = client.next();
    if (m["type"] != "telemetry") continue;
    const double t = m["sim_time_s"].get<double>();
    EXPECT_GT(t, last_t);
    EXPECT_GT(m["seq"].get<std::uint64_t>(), last_seq);
    last_t = t;
    last_seq = m["seq"].get<std::uint64_t>();
    ++telemetry;
  }
  EXPECT_EQ(telemetry, 10);

  // A ping gets a pong; garbage gets a refusal (an ack with ok false), not a
  // dropped socket.
  ws.write(net::buffer(std::string(R"({"type":"ping","id":7})")));
  ws.write(net::buffer(std::string("garbage")));
  bool pong = false;
  bool error = false;
  for (int i = 0; i < 50 && !(pong && error); ++i) {
    const auto m = client.next();
    pong = pong || (m["type"] == "pong" && m["id"] == 7);
    error = error || (m["type"] == "ack" && m["ok"] == false && m["id"].is_null());
  }
  EXPECT_TRUE(pong);
  EXPECT_TRUE(error);

  // E-stop over REST shows up on the stream.
  EXPECT_EQ(request(port_, http::verb::post, "/api/v1/robot/estop").status, 200u);
  bool estopped = false;
  for (int i = 0; i < 100 && !estopped; ++i) {
    const auto m = client.next();
    estopped = m["type"] == "telemetry" && m["robot_mode"] == "estop";
  }
  EXPECT_TRUE(estopped);
  ws.close(websocket::close_code::normal);

  app_->stop();
  EXPECT_GT(sql_count(db_path_, "SELECT count(*) FROM poses"), 0);
  EXPECT_EQ(sql_count(db_path_, "SELECT count(*) FROM sites WHERE name = 'demo'"), 1);
  EXPECT_EQ(sql_count(db_path_, "SELECT count(*) FROM rings"), 6);
  EXPECT_GE(
      sql_count(db_path_, "SELECT count(*) FROM events WHERE message LIKE '%emergency stop%'"), 1);
}

// A client that joins late first gets the last 20 events, all of them and
// in order (they once went into an 8-slot queue that dropped 12), and then
// every new one.
TEST_F(ServerIntegration, AJoiningClientGetsEveryRecentEventInOrder) {
  for (int i = 0; i < 12; ++i) {
    ASSERT_EQ(request(port_, http::verb::post, "/api/v1/robot/estop").status, 200u);
    ASSERT_EQ(request(port_, http::verb::post, "/api/v1/robot/estop/release").status, 200u);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // the events reach the hub
  WsClient client(port_);
  EXPECT_EQ(client.next()["type"], "hello");
  std::vector<json> events;
  for (int i = 0; i < 400 && events.size() < 20; ++i) {
    auto m = client.next();
    if (m["type"] == "event") events.push_back(std::move(m));
  }
  ASSERT_EQ(events.size(), 20u);
  for (std::size_t i = 1; i < events.size(); ++i)
    EXPECT_GE(events[i]["sim_time_s"].get<double>(), events[i - 1]["sim_time_s"].get<double>());
  // And a new event arrives after the history.
  ASSERT_EQ(request(port_, http::verb::post, "/api/v1/robot/estop").status, 200u);
  bool live = false;
  for (int i = 0; i < 400 && !live; ++i) {
    const auto m = client.next();
    live = m["type"] == "event" &&
           m["sim_time_s"].get<double>() >= events.back()["sim_time_s"].get<double>() &&
           m["message"].get<std::string>().find("emergency stop") != std::string::npos;
  }
  EXPECT_TRUE(live);
  client.ws.close(websocket::close_code::normal);
}

// GET /api/v1/site is the robot's site now: a ring taught over REST is in it.
TEST_F(ServerIntegration, ARingTaughtOverRestIsInTheSiteBody) {
  auto names = [&] {
    std::set<std::string> out;
    const auto site = json::parse(request(port_, http::verb::get, "/api/v1/site").body);
    for (const auto& r : site["rings"]) out.insert(r["name"].get<std::string>());
    return out;
  };
  EXPECT_FALSE(names().contains("T9"));
  // Taught only on RTK fixed: wait for the fix (the loop refuses until then).
  unsigned status = 0;
  for (int i = 0; i < 200 && status != 200u; ++i) {
    const auto r = request(port_, http::verb::post, "/api/v1/rings/teach", R"({"name": "T9"})");
    status = r.status;
    if (status != 200u) {
      ASSERT_EQ(status, 409u) << r.body;
      ASSERT_NE(r.body.find("RTK is not fixed"), std::string::npos) << r.body;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  }
  ASSERT_EQ(status, 200u) << "RTK never fixed";
  EXPECT_TRUE(names().contains("T9"));
  EXPECT_TRUE(names().contains("R1"));
}

// A live event carries its number in the event log, so a client that was
// closed as too slow resumes with GET /api/v1/events?since= exactly where it
// left off; a restart numbers on from what is stored.
TEST_F(ServerIntegration, LiveEventsCarryTheLogsNumbersAndResumeExactly) {
  auto live_events = [](WsClient& ws, const std::string& until) {
    std::vector<json> out;
    for (int i = 0; i < 2000; ++i) {
      auto m = ws.next();
      if (m["type"] != "event") continue;
      out.push_back(m);
      if (m["message"].get<std::string>().find(until) != std::string::npos) break;
    }
    return out;
  };
  auto stored_after = [&](std::uint64_t since) {
    for (int i = 0; i < 100; ++i) {
      const auto page = json::parse(
          request(port_, http::verb::get, "/api/v1/events?since=" + std::to_string(since)).body);
      if (!page["rows"].empty()) return page["rows"];
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return json::array();
  };
  {
    WsClient ws(port_);
    ws.next_of("hello");
    ASSERT_EQ(request(port_, http::verb::post, "/api/v1/robot/estop").status, 200u);
    ASSERT_EQ(request(port_, http::verb::post, "/api/v1/robot/estop/release").status, 200u);
    const auto events = live_events(ws, "emergency stop released");
    ASSERT_FALSE(events.empty());
    for (std::size_t i = 1; i < events.size(); ++i)
      EXPECT_EQ(events[i]["seq"].get<std::uint64_t>(),
                events[i - 1]["seq"].get<std::uint64_t>() + 1)
          << events[i].dump();
    // The log holds each under the same number.
    const auto& last = events.back();
    const auto seq = last["seq"].get<std::uint64_t>();
    ASSERT_GT(seq, 1u);
    const auto rows = stored_after(seq - 1);
    ASSERT_FALSE(rows.empty());
    EXPECT_EQ(rows[0]["seq"], seq);
    EXPECT_EQ(rows[0]["message"], last["message"]);
  }
  const auto before = sql_count(db_path_, "SELECT MAX(id) FROM events");
  ASSERT_GT(before, 0);
  app_.reset();
  app_ = std::make_unique<App>(app_config_, WE_BUILD_DIR);
  port_ = app_->start();
  WsClient ws(port_);
  ws.next_of("hello");
  ASSERT_EQ(request(port_, http::verb::post, "/api/v1/robot/estop").status, 200u);
  const auto events = live_events(ws, "emergency stop");
  ASSERT_FALSE(events.empty());
  const auto seq = events.back()["seq"].get<std::uint64_t>();
  EXPECT_GT(seq, static_cast<std::uint64_t>(before));
  const auto rows = stored_after(seq - 1);
  ASSERT_FALSE(rows.empty());
  EXPECT_EQ(rows[0]["seq"], seq);
  EXPECT_EQ(rows[0]["message"], events.back()["message"]);
}

// A WebSocket client still connected when the server is destroyed (it
// never answers the close frame) must not outlive the hub it leaves.
TEST_F(ServerIntegration, AWebSocketOpenAtShutdownDoesNotOutliveTheServer) {
  WsClient client(port_);
  client.next();  // hello
  app_.reset();   // the client reads nothing more and never closes
  beast::error_code ec;
  for (int i = 0; i < 1000 && !ec; ++i) {
    client.buf.consume(client.buf.size());
    client.ws.read(client.buf, ec);
  }
  EXPECT_TRUE(ec);  // closed by the server, and this process is still alive
}

// Past max_connections a new connection is closed at once (not queued in
// the kernel for ever, not served); when one closes, service resumes.
// The database fills up (capped by database.max_size_mb) while the server
// runs: status says so, the robot still stops on an e-stop and the server
// keeps answering; the science records wait in memory (the writer's own
// tests cover their commit once there is room).
TEST(ServerStorage, AFullDatabaseIsReportedAndTheServerKeepsAnswering) {
  test::TempDir dir;
  const auto path = dir.path() / "full.db";
  auto cfg = load_app_config(
      test::source_dir() / "config" / "wetexplorer.yaml",
      {"server.address=127.0.0.1", "server.port=0", "database.path=" + path.string(),
       "database.max_size_mb=0.01", "robot.loop.executor.sim_speed=8", "logging.level=error",
       std::string("server.web_root=") + WE_BUILD_DIR + "/web"});
  default_token() = grant(path, "olga", db::Role::kOperator);
  App app(cfg, WE_BUILD_DIR);
  const auto port = app.start();
  json storage;
  for (int i = 0; i < 200; ++i) {
    storage = json::parse(request(port, http::verb::get, "/api/v1/status").body)["storage"];
    if (storage["ok"] == false) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ASSERT_EQ(storage["ok"], false) << storage.dump();
  EXPECT_NE(storage["error"].get<std::string>().find("full"), std::string::npos) << storage.dump();
  EXPECT_GT(storage["refused"]["pose"].get<int>() + storage["failed"]["pose"].get<int>(), 0);
  EXPECT_EQ(storage["failed"]["event"], 0);  // held, not lost
  EXPECT_EQ(request(port, http::verb::get, "/healthz").status, 200u);
  EXPECT_EQ(request(port, http::verb::post, "/api/v1/robot/estop").status, 200u);
  json s;
  for (int i = 0; i < 40; ++i) {
    s = json::parse(request(port, http::verb::get, "/api/v1/status").body);
    if (s["robot_mode"] == "estop") break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  EXPECT_EQ(s["robot_mode"], "estop");
  EXPECT_GT(s["storage"]["queued"].get<int>(), 0);  // the e-stop's events, held
}

TEST(ServerLimits, ConnectionsBeyondTheCapAreClosedAtOnce) {
  test::TempDir dir;
  auto cfg =
      load_app_config(test::source_dir() / "config" / "wetexplorer.yaml",
                      {"server.address=127.0.0.1", "server.port=0", "server.max_connections=3",
                       "database.path=" + (dir.path() / "cap.db").string(), "logging.level=warn",
                       std::string("server.web_root=") + WE_BUILD_DIR + "/web"});
  default_token() = grant(dir.path() / "cap.db", "olga", db::Role::kOperator);
  App app(cfg, WE_BUILD_DIR);
  const auto port = app.start();
  net::io_context ioc;
  std::vector<std::unique_ptr<tcp::socket>> idle;
  for (int i = 0; i < 3; ++i) {
    idle.push_back(std::make_unique<tcp::socket>(ioc));
    idle.back()->connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), port));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // all three accepted
  tcp::socket extra(ioc);
  extra.connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), port));
  char byte = 0;
  beast::error_code ec;
  const auto t0 = std::chrono::steady_clock::now();
  extra.read_some(net::buffer(&byte, 1), ec);
  EXPECT_EQ(ec, net::error::eof);  // closed by the server, without a reply
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(2));
  idle.pop_back();
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  const auto status = json::parse(request(port, http::verb::get, "/api/v1/status").body);
  EXPECT_GE(status["refused_connections"].get<int>(), 1);
  EXPECT_EQ(status["connections"].get<int>(), 3);  // two idle ones and this request
}

TEST_F(ServerIntegration, PlansToARingStagingPoseOnTheSiteCostmap) {
  const auto r = request(port_, http::verb::post, "/api/v1/plan", R"({"ring": "R6"})");
  ASSERT_EQ(r.status, 200u) << r.body;
  const auto j = json::parse(r.body);
  EXPECT_EQ(j["status"], "found");
  ASSERT_GT(j["path"].size(), 10u);
  const auto& last = j["path"].back();
  EXPECT_NEAR(last[0].get<double>(), j["goal"]["x_m"].get<double>(), 1e-6);
  EXPECT_NEAR(last[1].get<double>(), j["goal"]["y_m"].get<double>(), 1e-6);
  // The staging pose is 0.45 m (TCP) + 0.60 m (lift offset) from ring R6 at (5, 5).
  EXPECT_NEAR(
      std::hypot(j["goal"]["x_m"].get<double>() - 5.0, j["goal"]["y_m"].get<double>() - 5.0), 1.05,
      1e-6);
  EXPECT_GT(j["min_clearance_m"].get<double>(), 0.05);  // the body's outline, not its centre
  EXPECT_GT(j["length_m"].get<double>(), 1.0);

  EXPECT_EQ(request(port_, http::verb::post, "/api/v1/plan", R"({"ring": "R99"})").status, 404u);
  EXPECT_EQ(request(port_, http::verb::post, "/api/v1/plan", R"({"ring": 3})").status, 400u);
  EXPECT_EQ(request(port_, http::verb::post, "/api/v1/plan", "[1,2]").status, 400u);
  const auto pond =
      request(port_, http::verb::post, "/api/v1/plan", R"({"goal": {"x_m": 3.8, "y_m": 2.5}})");
  EXPECT_EQ(pond.status, 422u);
  EXPECT_EQ(json::parse(pond.body)["status"], "goal_in_collision");
}

TEST_F(ServerIntegration, NavigatesToARingAndCancels) {
  auto r = request(port_, http::verb::post, "/api/v1/robot/navigate", R"({"ring": "R1"})");
  ASSERT_EQ(r.status, 200u) << r.body;
  EXPECT_EQ(json::parse(r.body)["goal"]["ring"], "R1");
  json nav;
  for (int i = 0; i < 100; ++i) {
    nav = json::parse(request(port_, http::verb::get, "/api/v1/status").body)["navigation"];
    if (nav["phase"] == "following") break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ASSERT_EQ(nav["phase"], "following") << nav.dump();
  EXPECT_EQ(nav["ring"], "R1");
  EXPECT_TRUE(nav["goal"].is_object());
  EXPECT_GT(nav["distance_left_m"].get<double>(), 0.5);
  const auto path =
      json::parse(request(port_, http::verb::get, "/api/v1/robot/navigation/path").body);
  EXPECT_EQ(path["seq"], nav["path_seq"]);
  ASSERT_GT(path["path"].size(), 10u);
  EXPECT_NEAR(path["path"].back()[0].get<double>(), nav["goal"]["x_m"].get<double>(), 1e-6);

  EXPECT_EQ(request(port_, http::verb::post, "/api/v1/robot/navigate/cancel").status, 200u);
  json s;
  for (int i = 0; i < 40; ++i) {
    s = json::parse(request(port_, http::verb::get, "/api/v1/status").body);
    if (s["navigation"]["outcome"] == "cancelled") break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  EXPECT_EQ(s["navigation"]["outcome"], "cancelled");
  EXPECT_EQ(s["robot_mode"], "idle");

  EXPECT_EQ(request(port_, http::verb::post, "/api/v1/robot/navigate", R"({"ring": "R99"})").status,
            404u);
  EXPECT_EQ(request(port_, http::verb::post, "/api/v1/robot/navigate", R"({"ring": 1})").status,
            400u);
  EXPECT_EQ(request(port_, http::verb::post, "/api/v1/robot/navigate",
                    R"({"ring": "R1", "align": "yes"})")
                .status,
            400u);
  EXPECT_EQ(request(port_, http::verb::post, "/api/v1/robot/navigate", R"({"goal": {"x_m": 1.0}})")
                .status,
            400u);
  EXPECT_EQ(request(port_, http::verb::get, "/api/v1/robot/navigate").status, 405u);
  const auto pose = request(port_, http::verb::post, "/api/v1/robot/navigate",
                            R"({"goal": {"x_m": 6.0, "y_m": 6.0, "yaw_rad": 1.57}})");
  EXPECT_EQ(pose.status, 200u);
  EXPECT_NEAR(json::parse(pose.body)["goal"]["x_m"].get<double>(), 6.0, 1e-12);
}

// A plan preview on the 100 m map runs on the robot's planning worker: the
// e-stop is answered at once while it runs, and a second preview is told
// the planner is busy instead of waiting behind it.
TEST(ServerOnTheWetland, APlanOnTheLargeMapDoesNotDelayTheEStop) {
  test::TempDir dir;
  const auto site_file = test::write_wetland_site(dir.path());
  auto cfg = load_app_config(
      test::source_dir() / "config" / "wetexplorer.yaml",
      {"server.address=127.0.0.1", "server.port=0",
       "database.path=" + (dir.path() / "w.db").string(), "site_file=" + site_file.string(),
       "logging.level=warn", "robot.perception.enabled=false",
       // No relaxed search and no analytic shot: the search keeps the
       // planner busy for its whole time limit, whatever the machine.
       "planning.hybrid_astar.relax_after_iterations=0",
       "planning.hybrid_astar.analytic_expansion_max_length_m=0.01",
       "planning.hybrid_astar.max_planning_time_s=1.5"});
  default_token() = grant(dir.path() / "w.db", "olga", db::Role::kOperator);
  App app(cfg, WE_BUILD_DIR);
  const auto port = app.start();
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  Reply plan{};
  std::chrono::steady_clock::time_point plan_done;
  std::thread planner([&] {
    plan = request(port, http::verb::post, "/api/v1/plan",
                   R"({"goal": {"x_m": 93.47, "y_m": 49.20, "yaw_rad": -1.88}})");
    plan_done = std::chrono::steady_clock::now();
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // the search is under way
  EXPECT_EQ(request(port, http::verb::post, "/api/v1/plan", R"({"ring": "C1"})").status, 503u);
  const auto t0 = std::chrono::steady_clock::now();
  const auto estop = request(port, http::verb::post, "/api/v1/robot/estop");
  const double estop_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(estop.status, 200u);
  // The loop applies it at once: the status says so within a control tick or two.
  json s;
  for (int i = 0; i < 20; ++i) {
    s = json::parse(request(port, http::verb::get, "/api/v1/status").body);
    if (s["robot_mode"] == "estop") break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  const double stopped_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  planner.join();
  const double plan_ms = json::parse(plan.body).value("total_ms", 0.0);
  std::printf("e-stop answered in %.1f ms, in effect within %.1f ms, while a %.0f ms plan ran\n",
              estop_ms, stopped_ms, plan_ms);
  EXPECT_EQ(s["robot_mode"], "estop");
  EXPECT_LT(estop_ms, 100.0);
  EXPECT_LT(stopped_ms, 200.0);
  const double plan_answered_ms = std::chrono::duration<double, std::milli>(plan_done - t0).count();
  // It really was planning all that time.
  EXPECT_GT(plan_answered_ms, stopped_ms);
  EXPECT_GT(plan_ms, 1000.0);
}

// DNS rebinding: a page whose name resolves to the robot sends that name as
// Host; only IP addresses and the configured names are answered, GETs too.
TEST_F(ServerIntegration, AnUnknownHostIsRefusedEvenForReading) {
  const std::string port = ":" + std::to_string(port_);
  auto r = request(port_, http::verb::get, "/api/v1/status", "", "", "", "evil.example" + port);
  EXPECT_EQ(r.status, 421u);
  EXPECT_NE(r.body.find("evil.example"), std::string::npos) << r.body;
  EXPECT_EQ(request(port_, http::verb::get, "/", "", "", "", "rebind.example").status, 421u);
  EXPECT_EQ(
      request(port_, http::verb::get, "/api/v1/status", "", "", "", "LocalHost" + port).status,
      200u);
  EXPECT_EQ(
      request(port_, http::verb::get, "/api/v1/status", "", "", "", "wetexplorer.local").status,
      200u);
  EXPECT_EQ(request(port_, http::verb::get, "/healthz", "", "", "", "[::1]" + port).status, 200u);
  // The upgrade too.
  net::io_context ioc;
  websocket::stream<beast::tcp_stream> ws(ioc);
  beast::get_lowest_layer(ws).connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), port_));
  beast::error_code ec;
  ws.handshake("evil.example" + port, "/api/v1/ws", ec);
  EXPECT_TRUE(ec);
}

// A request line the parser refuses gets a 400 that says why, not a
// dropped connection; a wrong method gets 405 with Allow.
TEST_F(ServerIntegration, MalformedRequestsAreAnsweredNotDropped) {
  net::io_context ioc;
  tcp::socket sock(ioc);
  sock.connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), port_));
  net::write(sock, net::buffer(std::string("G\x01T / HTTP/1.1\r\nHost: x\r\n\r\n")));
  std::string reply;
  beast::error_code ec;
  char buf[512];
  while (!ec) {
    const auto n = sock.read_some(net::buffer(buf), ec);
    reply.append(buf, n);
  }
  EXPECT_EQ(reply.rfind("HTTP/1.1 400", 0), 0u) << reply;
  EXPECT_NE(reply.find("malformed request"), std::string::npos) << reply;

  net::io_context ioc2;
  beast::tcp_stream stream(ioc2);
  stream.connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), port_));
  http::request<http::string_body> req{http::verb::put, "/api/v1/robot/estop", 11};
  req.set(http::field::host, "127.0.0.1:" + std::to_string(port_));
  req.prepare_payload();
  http::write(stream, req);
  beast::flat_buffer b;
  http::response<http::string_body> res;
  http::read(stream, b, res);
  EXPECT_EQ(res.result_int(), 405u);
  EXPECT_EQ(res[http::field::allow], "POST");
}

// A page from elsewhere that the operator has open must not drive the
// robot: a foreign Origin is refused on every request that changes
// something, also as text/plain (which a browser sends without a
// preflight), and a body must be JSON. Stopping stays open to anyone.
TEST_F(ServerIntegration, CrossSiteRequestsCannotDriveTheRobot) {
  const std::string self = "http://127.0.0.1:" + std::to_string(port_);
  const std::string demo_on = R"({"enabled": true})";
  // The shipped config drives the demo route from the start: stop it first.
  ASSERT_EQ(request(port_, http::verb::post, "/api/v1/robot/demo", R"({"enabled": false})",
                    "application/json", self)
                .status,
            200u);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  auto r = request(port_, http::verb::post, "/api/v1/robot/demo", demo_on, "application/json",
                   "http://evil.example");
  EXPECT_EQ(r.status, 403u);
  EXPECT_NE(r.body.find("evil.example"), std::string::npos) << r.body;
  r = request(port_, http::verb::post, "/api/v1/robot/demo", demo_on, "text/plain",
              "http://evil.example");
  EXPECT_EQ(r.status, 403u);
  r = request(port_, http::verb::post, "/api/v1/robot/navigate", R"({"ring": "R2"})",
              "text/plain;charset=UTF-8", self);
  EXPECT_EQ(r.status, 415u);
  EXPECT_NE(r.body.find("application/json"), std::string::npos) << r.body;
  // Nothing moved.
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  // The same origin may; anyone may stop it.
  EXPECT_EQ(request(port_, http::verb::post, "/api/v1/robot/demo", demo_on,
                    "application/json; charset=utf-8", self)
                .status,
            200u);
  EXPECT_EQ(request(port_, http::verb::post, "/api/v1/robot/estop", "", "application/json",
                    "http://evil.example")
                .status,
            200u);
  EXPECT_EQ(request(port_, http::verb::get, "/api/v1/status", "", "application/json",
                    "http://evil.example")
                .status,
            200u);
}

TEST_F(ServerIntegration, CrossOriginWebSocketIsRefused) {
  net::io_context ioc;
  websocket::stream<beast::tcp_stream> ws(ioc);
  beast::get_lowest_layer(ws).connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), port_));
  ws.set_option(websocket::stream_base::decorator(
      [](websocket::request_type& req) { req.set(http::field::origin, "http://evil.example"); }));
  beast::error_code ec;
  ws.handshake("127.0.0.1:" + std::to_string(port_), "/api/v1/ws", ec);
  EXPECT_TRUE(ec);
}

// The exposition format's rules (Prometheus text 0.0.4): HELP and TYPE once
// per name and before its samples, a metric's samples in one group, names
// and labels well formed, every histogram's buckets cumulative in rising
// `le` with "+Inf" equal to its count. Returns the problems.
std::vector<std::string> prometheus_problems(const std::string& text) {
  std::vector<std::string> problems;
  const std::regex sample(
      R"(^([a-zA-Z_:][a-zA-Z0-9_:]*)(\{([a-zA-Z_][a-zA-Z0-9_]*="(\\.|[^"\\])*",?)*\})? (\S+)$)");
  std::map<std::string, std::string> types;
  std::set<std::string> finished;
  std::string current;
  std::map<std::string, std::pair<double, double>> last_bucket;  // series -> (le, count)
  std::istringstream in(text);
  std::string line;
  if (text.empty() || text.back() != '\n') problems.push_back("does not end with a newline");
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    if (line.starts_with("# TYPE ")) {
      std::istringstream l(line.substr(7));
      std::string name, type;
      l >> name >> type;
      if (types.count(name)) problems.push_back("TYPE twice: " + name);
      types[name] = type;
      continue;
    }
    if (line.starts_with("#")) continue;
    std::smatch m;
    if (!std::regex_match(line, m, sample)) {
      problems.push_back("malformed: " + line);
      continue;
    }
    std::string name = m[1];
    std::string family = name;
    for (const char* suffix : {"_bucket", "_sum", "_count"})
      if (!types.count(family) && family.ends_with(suffix))
        family = family.substr(0, family.size() - std::string(suffix).size());
    if (!types.count(family)) problems.push_back("no TYPE before " + name);
    if (family != current) {
      if (finished.count(family)) problems.push_back("samples of " + family + " not together");
      if (!current.empty()) finished.insert(current);
      current = family;
    }
    const double value = m[5] == "+Inf" ? INFINITY : std::stod(m[5]);
    if (name.ends_with("_bucket") && types[family] == "histogram") {
      const std::string labels = m[2];
      const auto le_at = labels.find("le=\"");
      const std::string series = labels.substr(0, le_at);
      const std::string le_text = labels.substr(le_at + 4, labels.find('"', le_at + 4) - le_at - 4);
      const double le = le_text == "+Inf" ? INFINITY : std::stod(le_text);
      auto& [prev_le, prev_count] = last_bucket[family + series];
      if (le <= prev_le && prev_count > 0) problems.push_back("le not rising: " + line);
      if (value < prev_count) problems.push_back("buckets not cumulative: " + line);
      prev_le = le;
      prev_count = value;
    }
    if (name.ends_with("_count") && types[family] == "histogram") {
      std::string series = std::string(m[2]);
      series = series.empty() ? "" : series.substr(0, series.size() - 1) + ",";
      if (last_bucket[family + series].second != value)
        problems.push_back("+Inf bucket is not the count: " + line);
    }
  }
  return problems;
}

TEST_F(ServerIntegration, MetricsAreValidPrometheusTextAndCountWhatHappened) {
  for (int i = 0; i < 3; ++i) request(port_, http::verb::get, "/api/v1/status");
  request(port_, http::verb::get, "/api/v1/runs/424242");  // 404 of a route: its series
  request(port_, http::verb::get, "/api/v1/no/such/route/ever");
  WsClient ws(port_);
  ws.next_of("telemetry");
  const auto r = request(port_, http::verb::get, "/metrics");
  ASSERT_EQ(r.status, 200u) << r.body;
  EXPECT_EQ(r.content_type, "text/plain; version=0.0.4; charset=utf-8");
  // The checker itself catches what it is for.
  EXPECT_FALSE(prometheus_problems("# TYPE x histogram\nx_bucket{le=\"1\"} 2\n"
                                   "x_bucket{le=\"+Inf\"} 1\nx_sum 1\nx_count 1\n")
                   .empty());
  EXPECT_FALSE(prometheus_problems("# TYPE a gauge\na 1\n# TYPE b gauge\nb 1\na 2\n").empty());
  EXPECT_FALSE(prometheus_problems("a 1\n").empty());
  const auto problems = prometheus_problems(r.body);
  EXPECT_TRUE(problems.empty()) << ::testing::PrintToString(problems) << "\n" << r.body;
  EXPECT_NE(r.body.find("wetexplorer_http_requests_total{route=\"/api/v1/status\",code=\"200\"} 3"),
            std::string::npos)
      << r.body;
  EXPECT_NE(r.body.find("wetexplorer_http_requests_total{route=\"unmatched\",code=\"404\"} 1"),
            std::string::npos)
      << r.body;
  EXPECT_NE(
      r.body.find("wetexplorer_http_requests_total{route=\"/api/v1/runs/{id}\",code=\"404\"} 1"),
      std::string::npos)
      << r.body;
  EXPECT_EQ(r.body.find("no/such"), std::string::npos);  // made-up paths add no series
  EXPECT_NE(r.body.find("wetexplorer_websocket_clients 1\n"), std::string::npos);
  EXPECT_NE(r.body.find("wetexplorer_loop_task_runs_total{task=\"control\"}"), std::string::npos)
      << r.body;
  EXPECT_NE(r.body.find("wetexplorer_robot_mode{mode=\""), std::string::npos);
  // Not for strangers.
  EXPECT_EQ(request_as("-", port_, http::verb::get, "/metrics").status, 401u);
}

TEST_F(ServerIntegration, ServesTheDashboardWithMimeTypes) {
  if (!std::filesystem::exists(std::filesystem::path(WE_BUILD_DIR) / "web" / "index.html")) {
    GTEST_SKIP() << "dashboard not built (WE_BUILD_WEB=OFF)";
  }
  const auto index = request(port_, http::verb::get, "/");
  EXPECT_EQ(index.status, 200u);
  EXPECT_EQ(index.content_type, "text/html; charset=utf-8");
  EXPECT_NE(index.body.find("WetExplorer"), std::string::npos);
  const auto pos = index.body.find("assets/");
  ASSERT_NE(pos, std::string::npos);
  const auto end = index.body.find('"', pos);
  const auto asset = request(port_, http::verb::get, "/" + index.body.substr(pos, end - pos));
  EXPECT_EQ(asset.status, 200u);
  EXPECT_TRUE(asset.content_type.starts_with("application/javascript") ||
              asset.content_type.starts_with("text/css"))
      << asset.content_type;
}

}  // namespace
}  // namespace we::server
