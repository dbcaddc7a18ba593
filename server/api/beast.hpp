#pragma once

// Internal to server/: the only place Beast and Asio are included from, so
// that nothing outside server/ pays for their headers.
// Asio 1.18 (Boost 1.74) uses std::exchange without including <utility>,
// so <utility> must come first.
// clang-format off
#include <string_view>
#include <utility>

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
// clang-format on

#include <filesystem>
#include <variant>

namespace we::server {
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;

using Request = http::request<http::string_body>;
using Response = http::response<http::string_body>;

/// A reply streamed from a file (an export): `head` carries the status and
/// headers, the session sends the file as the body and removes it afterwards
/// when `remove_after` is set.
struct FileReply {
  Response head;
  std::filesystem::path path;
  bool remove_after = true;
};
/// What a deferred handler answers.
using Reply = std::variant<Response, FileReply>;

/// Beast 1.74 uses boost::string_view; the rest of the project uses std.
inline std::string_view to_std(beast::string_view s) { return {s.data(), s.size()}; }
}  // namespace we::server
