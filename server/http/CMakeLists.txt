# The HTTP and WebSocket side: the listener, the sessions (HTTP/1.1 and the
# WebSocket protocol v1), plain TCP or TLS. A request goes to the API
# (server/api) to be answered; the robot is reached only through the
# RobotHandle the API's context holds.
we_library(we_http
  SOURCES server.cpp http_session.cpp websocket_session.cpp flex_stream.cpp
  PUBLIC we_api
  PRIVATE spdlog::spdlog OpenSSL::SSL)
