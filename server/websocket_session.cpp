#include "server/websocket_session.hpp"

#include <spdlog/spdlog.h>

#include <nlohmann/json.hpp>

#include "server/json_codec.hpp"

namespace we::server {

WebSocketSession::WebSocketSession(tcp::socket&& socket, ServerContext& ctx, Caller caller,
                                   std::string token)
    : ws_(std::move(socket)),
      ctx_(ctx),
      caller_(std::move(caller)),
      token_(std::move(token)),
      auth_timer_(ws_.get_executor()) {}

WebSocketSession::~WebSocketSession() { ctx_.hub.leave(this); }

void WebSocketSession::run(Request req) {
  ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
  ws_.set_option(websocket::stream_base::decorator(
      [](websocket::response_type& res) { res.set(http::field::server, "wetexplorer"); }));
  // Client messages are small commands; refuse anything large.
  ws_.read_message_max(64 * 1024);
  ws_.async_accept(req,
                   beast::bind_front_handler(&WebSocketSession::on_accept, shared_from_this()));
}

void WebSocketSession::on_accept(beast::error_code ec) {
  if (ec) {
    spdlog::debug("websocket accept: {}", ec.message());
    return;
  }
  accepted_ = true;
  if (caller_.who) {
    admit();
  } else {
    const nlohmann::json ask{{"type", "auth_required"},
                             {"timeout_s", kAuthTimeout.count()},
                             {"message", "send {\"type\": \"auth\", \"token\": TOKEN} first"}};
    queue_reliable(std::make_shared<const std::string>(ask.dump()));
    auth_timer_.expires_after(kAuthTimeout);
    auth_timer_.async_wait([self = shared_from_this()](beast::error_code ec) {
      if (ec || self->caller_.who) return;
      self->close_with(websocket::close_code::policy_error, "no auth message");
    });
  }
  do_read();
}

void WebSocketSession::admit() {
  auth_timer_.cancel();
  ctx_.hub.join(shared_from_this());
  const nlohmann::json hello{{"type", "hello"},
                             {"version", ctx_.info.version},
                             {"site", ctx_.info.site_name},
                             {"user", caller_.who->user},
                             {"role", db::to_string(caller_.who->role)},
                             {"telemetry_max_rate_hz", ctx_.params.telemetry_max_rate_hz}};
  queue_reliable(std::make_shared<const std::string>(hello.dump()));
}

void WebSocketSession::close_with(websocket::close_code code, const std::string& reason) {
  if (closing_ || !accepted_) return;
  closing_ = true;
  reliable_.clear();
  telemetry_.reset();
  ctx_.hub.leave(this);
  spdlog::info("websocket of {} closed: {}", caller_.describe(), reason);
  // RFC 6455 5.5: a close reason fits in 123 bytes.
  ws_.async_close(websocket::close_reason(code, reason.substr(0, 123)),
                  [self = shared_from_this()](beast::error_code) {});
}

void WebSocketSession::close_if_revoked(std::int64_t token_id, std::int64_t user_id) {
  if (!caller_.who) return;
  const bool hit =
      token_id != 0 ? caller_.who->token_id == token_id : caller_.who->user_id == user_id;
  if (!hit) return;
  net::post(ws_.get_executor(), [self = shared_from_this()] {
    self->close_with(websocket::close_code::policy_error, "token revoked");
  });
}

void WebSocketSession::check_token() {
  const auto now = std::chrono::steady_clock::now();
  if (now < next_check_) return;
  next_check_ = now + std::chrono::seconds(2);
  if (!caller_.who || !ctx_.info.auth) return;
  if (ctx_.info.auth->now() >= caller_.who->expires_unix_s)
    return close_with(websocket::close_code::policy_error, "session expired");
  // A token revoked by another process (`wetexplorer token revoke`) is
  // found by looking it up again.
  if (now < next_lookup_) return;
  next_lookup_ = now + std::chrono::seconds(30);
  if (!ctx_.info.auth->identify(token_))
    close_with(websocket::close_code::policy_error, "token revoked");
}

void WebSocketSession::do_read() {
  ws_.async_read(buffer_,
                 beast::bind_front_handler(&WebSocketSession::on_read, shared_from_this()));
}

void WebSocketSession::on_read(beast::error_code ec, std::size_t /*bytes*/) {
  if (ec) {
    if (ec != websocket::error::closed) spdlog::debug("websocket read: {}", ec.message());
    return;
  }
  // Only a ping is understood for now; commands go through REST.
  const std::string text = beast::buffers_to_string(buffer_.data());
  buffer_.consume(buffer_.size());
  const auto msg = nlohmann::json::parse(text, nullptr, false);
  if (!caller_.who) {
    // Before authentication: one auth message, nothing else.
    if (!msg.is_object() || msg.value("type", "") != "auth" || !msg.contains("token") ||
        !msg["token"].is_string())
      return close_with(websocket::close_code::policy_error, "authenticate first");
    token_ = msg["token"].get<std::string>();
    if (ctx_.info.auth) caller_.who = ctx_.info.auth->identify(token_);
    if (!caller_.who)
      return close_with(websocket::close_code::policy_error, "authentication failed");
    admit();
    return do_read();
  }
  nlohmann::json reply;
  if (msg.is_discarded() || !msg.is_object() || !msg.contains("type") || !msg["type"].is_string()) {
    reply = {{"type", "error"}, {"error", "messages must be JSON objects with a string 'type'"}};
  } else if (msg["type"] == "ping") {
    reply = {{"type", "pong"}, {"id", msg.value("id", nlohmann::json())}};
  } else {
    reply = {{"type", "error"},
             {"error", "unknown message type '" + msg["type"].get<std::string>() + "'"}};
  }
  queue_reliable(std::make_shared<const std::string>(reply.dump()));
  do_read();
}

void WebSocketSession::send_telemetry(std::shared_ptr<const std::string> message) {
  net::post(ws_.get_executor(), beast::bind_front_handler(&WebSocketSession::queue_telemetry,
                                                          shared_from_this(), std::move(message)));
}

void WebSocketSession::send_reliable(std::shared_ptr<const std::string> message) {
  net::post(ws_.get_executor(), beast::bind_front_handler(&WebSocketSession::queue_reliable,
                                                          shared_from_this(), std::move(message)));
}

void WebSocketSession::close() {
  net::post(ws_.get_executor(), [self = shared_from_this()] {
    if (self->closing_ || !self->accepted_) return;
    self->closing_ = true;
    self->ws_.async_close(websocket::close_code::going_away, [self](beast::error_code) {});
  });
}

void WebSocketSession::queue_telemetry(std::shared_ptr<const std::string> message) {
  if (closing_) return;
  check_token();
  if (closing_) return;
  if (telemetry_) ctx_.hub.count_dropped(1);  // superseded before it went out
  telemetry_ = std::move(message);
  if (!writing_) write_next();
}

void WebSocketSession::queue_reliable(std::shared_ptr<const std::string> message) {
  if (closing_) return;
  if (reliable_.size() >= ctx_.params.ws_queue_limit) {
    // Too far behind to keep every event: close it (the client reconnects
    // and reads the event log), never drop one silently.
    spdlog::warn("websocket: client {} messages behind, closing it", reliable_.size());
    return close_with(websocket::close_code::policy_error, "too slow");
  }
  reliable_.push_back(std::move(message));
  if (!writing_) write_next();
}

void WebSocketSession::write_next() {
  if (closing_) return;
  if (!reliable_.empty()) {
    writing_ = std::move(reliable_.front());
    reliable_.pop_front();
  } else if (telemetry_) {
    writing_ = std::move(telemetry_);
    telemetry_.reset();
  } else {
    return;
  }
  ws_.text(true);
  ws_.async_write(net::buffer(*writing_),
                  beast::bind_front_handler(&WebSocketSession::on_write, shared_from_this()));
}

void WebSocketSession::on_write(beast::error_code ec, std::size_t /*bytes*/) {
  writing_.reset();
  if (ec) {
    spdlog::debug("websocket write: {}", ec.message());
    return;
  }
  write_next();
}

}  // namespace we::server
