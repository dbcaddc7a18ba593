#pragma once
// The generated 100 m wetland (robot/sim/site_generator) as a site file, for
// the tests and benchmarks that run the whole server on the large map.
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>

#include "robot/sim/site_generator.hpp"

namespace we::test {

// The 100 m wetland as the robot's site, written out as a site file.
inline std::filesystem::path write_wetland_site(const std::filesystem::path& dir) {
  const auto site = we::sim::generate_wetland_site({});
  YAML::Emitter y;
  y << YAML::BeginMap << YAML::Key << "name" << YAML::Value << site.name;
  y << YAML::Key << "datum" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key << "lat_deg"
    << YAML::Value << site.datum.lat_deg << YAML::Key << "lon_deg" << YAML::Value
    << site.datum.lon_deg << YAML::Key << "alt_m" << YAML::Value << site.datum.alt_m
    << YAML::EndMap;
  y << YAML::Key << "start_pose" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key
    << "x_m" << YAML::Value << site.start_pose.x << YAML::Key << "y_m" << YAML::Value
    << site.start_pose.y << YAML::Key << "yaw_rad" << YAML::Value << site.start_pose.yaw
    << YAML::EndMap;
  y << YAML::Key << "rings" << YAML::Value << YAML::BeginSeq;
  for (const auto& r : site.rings) {
    y << YAML::Flow << YAML::BeginMap << YAML::Key << "name" << YAML::Value << r.name << YAML::Key
      << "x_m" << YAML::Value << r.p_map.x() << YAML::Key << "y_m" << YAML::Value << r.p_map.y()
      << YAML::EndMap;
  }
  y << YAML::EndSeq << YAML::Key << "no_go_zones" << YAML::Value << YAML::BeginSeq;
  for (const auto& z : site.no_go_zones) {
    y << YAML::BeginMap << YAML::Key << "name" << YAML::Value << z.name << YAML::Key << "kind"
      << YAML::Value << std::string(we::site::to_string(z.kind)) << YAML::Key << "polygon_m"
      << YAML::Value << YAML::Flow << YAML::BeginSeq;
    for (const auto& v : z.polygon)
      y << YAML::Flow << YAML::BeginSeq << v.x() << v.y() << YAML::EndSeq;
    y << YAML::EndSeq << YAML::EndMap;
  }
  y << YAML::EndSeq << YAML::EndMap;
  const auto file = dir / "wetland.yaml";
  std::ofstream(file) << y.c_str();
  return file;
}

}  // namespace we::test
