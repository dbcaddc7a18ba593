// server.tls: the same port speaks HTTPS and WSS only, with a certificate
// made for the test by the openssl command line (Debian's openssl), checked
// by a client that verifies it as a phone would (the chain and the name).
#include <boost/asio/ssl.hpp>
#include <boost/beast/ssl.hpp>
#include <cstdlib>

#include "tests/integration/logged_in_server.hpp"

namespace we::server {
namespace {

namespace ssl = boost::asio::ssl;
using TlsStream = beast::ssl_stream<beast::tcp_stream>;

// A self-signed certificate for localhost and 127.0.0.1 and its key.
void make_certificate(const std::filesystem::path& dir, const std::string& name) {
  const std::string cmd =
      "openssl req -x509 -newkey rsa:2048 -nodes -sha256 -days 2 -subj "
      "/CN=localhost -addext subjectAltName=DNS:localhost,IP:127.0.0.1 "
      "-keyout " +
      (dir / (name + ".key")).string() + " -out " + (dir / (name + ".pem")).string() +
      " 2>/dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
}

class Tls : public LoggedInServer {
 protected:
  void SetUp() override {
    make_certificate(dir_.path(), "robot");
    cert_ = dir_.path() / "robot.pem";
    key_ = dir_.path() / "robot.key";
  }
  std::vector<std::string> tls_options() const {
    return {"server.tls.enabled=true", "server.tls.certificate_file=" + cert_.string(),
            "server.tls.private_key_file=" + key_.string()};
  }
  // A client that trusts only the test's certificate and checks the name,
  // with TLS between `min` and `max`.
  ssl::context client_context(int min = TLS1_2_VERSION, int max = 0) const {
    ssl::context c(ssl::context::tls_client);
    c.load_verify_file(cert_.string());
    c.set_verify_mode(ssl::verify_peer);
    SSL_CTX_set_min_proto_version(c.native_handle(), min);
    SSL_CTX_set_max_proto_version(c.native_handle(), max);
    return c;
  }
  // Connects and shakes hands; false (with `why`) when the handshake fails.
  bool connect(TlsStream& s, std::string* why) {
    beast::get_lowest_layer(s).connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), port_));
    beast::get_lowest_layer(s).expires_after(std::chrono::seconds(10));
    SSL_set_tlsext_host_name(s.native_handle(), "localhost");
    s.set_verify_callback(ssl::host_name_verification("localhost"));
    beast::error_code ec;
    s.handshake(ssl::stream_base::client, ec);
    if (ec && why) *why = ec.message();
    return !ec;
  }
  http::response<http::string_body> https(http::verb verb, const std::string& target,
                                          const std::string& body = "",
                                          const std::string& bearer = "") {
    net::io_context ioc;
    auto ctx = client_context();
    TlsStream s(ioc, ctx);
    std::string why;
    EXPECT_TRUE(connect(s, &why)) << why;
    http::request<http::string_body> req{verb, target, 11};
    req.set(http::field::host, "localhost:" + std::to_string(port_));
    if (!bearer.empty()) req.set(http::field::authorization, "Bearer " + bearer);
    if (!body.empty()) {
      req.set(http::field::content_type, "application/json");
      req.body() = body;
    }
    req.prepare_payload();
    http::write(s, req);
    beast::flat_buffer buffer;
    http::response<http::string_body> res;
    http::read(s, buffer, res);
    beast::error_code ignored;
    s.shutdown(ignored);
    return res;
  }

  std::filesystem::path cert_, key_;
};

TEST_F(Tls, HttpsAndWssServeTheApiAndTheLoginCookieIsSecure) {
  start(tls_options());
  const auto health = https(http::verb::get, "/healthz");
  EXPECT_EQ(health.result_int(), 200u) << health.body();
  const auto status = https(http::verb::get, "/api/v1/status", "", viewer_);
  EXPECT_EQ(status.result_int(), 200u);
  EXPECT_EQ(json::parse(status.body())["mode"], "sim");

  const auto login = https(http::verb::post, "/api/v1/auth/login",
                           R"({"user": "olga", "password": "operator password"})");
  ASSERT_EQ(login.result_int(), 200u) << login.body();
  const std::string cookie(login[http::field::set_cookie]);
  EXPECT_NE(cookie.find("; Secure"), std::string::npos) << cookie;
  EXPECT_NE(cookie.find("HttpOnly"), std::string::npos) << cookie;

  // WSS on the login cookie: the hello, then telemetry.
  net::io_context ioc;
  auto ctx = client_context();
  websocket::stream<TlsStream> ws(ioc, ctx);
  std::string why;
  ASSERT_TRUE(connect(ws.next_layer(), &why)) << why;
  const std::string pair = cookie.substr(0, cookie.find(';'));
  ws.set_option(websocket::stream_base::decorator(
      [pair](websocket::request_type& req) { req.set(http::field::cookie, pair); }));
  ws.handshake("localhost:" + std::to_string(port_), "/api/v1/ws");
  beast::flat_buffer buffer;
  ws.read(buffer);
  const auto hello = json::parse(beast::buffers_to_string(buffer.data()));
  EXPECT_EQ(hello["type"], "hello") << hello.dump();
  EXPECT_EQ(hello["user"], "olga") << hello.dump();
  bool telemetry = false;  // after the recent events
  for (int i = 0; i < 100 && !telemetry; ++i) {
    buffer.clear();
    ws.read(buffer);
    telemetry = json::parse(beast::buffers_to_string(buffer.data()))["type"] == "telemetry";
  }
  EXPECT_TRUE(telemetry);
  ws.close(websocket::close_code::normal);
}

TEST_F(Tls, PlainHttpAndOldTlsGetNoAnswer) {
  start(tls_options());
  // Plain HTTP to the TLS port: the handshake fails, no response comes.
  {
    net::io_context ioc;
    beast::tcp_stream s(ioc);
    s.connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), port_));
    s.expires_after(std::chrono::seconds(10));
    http::request<http::string_body> req{http::verb::get, "/healthz", 11};
    req.set(http::field::host, "localhost");
    http::write(s, req);
    beast::flat_buffer buffer;
    http::response<http::string_body> res;
    beast::error_code ec;
    http::read(s, buffer, res, ec);
    EXPECT_TRUE(ec) << "a plain request was answered " << res.result_int();
  }
  // TLS 1.1 is refused at the handshake.
  {
    net::io_context ioc;
    auto ctx = client_context(TLS1_1_VERSION, TLS1_1_VERSION);
    SSL_CTX_set_security_level(ctx.native_handle(), 0);  // let this client offer 1.1 at all
    TlsStream s(ioc, ctx);
    std::string why;
    EXPECT_FALSE(connect(s, &why));
  }
  // The server still answers a good client after both.
  EXPECT_EQ(https(http::verb::get, "/healthz").result_int(), 200u);
}

TEST_F(Tls, AMissingOrForeignKeyIsAConfigErrorNamingTheFile) {
  const auto expect_refused = [&](std::vector<std::string> options, const std::string& text) {
    try {
      start(std::move(options));
      ADD_FAILURE() << "started with " << text;
    } catch (const std::exception& e) {
      EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
    }
    app_.reset();
  };
  auto options = tls_options();
  options[1] = "server.tls.certificate_file=" + (dir_.path() / "nowhere.pem").string();
  expect_refused(options, "nowhere.pem");
  make_certificate(dir_.path(), "other");
  options = tls_options();
  options[2] = "server.tls.private_key_file=" + (dir_.path() / "other.key").string();
  expect_refused(options, "other.key': key values mismatch");
  expect_refused({"server.tls.enabled=true"}, "certificate_file and private_key_file");
}

}  // namespace
}  // namespace we::server
