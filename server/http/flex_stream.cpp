#include "server/http/flex_stream.hpp"

#include <openssl/ssl.h>

#include <stdexcept>
#include <system_error>

namespace we::server {

std::unique_ptr<ssl::context> make_tls_context(const std::filesystem::path& certificate_chain,
                                               const std::filesystem::path& private_key) {
  for (const auto& [what, path] : {std::pair{"certificate_file", &certificate_chain},
                                   std::pair{"private_key_file", &private_key}}) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(*path, ec))
      throw std::invalid_argument(std::string("server.tls.") + what + ": no file at '" +
                                  path->string() + "'");
  }
  auto context = std::make_unique<ssl::context>(ssl::context::tls_server);
  // TLS 1.2 and 1.3 only (security.md section 7); no compression, a fresh
  // key per handshake.
  context->set_options(ssl::context::default_workarounds | ssl::context::no_sslv2 |
                       ssl::context::no_sslv3 | ssl::context::no_tlsv1 | ssl::context::no_tlsv1_1 |
                       ssl::context::no_compression | ssl::context::single_dh_use);
  SSL_CTX_set_min_proto_version(context->native_handle(), TLS1_2_VERSION);
  auto load = [](const char* what, const std::filesystem::path& path, auto&& fn) {
    try {
      fn();
    } catch (const boost::system::system_error& e) {
      throw std::invalid_argument(std::string("server.tls.") + what + ": cannot use '" +
                                  path.string() + "': " + e.code().message());
    }
  };
  load("certificate_file", certificate_chain,
       [&] { context->use_certificate_chain_file(certificate_chain.string()); });
  // OpenSSL checks here that the key is the certificate's ("key values mismatch").
  load("private_key_file", private_key,
       [&] { context->use_private_key_file(private_key.string(), ssl::context::pem); });
  return context;
}

}  // namespace we::server
