#pragma once

#include <deque>
#include <memory>
#include <string>

#include "server/beast.hpp"
#include "server/server_context.hpp"

namespace we::server {

/// One WebSocket client of /api/v1/ws. Writes go out one at a time on the
/// session's strand. Telemetry is conflated: only the newest waiting frame
/// is kept, so a slow phone gets the latest state and never a backlog.
/// Everything else (hello, events, replies) is reliable: kept in order and
/// never dropped; a client that lets ws_queue_limit of them pile up is
/// closed with 1008 (policy violation, "too slow") rather than grow memory.
class WebSocketSession : public std::enable_shared_from_this<WebSocketSession> {
 public:
  WebSocketSession(tcp::socket&& socket, ServerContext& ctx);
  ~WebSocketSession();

  void run(Request req);
  /// Thread-safe: queues a telemetry frame, replacing one still waiting.
  void send_telemetry(std::shared_ptr<const std::string> message);
  /// Thread-safe: queues a message that must arrive (in order).
  void send_reliable(std::shared_ptr<const std::string> message);
  /// Thread-safe: sends a close frame.
  void close();

 private:
  void on_accept(beast::error_code ec);
  void do_read();
  void on_read(beast::error_code ec, std::size_t bytes);
  void queue_reliable(std::shared_ptr<const std::string> message);
  void queue_telemetry(std::shared_ptr<const std::string> message);
  void write_next();
  void on_write(beast::error_code ec, std::size_t bytes);

  websocket::stream<beast::tcp_stream> ws_;
  beast::flat_buffer buffer_;
  std::deque<std::shared_ptr<const std::string>> reliable_;
  std::shared_ptr<const std::string> telemetry_;  ///< the newest not yet written
  std::shared_ptr<const std::string> writing_;    ///< kept alive while it is written
  ServerContext& ctx_;
  ConnectionSlot slot_{ctx_};
  bool accepted_ = false;
  bool closing_ = false;
};

}  // namespace we::server
