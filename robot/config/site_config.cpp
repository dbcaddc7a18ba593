#include "robot/config/site_config.hpp"

#include <algorithm>
#include <cmath>

#include "robot/geometry/geodesy.hpp"
#include "robot/mission/schedule.hpp"

namespace we::config {

using geometry::Vec2;

namespace {

// `polygon_m` of the map `n` at `path`: a list of [x, y] vertices [m].
void read_polygon(YamlReader& r, const YAML::Node& n, const std::string& path,
                  geometry::Polygon& out) {
  const YAML::Node poly = n["polygon_m"];
  if (!is_sequence(poly)) {
    r.add(path + ".polygon_m", "expected a list of [x, y] vertices", poly.IsDefined() ? poly : n);
    return;
  }
  for (std::size_t v = 0; v < poly.size(); ++v) {
    std::vector<double> xy;
    if (read_vec(r, poly[v], path + ".polygon_m[" + std::to_string(v) + "]", 2, xy))
      out.emplace_back(xy[0], xy[1]);
  }
}

// The site file's twin-only `sim:` section (site::SimWorld).
void read_sim_world(YamlReader& r, const YAML::Node& n, site::SimWorld& out) {
  if (!r.expect_map(n, "sim") || !n.IsDefined()) return;
  r.expect_keys(n, "sim", {"slope", "obstacles", "ground"});
  const YAML::Node slope = n["slope"];
  if (r.expect_map(slope, "sim.slope"))
    r.read_fields(slope, "sim.slope",
                  {{"east_m_per_m", &out.slope_east}, {"north_m_per_m", &out.slope_north}});
  const YAML::Node obstacles = n["obstacles"];
  if (obstacles.IsDefined() && !is_sequence(obstacles))
    r.add("sim.obstacles", "expected a list", obstacles);
  for (std::size_t i = 0; is_sequence(obstacles) && i < obstacles.size(); ++i) {
    const YAML::Node o = obstacles[i];
    const std::string p = "sim.obstacles[" + std::to_string(i) + "]";
    if (!r.expect_map(o, p)) continue;
    site::Obstacle ob;
    std::string kind = "vegetation";
    r.read_fields(o, p,
                  {{"name", &ob.name},
                   {"kind", &kind},
                   {"x_m", &ob.p_map.x()},
                   {"y_m", &ob.p_map.y()},
                   {"radius_m", &ob.radius_m},
                   {"height_m", &ob.height_m}});
    if (auto k = site::obstacle_kind_from_string(kind)) {
      ob.kind = *k;
    } else {
      r.add(p + ".kind", "expected vegetation or post (got '" + kind + "')", o["kind"]);
    }
    if (!o["x_m"].IsDefined() || !o["y_m"].IsDefined()) r.add(p, "needs x_m and y_m", o);
    out.obstacles.push_back(ob);
  }
  const YAML::Node ground = n["ground"];
  if (ground.IsDefined() && !is_sequence(ground)) r.add("sim.ground", "expected a list", ground);
  for (std::size_t i = 0; is_sequence(ground) && i < ground.size(); ++i) {
    const YAML::Node g = ground[i];
    const std::string p = "sim.ground[" + std::to_string(i) + "]";
    if (!r.expect_map(g, p)) continue;
    site::GroundZone z;
    std::string kind = "soft";
    r.read_fields(g, p,
                  {{"name", &z.name},
                   {"kind", &kind},
                   {"slip_factor", &z.slip_factor},
                   {"sinkage_m", &z.sinkage_m}},
                  {"polygon_m"});
    if (auto k = site::ground_kind_from_string(kind)) {
      z.kind = *k;
    } else {
      r.add(p + ".kind", "expected soft or water (got '" + kind + "')", g["kind"]);
    }
    read_polygon(r, g, p, z.polygon);
    out.ground.push_back(z);
  }
}

}  // namespace

site::Site read_site(const YAML::Node& root, const std::string& source) {
  YamlReader r(source);
  site::Site s;
  if (!is_map(root)) {
    r.add("(root)", "a site file must be a map with name, datum, rings, no_go_zones");
    r.throw_if_errors();
  }
  r.expect_keys(
      root, "",
      {"name", "datum", "time_zone", "start_pose", "rings", "no_go_zones", "demo_route_m", "sim"});
  r.get(root, "name", "", s.name);
  r.get(root, "time_zone", "", s.time_zone);
  if (!mission::is_known_time_zone(s.time_zone))
    r.add("time_zone",
          "must be an IANA time zone the system tzdata knows, e.g. Europe/Copenhagen (got '" +
              s.time_zone + "')");

  const YAML::Node d = root["datum"];
  bool datum_ok = false;
  if (!d.IsDefined()) {
    r.add("datum", "is required (lat_deg, lon_deg, alt_m of the map origin)");
  } else if (r.expect_map(d, "datum")) {
    r.expect_keys(d, "datum", {"lat_deg", "lon_deg", "alt_m"});
    const bool has_lat = r.get(d, "lat_deg", "datum", s.datum.lat_deg);
    const bool has_lon = r.get(d, "lon_deg", "datum", s.datum.lon_deg);
    r.get(d, "alt_m", "datum", s.datum.alt_m);
    if (!has_lat || !has_lon) r.add("datum", "needs lat_deg and lon_deg", d);
    datum_ok =
        has_lat && has_lon && std::abs(s.datum.lat_deg) <= 90 && std::abs(s.datum.lon_deg) <= 180;
  }
  std::optional<geometry::LocalTangentPlane> ltp;
  if (datum_ok) ltp.emplace(s.datum);

  const YAML::Node sp = root["start_pose"];
  if (r.expect_map(sp, "start_pose")) {
    r.expect_keys(sp, "start_pose", {"x_m", "y_m", "yaw_rad"});
    r.get(sp, "x_m", "start_pose", s.start_pose.x);
    r.get(sp, "y_m", "start_pose", s.start_pose.y);
    r.get(sp, "yaw_rad", "start_pose", s.start_pose.yaw);
  }

  const YAML::Node rings = root["rings"];
  if (rings.IsDefined() && !is_sequence(rings)) r.add("rings", "expected a list", rings);
  for (std::size_t i = 0; is_sequence(rings) && i < rings.size(); ++i) {
    const YAML::Node n = rings[i];
    const std::string p = "rings[" + std::to_string(i) + "]";
    if (!r.expect_map(n, p)) continue;
    r.expect_keys(n, p,
                  {"name", "x_m", "y_m", "lat_deg", "lon_deg", "collar_height_m",
                   "inner_diameter_m", "tilt_rad", "sim_flux"});
    site::Ring ring;
    r.get(n, "name", p, ring.name);
    const bool metric = n["x_m"].IsDefined() || n["y_m"].IsDefined();
    const bool geo = n["lat_deg"].IsDefined() || n["lon_deg"].IsDefined();
    if (metric == geo) {
      r.add(p, "give the position either as x_m/y_m or as lat_deg/lon_deg", n);
    } else if (metric) {
      if (!r.get(n, "x_m", p, ring.p_map.x()) || !r.get(n, "y_m", p, ring.p_map.y()))
        r.add(p, "needs x_m and y_m", n);
    } else {
      geometry::Wgs84 g;
      g.alt_m = s.datum.alt_m;
      if (!r.get(n, "lat_deg", p, g.lat_deg) || !r.get(n, "lon_deg", p, g.lon_deg)) {
        r.add(p, "needs lat_deg and lon_deg", n);
      } else if (ltp) {
        const auto p_map = ltp->to_map(g);
        ring.p_map = Vec2(p_map.x(), p_map.y());
      }
    }
    r.get(n, "collar_height_m", p, ring.collar_height_m);
    r.get(n, "inner_diameter_m", p, ring.inner_diameter_m);
    r.get(n, "tilt_rad", p, ring.tilt_rad);
    const YAML::Node sf = n["sim_flux"];
    if (r.expect_map(sf, p + ".sim_flux")) {
      r.expect_keys(sf, p + ".sim_flux", {"co2_umol_m2_s", "ch4_nmol_m2_s", "n2o_nmol_m2_s"});
      r.get(sf, "co2_umol_m2_s", p + ".sim_flux", ring.sim_flux_co2);
      r.get(sf, "ch4_nmol_m2_s", p + ".sim_flux", ring.sim_flux_ch4);
      r.get(sf, "n2o_nmol_m2_s", p + ".sim_flux", ring.sim_flux_n2o);
    }
    s.rings.push_back(ring);
  }

  const YAML::Node zones = root["no_go_zones"];
  if (zones.IsDefined() && !is_sequence(zones)) r.add("no_go_zones", "expected a list", zones);
  for (std::size_t i = 0; is_sequence(zones) && i < zones.size(); ++i) {
    const YAML::Node n = zones[i];
    const std::string p = "no_go_zones[" + std::to_string(i) + "]";
    if (!r.expect_map(n, p)) continue;
    r.expect_keys(n, p, {"name", "kind", "polygon_m"});
    site::NoGoZone z;
    r.get(n, "name", p, z.name);
    std::string kind;
    if (r.get(n, "kind", p, kind)) {
      if (auto k = site::no_go_kind_from_string(kind)) {
        z.kind = *k;
      } else {
        r.add(p + ".kind",
              "expected vegetation, pond, collar, boundary or other (got '" + kind + "')",
              n["kind"]);
      }
    }
    read_polygon(r, n, p, z.polygon);
    s.no_go_zones.push_back(z);
  }

  read_sim_world(r, root["sim"], s.sim);

  const YAML::Node route = root["demo_route_m"];
  if (route.IsDefined() && !is_sequence(route))
    r.add("demo_route_m", "expected a list of [x, y] waypoints", route);
  for (std::size_t v = 0; is_sequence(route) && v < route.size(); ++v) {
    std::vector<double> xy;
    if (read_vec(r, route[v], "demo_route_m[" + std::to_string(v) + "]", 2, xy))
      s.demo_route.emplace_back(xy[0], xy[1]);
  }

  if (r.ok()) r.add_validation(root, "", s.validate());
  r.throw_if_errors();
  return s;
}

site::Site load_site_file(const std::filesystem::path& file) {
  return read_site(load_yaml_file(file), file.string());
}

std::vector<sim::FaultSpec> read_faults(const YAML::Node& root, const std::string& source) {
  YamlReader r(source);
  std::vector<sim::FaultSpec> faults;
  if (!is_map(root)) {
    r.add("", "expected a map with a 'faults:' list");
  } else {
    r.expect_keys(root, "", {"faults"});
    const YAML::Node list = root["faults"];
    if (!is_sequence(list)) r.add("faults", "expected a list of faults", list);
    for (std::size_t i = 0; is_sequence(list) && i < list.size(); ++i) {
      const std::string p = "faults[" + std::to_string(i) + "]";
      const YAML::Node f = list[i];
      if (!r.expect_map(f, p) || !is_map(f)) continue;
      sim::FaultSpec spec;
      std::string kind;
      r.read_fields(f, p,
                    {{"kind", &kind},
                     {"phase", &spec.phase},
                     {"occurrence", &spec.occurrence},
                     {"at_s", &spec.at_s},
                     {"duration_s", &spec.duration_s},
                     {"slip", &spec.slip}});
      if (const auto k = sim::fault_kind_from_string(kind)) {
        spec.kind = *k;
      } else {
        r.add(p + ".kind",
              "must be one of gnss_outage, rtk_float, imu_freeze, slip_patch, lift_stall, "
              "analyzer_silent, camera_blackout, disk_full (got '" +
                  kind + "')",
              f["kind"]);
      }
      r.add_validation(f, p, spec.validate());
      faults.push_back(spec);
    }
  }
  r.throw_if_errors();
  return faults;
}

std::vector<sim::FaultSpec> load_fault_file(const std::filesystem::path& file) {
  return read_faults(load_yaml_file(file), file.string());
}

}  // namespace we::config
