#include "server/websocket_session.hpp"

#include <spdlog/spdlog.h>

#include <nlohmann/json.hpp>

#include "server/json_codec.hpp"

namespace we::server {

WebSocketSession::WebSocketSession(tcp::socket&& socket, ServerContext& ctx)
    : ws_(std::move(socket)), ctx_(ctx) {}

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
  ctx_.hub.join(shared_from_this());
  const nlohmann::json hello{{"type", "hello"},
                             {"version", ctx_.info.version},
                             {"site", ctx_.info.site_name},
                             {"telemetry_max_rate_hz", ctx_.params.telemetry_max_rate_hz}};
  queue_reliable(std::make_shared<const std::string>(hello.dump()));
  do_read();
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
    closing_ = true;
    reliable_.clear();
    telemetry_.reset();
    ws_.async_close(websocket::close_reason(websocket::close_code::policy_error, "too slow"),
                    [self = shared_from_this()](beast::error_code) {});
    return;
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
