#pragma once
// The configuration every twin benchmark runs on: config/wetexplorer.yaml
// (from $WETEXPLORER_SOURCE_DIR, else the working directory) with the
// outdoor profile, and its demo site.
#include <cstdlib>
#include <filesystem>

#include "robot/config/robot_config.hpp"

namespace we::bench {

struct Setup {
  config::RobotConfig cfg;
  site::Site site;
};

inline const Setup& setup() {
  static const Setup s = [] {
    const char* src = std::getenv("WETEXPLORER_SOURCE_DIR");
    const std::filesystem::path root = src ? src : ".";
    const auto file = root / "config/wetexplorer.yaml";
    auto yaml = config::load_yaml_file(file);
    yaml["sim"]["profile"] = "outdoor";
    config::YamlReader r(file.string());
    Setup out;
    out.cfg = config::read_robot_config(yaml, file.parent_path(), r);
    r.throw_if_errors();
    out.site = config::load_site_file(out.cfg.site_file);
    return out;
  }();
  return s;
}

/// The staging pose at the site's first ring: the chamber 0.45 m short of
/// the ring, facing it, where the target camera looks at the collar.
inline geometry::Pose2 staging_pose() {
  const auto& ring = setup().site.rings.front();
  return {ring.p_map.x() - 1.05, ring.p_map.y(), 0.0};
}

}  // namespace we::bench
