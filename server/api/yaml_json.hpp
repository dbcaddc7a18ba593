#pragma once

#include <yaml-cpp/yaml.h>

#include <nlohmann/json.hpp>

namespace we::server {

/// A YAML document as JSON: maps (keys as strings), sequences, and scalars
/// by the YAML 1.2 core schema (quoted ones always strings).
nlohmann::json yaml_to_json(const YAML::Node& node);

}  // namespace we::server
