#include "server/http/websocket_session.hpp"

#include <spdlog/spdlog.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "server/api/json_codec.hpp"

namespace we::server {

using nlohmann::json;

namespace {

// RFC 6455's 1008: a login that failed, expired or was revoked.
constexpr auto kPolicy = static_cast<std::uint16_t>(websocket::close_code::policy_error);

std::shared_ptr<const std::string> frame(const json& j) {
  return std::make_shared<const std::string>(j.dump());
}

// True when the upgrade offers our subprotocol among its comma-separated list.
bool offers_protocol(std::string_view offered) {
  while (!offered.empty()) {
    const auto end = offered.find(',');
    std::string_view p = offered.substr(0, end);
    while (!p.empty() && p.front() == ' ') p.remove_prefix(1);
    while (!p.empty() && p.back() == ' ') p.remove_suffix(1);
    if (p == kWsProtocol) return true;
    if (end == std::string_view::npos) break;
    offered.remove_prefix(end + 1);
  }
  return false;
}

}  // namespace

WebSocketSession::WebSocketSession(FlexStream&& stream, ServerContext& ctx, Caller caller,
                                   std::string token)
    : ws_(std::move(stream)),
      ctx_(ctx),
      caller_(std::move(caller)),
      token_(std::move(token)),
      auth_timer_(ws_.get_executor()),
      teleop_timer_(ws_.get_executor()) {}

WebSocketSession::~WebSocketSession() {
  ctx_.hub.leave(this);
  // A client gone mid-drive: the motors stop now, not at the robot's own
  // dead-man.
  if (teleop_active_) ctx_.robot.post(runtime::Teleop{});
}

void WebSocketSession::run(Request req) {
  const bool protocol = offers_protocol(to_std(req[http::field::sec_websocket_protocol]));
  ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
  ws_.set_option(websocket::stream_base::decorator([protocol](websocket::response_type& res) {
    res.set(http::field::server, "wetexplorer");
    // A browser that asked for a subprotocol closes a socket that does not
    // name it back.
    if (protocol) res.set(http::field::sec_websocket_protocol, std::string(kWsProtocol));
  }));
  if (ctx_.params.ws_send_buffer_bytes > 0) {
    beast::error_code ignored;
    ws_.next_layer().transport().socket().set_option(
        net::socket_base::send_buffer_size(ctx_.params.ws_send_buffer_bytes), ignored);
  }
  // Client messages are small commands; refuse anything large (1009).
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
    queue_reliable(frame({{"type", "auth_required"},
                          {"timeout_s", kAuthTimeout.count()},
                          {"message", "send {\"type\": \"auth\", \"token\": TOKEN} first"}}));
    auth_timer_.expires_after(kAuthTimeout);
    auth_timer_.async_wait([self = shared_from_this()](beast::error_code e) {
      if (e || self->caller_.who) return;
      self->close_with(kPolicy, "no auth message");
    });
  }
  do_read();
}

void WebSocketSession::admit() {
  auth_timer_.cancel();
  ctx_.hub.join(shared_from_this());
  json channels = json::array();
  for (const auto name : kWsChannelNames) channels.push_back(name);
  json subscribed = json::array();
  for (std::size_t i = 0; i < kWsChannelNames.size(); ++i)
    if (subscribed_.test(i)) subscribed.push_back(kWsChannelNames[i]);
  queue_reliable(frame({{"type", "hello"},
                        {"protocol", kWsProtocol},
                        {"version", ctx_.info.version},
                        {"site", ctx_.info.site_name},
                        {"user", caller_.who->user},
                        {"role", db::to_string(caller_.who->role)},
                        {"channels", channels},
                        {"subscribed", subscribed},
                        {"telemetry_max_rate_hz", ctx_.params.telemetry_max_rate_hz},
                        {"teleop_deadman_ms", kTeleopDeadman.count()}}));
}

void WebSocketSession::close_with(std::uint16_t code, const std::string& reason) {
  if (closing_ || !accepted_) return;
  closing_ = true;
  stop_teleop();
  reliable_.clear();
  for (auto& s : state_) s.reset();
  ctx_.hub.leave(this);
  spdlog::info("websocket of {} closed: {}", caller_.describe(), reason);
  // RFC 6455 5.5: a close reason fits in 123 bytes.
  ws_.async_close(
      websocket::close_reason(static_cast<websocket::close_code>(code), reason.substr(0, 123)),
      [self = shared_from_this()](beast::error_code) {});
}

void WebSocketSession::close_if_revoked(std::int64_t token_id, std::int64_t user_id) {
  if (!caller_.who) return;
  const bool hit =
      token_id != 0 ? caller_.who->token_id == token_id : caller_.who->user_id == user_id;
  if (!hit) return;
  net::post(ws_.get_executor(),
            [self = shared_from_this()] { self->close_with(kPolicy, "token revoked"); });
}

void WebSocketSession::check_token() {
  const auto now = std::chrono::steady_clock::now();
  if (now < next_check_) return;
  next_check_ = now + std::chrono::seconds(2);
  if (!caller_.who || !ctx_.info.auth) return;
  if (ctx_.info.auth->now() >= caller_.who->expires_unix_s)
    return close_with(kPolicy, "session expired");
  // A token revoked by another process (`wetexplorer token revoke`) is
  // found by looking it up again.
  if (now < next_lookup_) return;
  next_lookup_ = now + std::chrono::seconds(30);
  if (!ctx_.info.auth->identify(token_)) close_with(kPolicy, "token revoked");
}

void WebSocketSession::do_read() {
  ws_.async_read(buffer_,
                 beast::bind_front_handler(&WebSocketSession::on_read, shared_from_this()));
}

void WebSocketSession::on_read(beast::error_code ec, std::size_t /*bytes*/) {
  if (ec) {
    if (ec != websocket::error::closed) spdlog::debug("websocket read: {}", ec.message());
    stop_teleop();
    return;
  }
  const std::string text = beast::buffers_to_string(buffer_.data());
  buffer_.consume(buffer_.size());
  const auto msg = json::parse(text, nullptr, false);
  if (msg.is_discarded() || !msg.is_object() || !msg.contains("type") || !msg["type"].is_string()) {
    if (!caller_.who) return close_with(kPolicy, "authenticate first");
    ack(nullptr, false, "messages are JSON objects with a string 'type'");
    return do_read();
  }
  handle(msg);
  if (!closing_) do_read();
}

void WebSocketSession::ack(const json& id, bool ok, const std::string& message) {
  ack(id, ok, message, json());
}

void WebSocketSession::ack(const json& id, bool ok, const std::string& message, const json& extra) {
  json a{{"type", "ack"}, {"id", id}, {"ok", ok}, {"message", message}};
  if (extra.is_object())
    for (const auto& [k, v] : extra.items()) a[k] = v;
  queue_reliable(frame(a));
}

void WebSocketSession::handle(const json& msg) {
  const std::string type = msg["type"].get<std::string>();
  const json id = msg.value("id", json());
  const bool estop_open = !(ctx_.info.auth && ctx_.info.auth->params().estop_requires_login);
  // The e-stop first, from anyone the server lets stop the robot.
  if (type == "estop") {
    if (!caller_.who && !estop_open) return close_with(kPolicy, "authenticate first");
    stop_teleop();
    const auto r = ctx_.robot.post(runtime::EStop{});
    ctx_.audit(
        runtime::EventLevel::kInfo, "control",
        caller_.describe() + ": websocket estop -> " + (r.accepted ? "accepted" : r.message));
    return ack(id, r.accepted, r.message);
  }
  if (!caller_.who) {
    // Before authentication: one auth message, nothing else.
    if (type != "auth" || !msg.contains("token") || !msg["token"].is_string())
      return close_with(kPolicy, "authenticate first");
    token_ = msg["token"].get<std::string>();
    if (ctx_.info.auth) caller_.who = ctx_.info.auth->identify(token_);
    if (!caller_.who) return close_with(kPolicy, "authentication failed");
    return admit();
  }
  if (type == "ping") return queue_reliable(frame({{"type", "pong"}, {"id", id}}));
  if (type == "teleop") return teleop(msg);
  if (type == "subscribe" || type == "unsubscribe") {
    if (!msg.contains("channels") || !msg["channels"].is_array())
      return ack(id, false, "'channels' must be a list of channel names");
    std::bitset<kWsChannelNames.size()> change;
    for (const auto& c : msg["channels"]) {
      std::size_t i = 0;
      while (i < kWsChannelNames.size() && !(c.is_string() && c == kWsChannelNames[i])) ++i;
      if (i == kWsChannelNames.size())
        return ack(id, false,
                   "unknown channel " + c.dump() + " (telemetry, events, mission, gas, costmap)");
      change.set(i);
    }
    if (type == "subscribe") {
      subscribed_ |= change;
    } else {
      subscribed_ &= ~change;
      // A frame of a channel left, still waiting, is not sent after the ack.
      for (std::size_t i = 0; i < state_.size(); ++i)
        if (change.test(i)) state_[i].reset();
    }
    json now = json::array();
    for (std::size_t i = 0; i < kWsChannelNames.size(); ++i)
      if (subscribed_.test(i)) now.push_back(kWsChannelNames[i]);
    return ack(id, true, type == "subscribe" ? "subscribed" : "unsubscribed",
               {{"subscribed", now}});
  }
  if (type == "auth") return ack(id, false, "already authenticated as " + caller_.who->user);
  ack(id, false, "unknown message type '" + type + "'");
}

void WebSocketSession::teleop(const json& msg) {
  const json id = msg.value("id", json());
  if (!caller_.has(Access::kOperator))
    return ack(id, false,
               "teleop needs an operator; " + caller_.who->user + " is " +
                   db::to_string(caller_.who->role));
  if (!msg.contains("vx_mps") || !msg.contains("wz_rps") || !msg["vx_mps"].is_number() ||
      !msg["wz_rps"].is_number())
    return ack(id, false,
               "teleop is {\"type\": \"teleop\", \"vx_mps\": number, \"wz_rps\": number}");
  const runtime::Teleop cmd{{msg["vx_mps"].get<double>(), msg["wz_rps"].get<double>()}};
  // A twist with an id is acknowledged with what the loop made of it (a
  // twist while e-stopped or with the chamber down is refused there); the
  // session may be gone by then, so the callback holds it weakly.
  runtime::RobotHandle::OutcomeFn done;
  if (!id.is_null()) {
    done = [weak = weak_from_this(), id](const runtime::CommandOutcome& o) {
      const auto self = weak.lock();
      if (!self) return;
      net::post(self->ws_.get_executor(), [self, id, o] {
        self->ack(id, o.accepted, o.accepted ? "applied" : o.message, {{"command_id", o.id}});
      });
    };
  }
  const auto r = ctx_.robot.post(cmd, std::move(done));
  if (!r.accepted) return ack(id, false, r.message);
  if (!teleop_active_)
    ctx_.audit(runtime::EventLevel::kInfo, "control", caller_.describe() + ": websocket teleop");
  teleop_active_ = true;
  // The dead-man: no twist within kTeleopDeadman -> zero.
  teleop_timer_.expires_after(kTeleopDeadman);
  teleop_timer_.async_wait([self = shared_from_this()](beast::error_code e) {
    if (e) return;  // a newer twist re-armed it, or the session closed
    self->stop_teleop();
  });
}

void WebSocketSession::stop_teleop() {
  if (!teleop_active_) return;
  teleop_active_ = false;
  teleop_timer_.cancel();
  ctx_.robot.post(runtime::Teleop{});
}

void WebSocketSession::send_state(WsChannel channel, std::shared_ptr<const std::string> message) {
  net::post(ws_.get_executor(),
            beast::bind_front_handler(&WebSocketSession::queue_state, shared_from_this(), channel,
                                      std::move(message)));
}

void WebSocketSession::send_reliable(WsChannel channel,
                                     std::shared_ptr<const std::string> message) {
  net::post(ws_.get_executor(), [self = shared_from_this(), channel, m = std::move(message)] {
    if (self->subscribed(channel)) self->queue_reliable(m);
  });
}

void WebSocketSession::close() {
  net::post(ws_.get_executor(), [self = shared_from_this()] {
    self->close_with(static_cast<std::uint16_t>(websocket::close_code::going_away),
                     "server stopping");
  });
}

void WebSocketSession::queue_state(WsChannel channel, std::shared_ptr<const std::string> message) {
  if (closing_ || !subscribed(channel)) return;
  check_token();
  if (closing_) return;
  auto& slot = state_[static_cast<std::size_t>(channel)];
  if (slot && channel == WsChannel::kTelemetry) ctx_.hub.count_dropped(1);  // superseded
  slot = std::move(message);
  if (!writing_) write_next();
}

void WebSocketSession::queue_reliable(std::shared_ptr<const std::string> message) {
  if (closing_) return;
  if (reliable_.size() >= ctx_.params.ws_queue_limit) {
    // Too far behind to keep every event: close it (the client reconnects
    // and reads the event log), never drop one silently.
    spdlog::warn("websocket: client {} messages behind, closing it", reliable_.size());
    return close_with(kWsCloseTooSlow, "too slow");
  }
  reliable_.push_back(std::move(message));
  if (!writing_) write_next();
}

void WebSocketSession::write_next() {
  if (closing_) return;
  if (!reliable_.empty()) {
    writing_ = std::move(reliable_.front());
    reliable_.pop_front();
  } else {
    for (auto& s : state_) {
      if (!s) continue;
      writing_ = std::move(s);
      s.reset();
      break;
    }
    if (!writing_) return;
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
