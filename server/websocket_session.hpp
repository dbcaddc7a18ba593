#pragma once

#include <deque>
#include <memory>
#include <string>

#include "server/beast.hpp"
#include "server/server_context.hpp"

namespace we::server {

/// One WebSocket client of /api/v1/ws. Writes are queued on the session's
/// strand; past ws_queue_limit the oldest waiting telemetry is dropped, so a
/// slow client loses old telemetry and never grows memory or blocks others.
class WebSocketSession : public std::enable_shared_from_this<WebSocketSession> {
 public:
  WebSocketSession(tcp::socket&& socket, ServerContext& ctx);
  ~WebSocketSession();

  void run(Request req);
  /// Thread-safe: queues `message` for this client.
  void send(std::shared_ptr<const std::string> message);
  /// Thread-safe: sends a close frame.
  void close();

 private:
  void on_accept(beast::error_code ec);
  void do_read();
  void on_read(beast::error_code ec, std::size_t bytes);
  void on_send(std::shared_ptr<const std::string> message);
  void on_write(beast::error_code ec, std::size_t bytes);

  websocket::stream<beast::tcp_stream> ws_;
  beast::flat_buffer buffer_;
  std::deque<std::shared_ptr<const std::string>> queue_;
  ServerContext& ctx_;
  bool accepted_ = false;
  bool closing_ = false;
};

}  // namespace we::server
