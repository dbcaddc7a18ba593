# The OpenAPI document is built into the binary (GET /api/v1/openapi.json);
# an edit of it re-runs the configure step. It must not hold "@NAME@".
set(WE_OPENAPI_YAML "${PROJECT_SOURCE_DIR}/docs/openapi.yaml")
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${WE_OPENAPI_YAML}")
file(READ "${WE_OPENAPI_YAML}" WE_OPENAPI_TEXT)
configure_file(openapi_text.cpp.in "${CMAKE_BINARY_DIR}/generated/server/api/openapi_text.cpp"
               @ONLY)

# The API: what a request means. The route table, access rules, handlers,
# codecs, the services behind them (logins, stored missions and schedules),
# the WebSocket hub's channels and /metrics. It knows requests and replies
# (Beast's message types) but no socket: the HTTP side (server/http) calls it.
we_library(we_api
  SOURCES server_params.cpp router.cpp routes.cpp access.cpp static_files.cpp json_codec.cpp
          plan_handler.cpp history_handler.cpp mission_handler.cpp schedule_service.cpp
          schedule_handler.cpp site_handler.cpp credentials.cpp login_throttle.cpp
          auth_service.cpp auth_handler.cpp metrics.cpp command_route.cpp costmap_png.cpp
          telemetry_hub.cpp openapi.cpp yaml_json.cpp
          "${CMAKE_BINARY_DIR}/generated/server/api/openapi_text.cpp"
  PUBLIC we_runtime we_db Boost::system Boost::headers nlohmann_json::nlohmann_json yaml-cpp
  PRIVATE spdlog::spdlog we_dep_sodium PNG::PNG)
