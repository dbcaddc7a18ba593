#pragma once

#include <deque>
#include <memory>
#include <string>

#include "server/access.hpp"
#include "server/beast.hpp"
#include "server/server_context.hpp"

namespace we::server {

/// One WebSocket client of /api/v1/ws. Writes go out one at a time on the
/// session's strand. Telemetry is conflated: only the newest waiting frame
/// is kept, so a slow phone gets the latest state and never a backlog.
/// Everything else (hello, events, replies) is reliable: kept in order and
/// never dropped; a client that lets ws_queue_limit of them pile up is
/// closed with 1008 (policy violation, "too slow") rather than grow memory.
///
/// A client authenticates by the upgrade (the login cookie or a Bearer
/// header: `caller` has a user) or else by its first message,
/// {"type": "auth", "token": T}, within kAuthTimeout; until then it gets
/// nothing but {"type": "auth_required"}, and a wrong token or any other
/// message closes it with 1008. A session whose token expires or is revoked
/// is closed with 1008 ("token revoked", "session expired").
class WebSocketSession : public std::enable_shared_from_this<WebSocketSession> {
 public:
  static constexpr std::chrono::seconds kAuthTimeout{10};
  WebSocketSession(tcp::socket&& socket, ServerContext& ctx, Caller caller, std::string token);
  ~WebSocketSession();

  void run(Request req);
  /// Thread-safe: queues a telemetry frame, replacing one still waiting.
  void send_telemetry(std::shared_ptr<const std::string> message);
  /// Thread-safe: queues a message that must arrive (in order).
  void send_reliable(std::shared_ptr<const std::string> message);
  /// Thread-safe: sends a close frame.
  void close();
  /// Thread-safe: closes the session with 1008 "token revoked" when it runs
  /// on token `token_id` (or, token_id 0, on any token of `user_id`).
  void close_if_revoked(std::int64_t token_id, std::int64_t user_id);

 private:
  void on_accept(beast::error_code ec);
  /// Joins the hub and says hello: the client is who_ from now on.
  void admit();
  void close_with(websocket::close_code code, const std::string& reason);
  /// Closes a session whose token expired or was revoked (checked as
  /// telemetry goes out, at most every few seconds).
  void check_token();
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
  Caller caller_;      ///< who_ is set once, before the session joins the hub
  std::string token_;  ///< re-checked now and then (a revocation from another process)
  net::steady_timer auth_timer_;
  std::chrono::steady_clock::time_point next_check_{};
  std::chrono::steady_clock::time_point next_lookup_{};
  bool accepted_ = false;
  bool closing_ = false;
};

}  // namespace we::server
