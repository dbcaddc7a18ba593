configure_file(version.hpp.in "${CMAKE_BINARY_DIR}/generated/server/version.hpp" @ONLY)
# The OpenAPI document is built into the binary (GET /api/v1/openapi.json);
# an edit of it re-runs the configure step. It must not hold "@NAME@".
set(WE_OPENAPI_YAML "${PROJECT_SOURCE_DIR}/docs/openapi.yaml")
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${WE_OPENAPI_YAML}")
file(READ "${WE_OPENAPI_YAML}" WE_OPENAPI_TEXT)
configure_file(openapi_text.cpp.in "${CMAKE_BINARY_DIR}/generated/server/openapi_text.cpp" @ONLY)

# The server: HTTP and WebSocket, the API's handlers, the app that wires
# the robot, the twin and the database to them. The command line is cli/.
we_library(we_server
  SOURCES app.cpp app_config.cpp server.cpp http_session.cpp websocket_session.cpp telemetry_hub.cpp
          router.cpp static_files.cpp json_codec.cpp plan_handler.cpp history_handler.cpp
          mission_handler.cpp schedule_service.cpp schedule_handler.cpp site_handler.cpp
          credentials.cpp login_throttle.cpp auth_service.cpp access.cpp auth_handler.cpp
          metrics.cpp command_route.cpp costmap_png.cpp routes.cpp flex_stream.cpp
          openapi.cpp yaml_json.cpp "${CMAKE_BINARY_DIR}/generated/server/openapi_text.cpp"
  PUBLIC we_runtime we_config we_db we_sim
  PRIVATE Boost::system Boost::headers nlohmann_json::nlohmann_json spdlog::spdlog
          we_dep_sodium PNG::PNG OpenSSL::SSL)
target_include_directories(we_server PUBLIC "${CMAKE_BINARY_DIR}/generated")
