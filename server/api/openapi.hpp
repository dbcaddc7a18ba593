#pragma once

#include <string>
#include <string_view>

namespace we::server {

/// docs/openapi.yaml as built into the binary.
std::string_view openapi_yaml();

/// GET /api/v1/openapi.json's body: the OpenAPI 3.1 document as JSON, its
/// info.version the server's. Converted once; throws std::runtime_error
/// when the built-in YAML does not parse (a build defect).
const std::string& openapi_json(std::string_view version);

}  // namespace we::server
