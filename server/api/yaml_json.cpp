#include "server/api/yaml_json.hpp"

#include <regex>

namespace we::server {

// yaml-cpp has no JSON emitter. Plain scalars are resolved by the YAML 1.2
// core schema (null, booleans, integers, floats; infinities and NaN, which
// JSON lacks, stay strings); quoted ones are strings.
nlohmann::json yaml_to_json(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Map: {
      nlohmann::json out = nlohmann::json::object();
      for (const auto& kv : node) out[kv.first.as<std::string>()] = yaml_to_json(kv.second);
      return out;
    }
    case YAML::NodeType::Sequence: {
      nlohmann::json out = nlohmann::json::array();
      for (const auto& item : node) out.push_back(yaml_to_json(item));
      return out;
    }
    case YAML::NodeType::Scalar: {
      const std::string& v = node.Scalar();
      if (node.Tag() == "!") return v;  // quoted
      static const std::regex kNull("~|null|Null|NULL");
      static const std::regex kInt("[-+]?[0-9]+");
      static const std::regex kFloat(R"([-+]?(\.[0-9]+|[0-9]+(\.[0-9]*)?)([eE][-+]?[0-9]+)?)");
      if (v.empty() || std::regex_match(v, kNull)) return nullptr;
      if (v == "true" || v == "True" || v == "TRUE") return true;
      if (v == "false" || v == "False" || v == "FALSE") return false;
      if (std::regex_match(v, kInt)) {
        try {
          return std::stoll(v);
        } catch (const std::out_of_range&) {
          return v;
        }
      }
      if (std::regex_match(v, kFloat)) return std::stod(v);
      return v;
    }
    default:
      return nullptr;
  }
}

}  // namespace we::server
