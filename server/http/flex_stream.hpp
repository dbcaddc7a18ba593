#pragma once

// What an HTTP or WebSocket session reads and writes: the TCP stream, or TLS
// over it when server.tls is enabled (the flex idea of Beast's
// advanced_server_flex example, as one stream type so the sessions are not
// templates). OpenSSL's headers come with it: only the sessions and the
// server include it.
#include <boost/beast/ssl.hpp>
#include <memory>
#include <optional>

#include "server/api/beast.hpp"

namespace we::server {

namespace ssl = net::ssl;

class FlexStream {
 public:
  using executor_type = beast::tcp_stream::executor_type;
  using TlsStream = beast::ssl_stream<beast::tcp_stream>;

  /// Plain TCP.
  explicit FlexStream(tcp::socket&& socket) : plain_(std::in_place, std::move(socket)) {}
  /// TLS with `context`'s certificate (the handshake is the session's).
  FlexStream(tcp::socket&& socket, ssl::context& context)
      : tls_(std::make_unique<TlsStream>(std::move(socket), context)) {}
  FlexStream(FlexStream&&) = default;
  FlexStream& operator=(FlexStream&&) = default;

  bool is_tls() const { return tls_ != nullptr; }
  /// The TCP stream under it: its socket and its timer.
  beast::tcp_stream& transport() { return tls_ ? beast::get_lowest_layer(*tls_) : *plain_; }
  TlsStream& tls() { return *tls_; }
  executor_type get_executor() { return transport().get_executor(); }

  template <class Buffers, class Token>
  auto async_read_some(const Buffers& buffers, Token&& token) {
    return net::async_initiate<Token, void(beast::error_code, std::size_t)>(
        [this](auto handler, const Buffers& b) {
          if (tls_) {
            tls_->async_read_some(b, std::move(handler));
          } else {
            plain_->async_read_some(b, std::move(handler));
          }
        },
        token, buffers);
  }
  template <class Buffers, class Token>
  auto async_write_some(const Buffers& buffers, Token&& token) {
    return net::async_initiate<Token, void(beast::error_code, std::size_t)>(
        [this](auto handler, const Buffers& b) {
          if (tls_) {
            tls_->async_write_some(b, std::move(handler));
          } else {
            plain_->async_write_some(b, std::move(handler));
          }
        },
        token, buffers);
  }

 private:
  std::optional<beast::tcp_stream> plain_;
  std::unique_ptr<TlsStream> tls_;
};

// How Beast closes it on a timeout (its customization point).
inline void beast_close_socket(FlexStream& s) {
  beast::error_code ignored;
  s.transport().socket().close(ignored);
}

// How websocket::stream<FlexStream> closes its transport (Beast's teardown
// customization points, found by argument-dependent lookup): TLS says
// close_notify first.
inline void teardown(beast::role_type role, FlexStream& s, beast::error_code& ec) {
  using boost::beast::teardown;
  if (s.is_tls()) {
    teardown(role, s.tls(), ec);
  } else {
    beast::websocket::teardown(role, s.transport().socket(), ec);
  }
}
template <class Handler>
void async_teardown(beast::role_type role, FlexStream& s, Handler&& handler) {
  using boost::beast::async_teardown;
  if (s.is_tls()) {
    async_teardown(role, s.tls(), std::forward<Handler>(handler));
  } else {
    async_teardown(role, s.transport(), std::forward<Handler>(handler));
  }
}

/// The server's TLS context from PEM files: TLS 1.2 at least, the
/// certificate chain and its private key. Throws std::invalid_argument
/// naming the file and OpenSSL's reason.
std::unique_ptr<ssl::context> make_tls_context(const std::filesystem::path& certificate_chain,
                                               const std::filesystem::path& private_key);

}  // namespace we::server
