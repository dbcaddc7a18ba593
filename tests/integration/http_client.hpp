#pragma once
// A real HTTP and WebSocket client of the server on the loopback port
// (Beast's synchronous client), and the logins the integration tests use.
#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "db/database.hpp"
#include "db/migrations.hpp"
#include "db/user_repository.hpp"
#include "server/api/credentials.hpp"

namespace we::test::http_client {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;

/// The token request() and WsClient send when given none: set by a test
/// (usually an operator's, from grant()); empty sends none.
inline std::string& default_token() {
  static std::string token;
  return token;
}

/// A user `name` with `role` in the database file at `db` (made and migrated
/// when needed; a server on it may already run) and a fresh script token of
/// theirs, returned. The password hash is made with libsodium's smallest
/// work factors: the tests' logins are not what they measure.
inline std::string grant(const std::filesystem::path& db, const std::string& name, db::Role role,
                         const std::string& password = "a long test password") {
  db::Database database(db);
  db::migrate(database);
  db::UserRepository users(database);
  auto user = users.find(name);
  if (!user) {
    users.add(name, server::hash_password(password, {1, 8192}), role);
    user = users.find(name);
  }
  const std::string token = server::new_token();
  users.add_token(user->id, server::hash_token(token), 4.0e9, db::TokenKind::kScript, "test");
  return token;
}

struct Reply {
  unsigned status;
  std::string body;
  std::string content_type;
  std::string disposition;  ///< Content-Disposition
  std::string export_rows;  ///< X-Export-Rows
  std::string set_cookie;
  std::string allow;
  std::map<std::string, std::string> headers = {};  ///< every field, by its lower-case name
};

/// One request on a fresh connection. `token` "-" sends no token at all;
/// empty sends default_token(). `cookie` is sent as the Cookie header.
inline Reply request_as(const std::string& token, std::uint16_t port, http::verb verb,
                        const std::string& target, const std::string& body = "",
                        const std::string& content_type = "application/json",
                        const std::string& origin = "", const std::string& host = "",
                        const std::string& cookie = "") {
  net::io_context ioc;
  beast::tcp_stream stream(ioc);
  stream.connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), port));
  http::request<http::string_body> req{verb, target, 11};
  req.set(http::field::host, host.empty() ? "127.0.0.1:" + std::to_string(port) : host);
  if (!origin.empty()) req.set(http::field::origin, origin);
  const std::string& t = token.empty() ? default_token() : token;
  if (!t.empty() && t != "-") req.set(http::field::authorization, "Bearer " + t);
  if (!cookie.empty()) req.set(http::field::cookie, cookie);
  if (!body.empty()) {
    req.set(http::field::content_type, content_type);
    req.body() = body;
  }
  req.prepare_payload();
  http::write(stream, req);
  beast::flat_buffer buffer;
  http::response<http::string_body> res;
  beast::error_code ec;
  http::read(stream, buffer, res, ec);
  if (ec) throw beast::system_error(ec);
  stream.socket().shutdown(tcp::socket::shutdown_both, ec);
  std::map<std::string, std::string> headers;
  for (const auto& f : res) {
    std::string name(f.name_string());
    for (auto& c : name) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    headers[name] = std::string(f.value());
  }
  return {res.result_int(),
          res.body(),
          std::string(res[http::field::content_type]),
          std::string(res[http::field::content_disposition]),
          std::string(res["X-Export-Rows"]),
          std::string(res[http::field::set_cookie]),
          std::string(res[http::field::allow]),
          std::move(headers)};
}

/// request_as with default_token().
inline Reply request(std::uint16_t port, http::verb verb, const std::string& target,
                     const std::string& body = "",
                     const std::string& content_type = "application/json",
                     const std::string& origin = "", const std::string& host = "") {
  return request_as("", port, verb, target, body, content_type, origin, host);
}

/// A WebSocket client of /api/v1/ws on the loopback port; next() reads and
/// parses one message. Authenticates on the upgrade with `token` (empty:
/// default_token(); "-": none, for a first-message login).
struct WsClient {
  explicit WsClient(std::uint16_t port, const std::string& token = "") {
    beast::get_lowest_layer(ws).connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), port));
    const std::string t = token.empty() ? default_token() : token;
    if (!t.empty() && t != "-") {
      ws.set_option(websocket::stream_base::decorator([t](websocket::request_type& req) {
        req.set(http::field::authorization, "Bearer " + t);
      }));
    }
    ws.handshake("127.0.0.1:" + std::to_string(port), "/api/v1/ws");
  }
  /// Throws when no message comes within `timeout`: a server that stops
  /// talking fails the test instead of hanging it (a blocking read has no
  /// time limit: Asio waits on the socket again after SO_RCVTIMEO).
  nlohmann::json next(std::chrono::seconds timeout = std::chrono::seconds(60)) {
    buf.consume(buf.size());
    beast::error_code ec;
    bool done = false;
    ws.async_read(buf, [&](beast::error_code e, std::size_t) {
      ec = e;
      done = true;
    });
    ioc.restart();
    ioc.run_for(timeout);
    if (!done) {
      beast::get_lowest_layer(ws).cancel();
      ioc.restart();
      ioc.run();
      throw std::runtime_error("WsClient: no message within " + std::to_string(timeout.count()) +
                               " s");
    }
    if (ec) throw beast::system_error(ec);
    return nlohmann::json::parse(beast::buffers_to_string(buf.data()));
  }
  /// The next message of `type`, skipping telemetry and other types.
  nlohmann::json next_of(const std::string& type) {
    for (;;) {
      auto m = next();
      if (m.value("type", "") == type) return m;
    }
  }
  void send(const nlohmann::json& m) { ws.write(net::buffer(m.dump())); }
  net::io_context ioc;
  websocket::stream<beast::tcp_stream> ws{ioc};
  beast::flat_buffer buf;
};

}  // namespace we::test::http_client
