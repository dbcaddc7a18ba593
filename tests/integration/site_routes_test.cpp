// Sites, rings and no-go zones over REST (server/api/site_handler.hpp): the
// robot's own site is edited through the robot (its costmap follows), other
// sites in the store, and every edit outlives a restart that loads the site
// file again.
#include <chrono>
#include <thread>

#include "robot/mapping/costmap.hpp"
#include "tests/integration/logged_in_server.hpp"

namespace we::server {
namespace {

class SiteRoutes : public LoggedInServer {
 protected:
  void SetUp() override { start(); }

  std::int64_t robot_site_id() {
    const auto r = as(viewer_, http::verb::get, "/api/v1/sites");
    EXPECT_EQ(r.status, 200u) << r.body;
    const auto list = json::parse(r.body);
    for (const auto& s : list["sites"])
      if (s["robot"] == true) return s["id"].get<std::int64_t>();
    ADD_FAILURE() << "no site is the robot's: " << r.body;
    return 0;
  }
  // The robot's costmap at a map point, once it has `want` (rebuilds run on
  // the planning worker), or what it has after 10 s.
  int cost_at(double x, double y, std::function<bool(int)> want) {
    int cost = -1;
    for (int i = 0; i < 200; ++i) {
      const auto map = app_->robot().costmap();
      int cx = 0, cy = 0;
      EXPECT_TRUE(map->world_to_cell(x, y, cx, cy)) << x << ", " << y;
      cost = map->cost(cx, cy);
      if (want(cost)) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return cost;
  }
  json live_site() { return json::parse(as(viewer_, http::verb::get, "/api/v1/site").body); }
  static const json* ring_named(const json& site, const std::string& name) {
    for (const auto& r : site["rings"])
      if (r["name"] == name) return &r;
    return nullptr;
  }
};

constexpr int kLethal = 254;

TEST_F(SiteRoutes, AnEditOfTheRobotsSiteMovesItsCostmapAndOutlivesARestart) {
  const auto id = robot_site_id();
  ASSERT_GT(id, 0);
  const std::string base = "/api/v1/sites/" + std::to_string(id);
  ASSERT_EQ(cost_at(2.5, 0.0, [](int c) { return c == kLethal; }), kLethal) << "R2's collar";
  ASSERT_LT(cost_at(2.5, 6.5, [](int) { return true; }), 253);

  // A new ring: a robot command, accepted by the loop.
  auto r = as(operator_, http::verb::put, base + "/rings/N1",
              R"({"x_m": 2.5, "y_m": 6.5, "inner_diameter_m": 0.25})");
  ASSERT_EQ(r.status, 200u) << r.body;
  auto j = json::parse(r.body);
  EXPECT_EQ(j["outcome"], "accepted");
  EXPECT_GT(j["id"].get<std::uint64_t>(), 0u);
  EXPECT_EQ(j["ring"]["name"], "N1");
  EXPECT_NEAR(j["ring"]["lat_deg"].get<double>(), 56.2295 + 6.5 / 111300.0, 1e-6);
  ASSERT_NE(ring_named(live_site(), "N1"), nullptr);
  EXPECT_EQ(cost_at(2.5, 6.5, [](int c) { return c == kLethal; }), kLethal);

  // A retired ring leaves no collar behind.
  r = as(operator_, http::verb::delete_, base + "/rings/R2");
  ASSERT_EQ(r.status, 200u) << r.body;
  EXPECT_EQ(ring_named(live_site(), "R2"), nullptr);
  EXPECT_LT(cost_at(2.5, 0.0, [](int c) { return c < 253; }), 253);
  EXPECT_EQ(as(operator_, http::verb::delete_, base + "/rings/R2").status, 404u);

  // Zones: what GET gives, less the willow, plus a peat cutting.
  auto zones = json::parse(as(viewer_, http::verb::get, base + "/zones").body);
  ASSERT_EQ(zones["type"], "FeatureCollection");
  json kept = json::array();
  for (const auto& f : zones["features"])
    if (f["properties"]["name"] != "willow") kept.push_back(f);
  const double lat0 = 56.2295, lon0 = 9.5810;
  const double dlat = 1.0 / 111300.0, dlon = 1.0 / 61900.0;  // degrees per metre here, roughly
  auto corner = [&](double x, double y) { return json::array({lon0 + x * dlon, lat0 + y * dlat}); };
  kept.push_back({{"type", "Feature"},
                  {"properties", {{"name", "peat cutting"}, {"kind", "pond"}}},
                  {"geometry",
                   {{"type", "Polygon"},
                    {"coordinates",
                     {{corner(5.9, 3.5), corner(6.7, 3.5), corner(6.7, 4.2), corner(5.9, 4.2),
                       corner(5.9, 3.5)}}}}}});
  zones["features"] = kept;
  r = as(operator_, http::verb::put, base + "/zones", zones.dump());
  ASSERT_EQ(r.status, 200u) << r.body;
  EXPECT_EQ(json::parse(r.body)["zones"], kept.size());
  EXPECT_EQ(cost_at(6.3, 3.85, [](int c) { return c == kLethal; }), kLethal);
  EXPECT_LT(cost_at(6.9, 2.5, [](int c) { return c < kLethal; }), kLethal) << "the willow stays";

  auto zone_names = [&](const json& fc) {
    std::set<std::string> out;
    for (const auto& f : fc["features"]) out.insert(f["properties"]["name"]);
    return out;
  };
  const auto expected_zones =
      zone_names(json::parse(as(viewer_, http::verb::get, "/api/v1/zones").body));
  EXPECT_TRUE(expected_zones.contains("peat cutting"));
  EXPECT_FALSE(expected_zones.contains("willow"));
  ASSERT_TRUE(stored_event("site", "ring N1 put"));
  ASSERT_TRUE(stored_event("site", "no-go zones replaced"));

  // The next start loads the site file again: the edits stand.
  restart();
  const auto site = live_site();
  const auto* n1 = ring_named(site, "N1");
  ASSERT_NE(n1, nullptr) << site.dump();
  EXPECT_NEAR((*n1)["x_m"].get<double>(), 2.5, 1e-9);
  EXPECT_NEAR((*n1)["inner_diameter_m"].get<double>(), 0.25, 1e-12);
  EXPECT_EQ(ring_named(site, "R2"), nullptr);
  EXPECT_NE(ring_named(site, "R1"), nullptr);
  EXPECT_EQ(zone_names(json::parse(as(viewer_, http::verb::get, "/api/v1/zones").body)),
            expected_zones);
  EXPECT_EQ(cost_at(2.5, 6.5, [](int c) { return c == kLethal; }), kLethal);
  EXPECT_LT(cost_at(2.5, 0.0, [](int c) { return c < 253; }), 253);
}

TEST_F(SiteRoutes, AnotherSiteIsCreatedEditedAndDeletedInTheStore) {
  auto r = as(operator_, http::verb::post, "/api/v1/sites",
              R"({"name": "fen-2", "datum": {"lat_deg": 55.7, "lon_deg": 12.4, "alt_m": 3},
                  "time_zone": "Europe/Copenhagen"})");
  ASSERT_EQ(r.status, 201u) << r.body;
  const auto site = json::parse(r.body);
  EXPECT_EQ(site["robot"], false);
  const std::string base = "/api/v1/sites/" + std::to_string(site["id"].get<std::int64_t>());
  r = as(operator_, http::verb::post, "/api/v1/sites",
         R"({"name": "fen-2", "datum": {"lat_deg": 1, "lon_deg": 2}})");
  EXPECT_EQ(r.status, 409u) << r.body;
  EXPECT_EQ(json::parse(r.body)["field"], "name");

  // A ring by its WGS-84 position: stored with its map position.
  r = as(operator_, http::verb::put, base + "/rings/A",
         R"({"lat_deg": 55.70002, "lon_deg": 12.40003, "collar_height_m": 0.04})");
  ASSERT_EQ(r.status, 200u) << r.body;
  EXPECT_EQ(json::parse(r.body)["outcome"], "stored");
  auto got = json::parse(as(viewer_, http::verb::get, base).body);
  ASSERT_EQ(got["rings"].size(), 1u) << got.dump();
  const auto& a = got["rings"][0];
  EXPECT_NEAR(a["y_m"].get<double>(), 0.00002 * 111300.0, 0.05);
  EXPECT_NEAR(a["lat_deg"].get<double>(), 55.70002, 1e-9);
  EXPECT_NEAR(a["lon_deg"].get<double>(), 12.40003, 1e-9);
  EXPECT_DOUBLE_EQ(a["collar_height_m"].get<double>(), 0.04);

  // A bow-tie is not a zone: the site's own validation refuses it.
  const json bow_tie = {{"type", "FeatureCollection"},
                        {"features",
                         {{{"type", "Feature"},
                           {"properties", {{"name", "bow tie"}}},
                           {"geometry",
                            {{"type", "Polygon"},
                             {"coordinates",
                              {{{12.4, 55.7},
                                {12.4001, 55.7001},
                                {12.4001, 55.7},
                                {12.4, 55.7001},
                                {12.4, 55.7}}}}}}}}}};
  r = as(operator_, http::verb::put, base + "/zones", bow_tie.dump());
  EXPECT_EQ(r.status, 400u) << r.body;
  EXPECT_NE(r.body.find("no_go_zones[0].polygon"), std::string::npos) << r.body;
  // A square over ring A: the ring could never be reached, so it is refused too.
  json square = bow_tie;
  square["features"][0]["geometry"]["coordinates"][0] = {
      {12.4, 55.7}, {12.4001, 55.7}, {12.4001, 55.7001}, {12.4, 55.7001}, {12.4, 55.7}};
  r = as(operator_, http::verb::put, base + "/zones", square.dump());
  EXPECT_EQ(r.status, 400u) << r.body;
  EXPECT_NE(r.body.find("ring 'A' lies inside no_go_zones[0]"), std::string::npos) << r.body;
  square["features"][0]["geometry"]["coordinates"][0] = {
      {12.4002, 55.7}, {12.4003, 55.7}, {12.4003, 55.7001}, {12.4002, 55.7001}, {12.4002, 55.7}};
  r = as(operator_, http::verb::put, base + "/zones", square.dump());
  ASSERT_EQ(r.status, 200u) << r.body;
  got = json::parse(as(viewer_, http::verb::get, base + "/zones").body);
  ASSERT_EQ(got["features"].size(), 1u);
  EXPECT_EQ(got["features"][0]["properties"]["kind"], "other");

  r = as(operator_, http::verb::put, base, R"({"time_zone": "Mars/Olympus_Mons"})");
  EXPECT_EQ(r.status, 400u) << r.body;
  EXPECT_EQ(json::parse(r.body)["field"], "time_zone");
  r = as(operator_, http::verb::put, base, R"({"time_zone": "UTC", "datum": {"lat_deg": 91}})");
  EXPECT_EQ(json::parse(r.body)["field"], "datum.lat_deg") << r.body;
  r = as(operator_, http::verb::put, base, R"({"time_zone": "UTC"})");
  ASSERT_EQ(r.status, 200u) << r.body;
  EXPECT_EQ(json::parse(r.body)["time_zone"], "UTC");

  ASSERT_EQ(as(operator_, http::verb::delete_, base + "/rings/A").status, 200u);
  EXPECT_EQ(as(operator_, http::verb::delete_, base + "/rings/A").status, 404u);
  EXPECT_EQ(as(viewer_, http::verb::delete_, base).status, 403u);
  ASSERT_EQ(as(operator_, http::verb::delete_, base).status, 200u);
  EXPECT_EQ(as(viewer_, http::verb::get, base).status, 404u);

  // The robot's own site stays: it works on it.
  const std::string own = "/api/v1/sites/" + std::to_string(robot_site_id());
  r = as(operator_, http::verb::delete_, own);
  EXPECT_EQ(r.status, 409u) << r.body;
  EXPECT_EQ(as(operator_, http::verb::put, own, R"({"time_zone": "UTC"})").status, 409u);
}

TEST_F(SiteRoutes, BadBodiesAreRefusedNamingWhereAndChangeNothing) {
  const std::string base = "/api/v1/sites/" + std::to_string(robot_site_id());
  const auto before = live_site();
  auto zone = [](json coordinates, json properties) {
    return json{{"type", "FeatureCollection"},
                {"features",
                 {{{"type", "Feature"},
                   {"properties", properties},
                   {"geometry", {{"type", "Polygon"}, {"coordinates", coordinates}}}}}}}
        .dump();
  };
  const json open_ring = {{{9.58, 56.2}, {9.5801, 56.2}, {9.5801, 56.2001}}};
  const json closed = {{{9.58, 56.2}, {9.5801, 56.2}, {9.5801, 56.2001}, {9.58, 56.2}}};
  const json far_east = {{{9.58, 56.2}, {200.0, 56.2}, {9.5801, 56.2001}, {9.58, 56.2}}};
  const std::vector<std::pair<std::string, std::string>> cases = {
      {zone(open_ring, json::object()), "features[0].geometry.coordinates"},
      {zone(far_east, json::object()), "features[0].geometry.coordinates[0][1]"},
      {zone(closed, {{"kind", "lake"}}), "features[0].properties.kind"},
      {zone(closed, {{"colour", "red"}}), "features[0].properties.colour"},
      {R"({"type": "Feature"})", "type"},
  };
  for (const auto& [body, field] : cases) {
    const auto r = as(operator_, http::verb::put, base + "/zones", body);
    EXPECT_EQ(r.status, 400u) << body << " -> " << r.body;
    EXPECT_EQ(json::parse(r.body).value("field", ""), field) << r.body;
  }
  for (const auto& [body, field] : std::vector<std::pair<std::string, std::string>>{
           {R"({"x_m": 1, "y_m": 1, "lat_deg": 56})", "lat_deg"},
           {R"({"x_m": 1})", "x_m"},
           {R"({"x_m": 1, "y_m": "north"})", "y_m"},
           {R"({"x_m": 1, "y_m": 1, "depth_m": 2})", "depth_m"}}) {
    const auto r = as(operator_, http::verb::put, base + "/rings/Z", body);
    EXPECT_EQ(r.status, 400u) << body << " -> " << r.body;
    EXPECT_EQ(json::parse(r.body).value("field", ""), field) << r.body;
  }
  // The loop's own checks: a collar too wide, a ring a kilometre away.
  auto r = as(operator_, http::verb::put, base + "/rings/Z",
              R"({"x_m": 1, "y_m": 1, "inner_diameter_m": 3})");
  EXPECT_EQ(r.status, 409u) << r.body;
  EXPECT_NE(r.body.find("inner_diameter_m"), std::string::npos) << r.body;
  // The demo site has a boundary: a ring a kilometre off lies outside it
  // (without a boundary the costmap's max_side_m refuses it).
  r = as(operator_, http::verb::put, base + "/rings/Z", R"({"x_m": 1000, "y_m": 1})");
  EXPECT_EQ(r.status, 409u) << r.body;
  EXPECT_NE(r.body.find("rings[6]: ring 'Z' lies outside the site's boundary"), std::string::npos)
      << r.body;
  EXPECT_EQ(as(viewer_, http::verb::put, base + "/rings/Z", R"({"x_m": 1, "y_m": 1})").status,
            403u);
  EXPECT_EQ(live_site(), before);
}

TEST_F(SiteRoutes, TheRobotsSiteIsNotEditedUnderAPathItFollows) {
  const std::string base = "/api/v1/sites/" + std::to_string(robot_site_id());
  auto r = as(operator_, http::verb::post, "/api/v1/robot/navigate", R"({"ring": "R6"})");
  ASSERT_TRUE(r.status == 200u || r.status == 202u) << r.body;
  r = as(operator_, http::verb::put, base + "/rings/N2", R"({"x_m": 1, "y_m": 6})");
  EXPECT_EQ(r.status, 409u) << r.body;
  EXPECT_NE(r.body.find("navigating"), std::string::npos) << r.body;
  EXPECT_EQ(ring_named(live_site(), "N2"), nullptr);
  ASSERT_EQ(as(operator_, http::verb::post, "/api/v1/robot/navigate/cancel").status, 200u);
  for (int i = 0; i < 100 && r.status != 200u; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    r = as(operator_, http::verb::put, base + "/rings/N2", R"({"x_m": 1, "y_m": 6})");
  }
  EXPECT_EQ(r.status, 200u) << r.body;
}

}  // namespace
}  // namespace we::server
