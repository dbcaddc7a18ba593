#include "server/http/http_session.hpp"

#include <spdlog/spdlog.h>

#include "server/api/access.hpp"
#include "server/api/auth_handler.hpp"
#include "server/api/metrics.hpp"
#include "server/api/router.hpp"
#include "server/api/routes.hpp"
#include "server/http/websocket_session.hpp"

namespace we::server {

namespace {
FlexStream make_stream(tcp::socket&& socket, ssl::context* tls) {
  return tls ? FlexStream(std::move(socket), *tls) : FlexStream(std::move(socket));
}
}  // namespace

HttpSession::HttpSession(tcp::socket&& socket, ServerContext& ctx, ssl::context* tls)
    : stream_(make_stream(std::move(socket), tls)), ctx_(ctx) {}

void HttpSession::run() {
  beast::error_code ec;
  const auto remote = stream_.transport().socket().remote_endpoint(ec);
  address_ = ec ? std::string("unknown") : remote.address().to_string();
  if (!stream_.is_tls()) {
    return net::dispatch(stream_.get_executor(),
                         beast::bind_front_handler(&HttpSession::do_read, shared_from_this()));
  }
  // The handshake has the request's time limit; a client speaking plain
  // HTTP to the TLS port fails it and is closed.
  stream_.transport().expires_after(std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(ctx_.params.request_timeout_s)));
  stream_.tls().async_handshake(
      ssl::stream_base::server,
      beast::bind_front_handler(&HttpSession::on_handshake, shared_from_this()));
}

void HttpSession::on_handshake(beast::error_code ec) {
  if (ec) {
    spdlog::debug("tls handshake from {}: {}", address_, ec.message());
    return;
  }
  do_read();
}

void HttpSession::do_read() {
  parser_.emplace();
  // Boost 1.74: body_limit(boost::none) rejects every body, so always a number.
  parser_->body_limit(ctx_.params.body_limit_bytes);
  parser_->header_limit(16 * 1024);
  stream_.transport().expires_after(std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(ctx_.params.request_timeout_s)));
  http::async_read(stream_, buffer_, *parser_,
                   beast::bind_front_handler(&HttpSession::on_read, shared_from_this()));
}

bool HttpSession::upgrade_allowed(const Request& req, std::string& why) const {
  const std::string_view target = to_std(req.target());
  if (target.substr(0, target.find('?')) != "/api/v1/ws") {
    why = "WebSocket is only served at /api/v1/ws";
    return false;
  }
  // Cross-site WebSocket hijacking guard: a browser always sends Origin; it
  // must name the host the page was served from.
  why = origin_mismatch(req);
  if (!why.empty()) return false;
  // A client that asks for subprotocols must ask for ours among them.
  const std::string_view offered = to_std(req[http::field::sec_websocket_protocol]);
  if (!offered.empty() && offered.find(kWsProtocol) == std::string_view::npos) {
    why = "this server speaks the WebSocket subprotocol " + std::string(kWsProtocol) +
          " (offered: " + std::string(offered) + ")";
    return false;
  }
  return true;
}

void HttpSession::on_read(beast::error_code ec, std::size_t /*bytes*/) {
  if (ec == http::error::end_of_stream) return do_close();
  if (ec == http::error::body_limit) {
    Request req;
    req.version(11);
    auto res = error_response(
        req, http::status::payload_too_large,
        "request body larger than " + std::to_string(ctx_.params.body_limit_bytes) + " bytes");
    res.keep_alive(false);
    return send(std::move(res));
  }
  // A request the parser refused (a bad request line, field or length) is
  // answered with 400 naming what was wrong, then the connection closes;
  // a client that just went away or a timeout is not.
  if (ec && ec.category() == beast::http::make_error_code(http::error::bad_method).category() &&
      ec != http::error::partial_message) {
    Request req;
    req.version(11);
    auto res = error_response(req, http::status::bad_request, "malformed request: " + ec.message());
    res.keep_alive(false);
    return send(std::move(res));
  }
  if (ec) {
    if (ec != beast::error::timeout && ec != net::error::operation_aborted)
      spdlog::debug("http read: {}", ec.message());
    return;
  }
  Request req = parser_->release();
  head_ = req.method() == http::verb::head;
  read_at_ = std::chrono::steady_clock::now();
  method_ = std::string(to_std(req.method_string()));
  const std::string_view path = path_of(req);
  RouteMatch match;
  if (is_api_path(path)) {
    match = match_route(req.method(), path);
    route_ = match.route ? std::string(match.route->path) : std::string("unmatched");
  } else {
    route_ = "static";
  }
  if (auto refusal = refuse_unknown_host(req, ctx_.params.host_names)) {
    refusal->keep_alive(false);
    return send(std::move(*refusal));
  }
  // The route table is what is served: nothing else under /api reaches a handler.
  if (is_api_path(path) && match.route == nullptr)
    return send(error_response(
        req, http::status::not_found,
        "no such endpoint: " + std::string(path) +
            (match.near ? ": an {id} of " + std::string(match.near->path) + " is a positive integer"
                        : std::string(" (GET /api/v1/openapi.json lists them)"))));
  if (match.route != nullptr && !match.method_allowed) {
    const std::string allow = allow_header(*match.route);
    auto res = error_response(
        req, http::status::method_not_allowed,
        std::string(to_std(req.method_string())) + " is not allowed here: use " + allow);
    res.set(http::field::allow, allow);
    return send(std::move(res));
  }
  Caller caller;
  caller.address = address_;
  const std::string token = request_token(req);
  if (ctx_.info.auth && !token.empty()) caller.who = ctx_.info.auth->identify(token);
  if (websocket::is_upgrade(req)) {
    std::string why;
    if (!upgrade_allowed(req, why)) {
      auto res = error_response(req, http::status::forbidden, why);
      res.keep_alive(false);
      return send(std::move(res));
    }
    // Without a token the socket authenticates by its first message; a
    // token that does not work is refused here.
    if (!token.empty() && !caller.who) {
      auto res = *refuse_access(req, caller, Access::kViewer);
      res.keep_alive(false);
      return send(std::move(res));
    }
    // The WebSocket keeps its own timeouts: no tcp_stream timer stays armed under it.
    stream_.transport().expires_never();
    std::make_shared<WebSocketSession>(std::move(stream_), ctx_, caller, token)
        ->run(std::move(req));
    return;
  }
  if (auto refusal = refuse_cross_site(req)) return send(std::move(*refusal));
  const Access access =
      required_access(req, ctx_.info.auth ? ctx_.info.auth->params().estop_requires_login : false);
  if (access != Access::kPublic && !ctx_.info.auth)
    return send(error_response(req, http::status::service_unavailable,
                               "this server has no user store, so only the public routes answer"));
  if (auto refusal = refuse_access(req, caller, access)) {
    // A logged-in user refused for their role is worth knowing; anonymous
    // 401s are not recorded (a flood of them must not fill the event log).
    if (caller.who) audit(action_of(req, caller), refusal->result_int());
    return send(std::move(*refusal));
  }
  // Who changed what is an event (the login routes record their own).
  const auto method = req.method();
  const bool audited = method != http::verb::get && method != http::verb::head &&
                       method != http::verb::options && path_of(req).starts_with("/api/") &&
                       !is_auth_route(req);
  std::string action;
  if (audited) action = action_of(req, caller);
  if (!is_deferred(req)) {
    Response res = handle_request(req, ctx_);
    if (audited) audit(action, res.result_int());
    return send(std::move(res));
  }
  // A deferred reply (a plan on the robot's worker) comes back through the
  // context's registry, which owns this session until then.
  const auto deferred = ctx_.deferred;
  const auto id = deferred->add([self = shared_from_this(), action](Reply res) {
    if (!action.empty()) {
      const unsigned status = std::holds_alternative<Response>(res)
                                  ? std::get<Response>(res).result_int()
                                  : std::get<FileReply>(res).head.result_int();
      self->audit(action, status);
    }
    net::post(self->stream_.get_executor(),
              [self, res = std::move(res)]() mutable { self->send(std::move(res)); });
  });
  if (id == 0) return do_close();  // shutting down
  handle_request_async(req, ctx_, caller, stream_.get_executor(),
                       [deferred, id](Reply res) { deferred->complete(id, std::move(res)); });
}

std::string HttpSession::action_of(const Request& req, const Caller& caller) {
  return caller.describe() + ": " + method_ + " " + std::string(path_of(req));
}

void HttpSession::audit(const std::string& action, unsigned status) {
  ctx_.audit(status < 400 ? runtime::EventLevel::kInfo : runtime::EventLevel::kWarning, "control",
             action + " -> " + std::to_string(status));
}

HttpSession::~HttpSession() {
  // An export whose write never completed (the server stopped under it).
  file_response_.reset();
  std::error_code ignored;
  if (!sent_file_.empty()) std::filesystem::remove(sent_file_, ignored);
}

void HttpSession::count(unsigned status) {
  if (route_.empty()) return;  // a parser refusal, or already counted
  const double s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - read_at_).count();
  ctx_.http_metrics.record(route_, status, s);
  // One line per request at debug: the route's template, never its query.
  spdlog::debug("http {} {} {} -> {} in {:.2f} ms", address_, method_, route_, status, s * 1e3);
  route_.clear();
}

void HttpSession::send(Reply reply) {
  if (auto* res = std::get_if<Response>(&reply)) return send(std::move(*res));
  send_file(std::get<FileReply>(std::move(reply)));
}

void HttpSession::send_file(FileReply reply) {
  count(reply.head.result_int());
  std::error_code ignored;
  beast::error_code ec;
  http::file_body::value_type body;
  body.open(reply.path.c_str(), beast::file_mode::scan, ec);
  if (ec) {
    if (reply.remove_after) std::filesystem::remove(reply.path, ignored);
    return send(problem_response(reply.head.version(), reply.head.keep_alive(),
                                 http::status::internal_server_error,
                                 "the file to send cannot be opened: " + ec.message()));
  }
  if (head_) {
    // Headers only: the size the GET would send, no body.
    Response res = std::move(reply.head);
    res.content_length(body.size());
    if (reply.remove_after) std::filesystem::remove(reply.path, ignored);
    response_ = std::make_shared<Response>(std::move(res));
    const bool close = response_->need_eof();
    return http::async_write(
        stream_, *response_,
        beast::bind_front_handler(&HttpSession::on_write, shared_from_this(), close));
  }
  auto res = std::make_shared<http::response<http::file_body>>();
  res->base() = reply.head.base();
  res->body() = std::move(body);
  res->prepare_payload();
  file_response_ = res;
  if (reply.remove_after) sent_file_ = reply.path;
  const bool close = res->need_eof();
  http::async_write(stream_, *res,
                    beast::bind_front_handler(&HttpSession::on_write, shared_from_this(), close));
}

void HttpSession::send(Response res) {
  count(res.result_int());
  if (head_) {
    // RFC 9110 9.3.2: the GET's headers, Content-Length included, no body.
    const auto length = res.body().size();
    res.body().clear();
    res.content_length(length);
  }
  response_ = std::make_shared<Response>(std::move(res));
  const bool close = response_->need_eof();
  http::async_write(stream_, *response_,
                    beast::bind_front_handler(&HttpSession::on_write, shared_from_this(), close));
}

void HttpSession::on_write(bool close, beast::error_code ec, std::size_t /*bytes*/) {
  file_response_.reset();  // closes the file before it is removed
  if (!sent_file_.empty()) {
    std::error_code ignored;
    std::filesystem::remove(sent_file_, ignored);
    sent_file_.clear();
  }
  if (ec) {
    spdlog::debug("http write: {}", ec.message());
    return;
  }
  if (close) return do_close();
  response_.reset();
  do_read();
}

void HttpSession::do_close() {
  if (stream_.is_tls()) {
    // close_notify, then the socket closes with the session.
    stream_.transport().expires_after(std::chrono::seconds(5));
    return stream_.tls().async_shutdown([self = shared_from_this()](beast::error_code) {});
  }
  beast::error_code ec;
  stream_.transport().socket().shutdown(tcp::socket::shutdown_send, ec);
}

}  // namespace we::server
