#pragma once

#include <filesystem>

#include "robot/config/site_config.hpp"
#include "robot/config/yaml_reader.hpp"
#include "robot/mapping/costmap.hpp"
#include "robot/planning/hybrid_a_star.hpp"
#include "robot/planning/smoother.hpp"
#include "robot/planning/staging.hpp"
#include "robot/runtime/robot.hpp"
#include "robot/sim/twin.hpp"
#include "robot/site/site.hpp"

namespace we::config {

/// `robot.footprint` and the `planning:` section.
struct PlanningConfig {
  mapping::Footprint footprint;
  mapping::CostmapParams costmap;
  planning::HybridAStarParams hybrid;
  planning::SmootherParams smoother;
  planning::StagingParams staging;
};

/// The robot-side sections of config/wetexplorer.yaml.
struct RobotConfig {
  PlanningConfig planning;
  runtime::RobotParams robot;
  bool simulate = true;  ///< run against the digital twin (no hardware drivers yet)
  sim::TwinParams twin;
  std::filesystem::path site_file;  ///< absolute, resolved against the config file's folder
};

/// Reads `robot:`, `sim:`, `planning:` and `site_file` from the root. `config_dir` resolves
/// a relative site_file. Errors go into `reader`.
RobotConfig read_robot_config(const YAML::Node& root, const std::filesystem::path& config_dir,
                              YamlReader& reader);

}  // namespace we::config
