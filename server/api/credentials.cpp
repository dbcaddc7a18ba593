#include "server/api/credentials.hpp"

#include <sodium.h>

#include <array>
#include <stdexcept>

namespace we::server {

void init_sodium() {
  // 0: started now, 1: already started; both fine.
  if (sodium_init() < 0) throw std::runtime_error("libsodium could not start (sodium_init)");
}

std::string hash_password(std::string_view password, const PasswordHashParams& p) {
  init_sodium();
  std::array<char, crypto_pwhash_STRBYTES> out{};
  if (crypto_pwhash_str(out.data(), password.data(), password.size(), p.ops_limit,
                        p.mem_limit_bytes) != 0) {
    throw std::runtime_error("password hash: libsodium could not get " +
                             std::to_string(p.mem_limit_bytes) + " bytes of memory");
  }
  return out.data();
}

bool verify_password(const std::string& hash, std::string_view password) {
  init_sodium();
  if (hash.size() >= crypto_pwhash_STRBYTES) return false;
  return crypto_pwhash_str_verify(hash.c_str(), password.data(), password.size()) == 0;
}

bool needs_rehash(const std::string& hash, const PasswordHashParams& p) {
  init_sodium();
  return crypto_pwhash_str_needs_rehash(hash.c_str(), p.ops_limit, p.mem_limit_bytes) != 0;
}

std::string new_token() {
  init_sodium();
  std::array<unsigned char, 32> raw{};
  randombytes_buf(raw.data(), raw.size());
  constexpr int kVariant = sodium_base64_VARIANT_URLSAFE_NO_PADDING;
  std::array<char, sodium_base64_ENCODED_LEN(32, kVariant)> text{};
  sodium_bin2base64(text.data(), text.size(), raw.data(), raw.size(), kVariant);
  sodium_memzero(raw.data(), raw.size());
  return text.data();
}

std::string hash_token(std::string_view token) {
  init_sodium();
  std::array<unsigned char, crypto_generichash_BYTES> digest{};
  crypto_generichash(digest.data(), digest.size(),
                     reinterpret_cast<const unsigned char*>(token.data()), token.size(), nullptr,
                     0);
  std::array<char, crypto_generichash_BYTES * 2 + 1> hex{};
  sodium_bin2hex(hex.data(), hex.size(), digest.data(), digest.size());
  return std::string("b2b:") + hex.data();
}

std::string new_setup_secret() {
  init_sodium();
  // Crockford's base32: no I, L, O or U to misread.
  constexpr std::string_view kAlphabet = "0123456789ABCDEFGHJKMNPQRSTVWXYZ";
  std::string out;
  for (int i = 0; i < 16; ++i) {
    if (i > 0 && i % 4 == 0) out += '-';
    out += kAlphabet[randombytes_uniform(static_cast<std::uint32_t>(kAlphabet.size()))];
  }
  return out;
}

bool equal_secrets(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  return sodium_memcmp(a.data(), b.data(), a.size()) == 0;
}

}  // namespace we::server
