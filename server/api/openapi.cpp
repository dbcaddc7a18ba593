#include "server/api/openapi.hpp"

#include <mutex>
#include <stdexcept>

#include "server/api/yaml_json.hpp"

namespace we::server {

const std::string& openapi_json(std::string_view version) {
  static std::once_flag once;
  static std::string json;
  std::call_once(once, [version] {
    try {
      auto doc = yaml_to_json(YAML::Load(std::string(openapi_yaml())));
      doc["info"]["version"] = std::string(version);
      json = doc.dump();
    } catch (const YAML::Exception& e) {
      throw std::runtime_error(std::string("docs/openapi.yaml does not parse: ") + e.what());
    }
  });
  return json;
}

}  // namespace we::server
