#pragma once

#include <span>
#include <string>
#include <string_view>

#include "server/api/access.hpp"
#include "server/api/beast.hpp"

namespace we::server {

/// One route of the API: a path template and its methods. The table
/// (routes()) is what the server serves: a request under /api/ (and
/// /healthz, /metrics) that matches no route is 404 before any handler
/// runs, one whose method the route lacks is 405 with the route's Allow,
/// and the route says who may call it. docs/openapi.yaml documents exactly
/// this table (tests/integration/openapi_test.cpp holds the two together).
struct Route {
  /// Segments in braces are parameters: {id} matches a positive decimal
  /// number, any other name one non-empty segment.
  std::string_view path;
  /// As the Allow header names them; GET implies HEAD.
  std::string_view methods;
  Access read = Access::kViewer;      ///< for GET and HEAD
  Access change = Access::kOperator;  ///< for every other method
};

std::span<const Route> routes();

/// The route a path matches (null: none) and whether it has `method`.
struct RouteMatch {
  const Route* route = nullptr;
  bool method_allowed = false;
  /// No route, but this one would match were its {id}s numbers.
  const Route* near = nullptr;
};
RouteMatch match_route(http::verb method, std::string_view path);

/// Whether the table speaks for `path`: the API, /healthz and /metrics (the
/// rest is the dashboard's files).
bool is_api_path(std::string_view path);

/// The methods of a route's Allow header, HEAD added after GET.
std::string allow_header(const Route& route);

}  // namespace we::server
