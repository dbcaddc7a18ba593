configure_file(version.hpp.in "${CMAKE_BINARY_DIR}/generated/server/version.hpp" @ONLY)

add_subdirectory(api)
add_subdirectory(http)

# The app: the configuration file mapped onto every part's settings, and the
# wiring of the robot, the twin and the database to the HTTP side and the API.
# The command line is cli/.
we_library(we_server
  SOURCES app.cpp app_config.cpp
  PUBLIC we_http we_api we_runtime we_config we_db we_sim
  PRIVATE spdlog::spdlog)
target_include_directories(we_server PUBLIC "${CMAKE_BINARY_DIR}/generated")
