#pragma once

#include <chrono>
#include <memory>
#include <optional>

#include "server/api/access.hpp"
#include "server/api/beast.hpp"
#include "server/api/server_context.hpp"
#include "server/http/flex_stream.hpp"

namespace we::server {

/// One HTTP/1.1 connection: read a request, answer it, repeat (keep-alive),
/// with a timeout on every read and write and an explicit body limit. Hands
/// the stream to a WebSocketSession on an upgrade of /api/v1/ws.
class HttpSession : public std::enable_shared_from_this<HttpSession> {
 public:
  /// Speaks TLS with `tls`'s certificate when it is given (server.tls).
  HttpSession(tcp::socket&& socket, ServerContext& ctx, ssl::context* tls);
  ~HttpSession();
  HttpSession(const HttpSession&) = delete;
  HttpSession& operator=(const HttpSession&) = delete;
  void run();

 private:
  void on_handshake(beast::error_code ec);
  void do_read();
  void on_read(beast::error_code ec, std::size_t bytes);
  void send(Response res);
  void send(Reply reply);
  void send_file(FileReply reply);
  void on_write(bool close, beast::error_code ec, std::size_t bytes);
  void do_close();
  bool upgrade_allowed(const Request& req, std::string& why) const;
  /// "ana (operator) from 10.0.0.2: POST /api/v1/robot/demo": who, method, path.
  std::string action_of(const Request& req, const Caller& caller);
  /// A "control" event: `action` (who, method, path) and the status answered.
  void audit(const std::string& action, unsigned status);
  /// Counts the answer in /metrics (route_, status, time since read_at_).
  void count(unsigned status);

  FlexStream stream_;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
  std::shared_ptr<Response> response_;
  std::shared_ptr<http::response<http::file_body>> file_response_;
  std::filesystem::path sent_file_;  // removed once written
  ServerContext& ctx_;
  std::string address_;  // the client's IP address
  std::string route_;    // the request's route template, until its answer is counted
  std::string method_;
  std::chrono::steady_clock::time_point read_at_{};
  bool head_ = false;  // the request being answered is a HEAD: headers only
  ConnectionSlot slot_{ctx_};
};

}  // namespace we::server
