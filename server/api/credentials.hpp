#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace we::server {

/// Argon2id work factors (libsodium's crypto_pwhash_str). The defaults are
/// libsodium's INTERACTIVE limits (2 passes, 64 MiB): about 150 ms a hash on
/// the development machine (../shared/notes/security.md section 1), above
/// OWASP's minimum (19 MiB, 2 passes).
struct PasswordHashParams {
  std::uint64_t ops_limit = 2;              ///< passes
  std::size_t mem_limit_bytes = 64u << 20;  ///< memory per hash [bytes]
};

/// Calls sodium_init() (once; safe from any thread). Throws std::runtime_error
/// when libsodium cannot start (no entropy source).
void init_sodium();

/// An Argon2id string ("$argon2id$v=19$m=...") with a fresh random salt.
/// Throws std::runtime_error when libsodium cannot get the memory.
std::string hash_password(std::string_view password, const PasswordHashParams& p);
/// True when `password` is the one `hash` was made from (constant time in
/// the password; false for a string that is not an Argon2 hash).
bool verify_password(const std::string& hash, std::string_view password);
/// True when `hash` was made with other work factors than `p` (rehash it at
/// the next login).
bool needs_rehash(const std::string& hash, const PasswordHashParams& p);

/// 32 random bytes (256 bits, libsodium's getrandom()), base64url without
/// padding: 43 characters. A login session's or a script's token.
std::string new_token();
/// What is stored of a token: "b2b:" + hex BLAKE2b-256. A fast hash is
/// enough for 256 random bits (nothing to guess); a copied database holds
/// no token that works.
std::string hash_token(std::string_view token);
/// A one-time secret a person types from a terminal into a phone: 16
/// characters of Crockford's base32 (80 bits), in groups of four.
std::string new_setup_secret();
/// Equal in time independent of where they differ (sodium_memcmp), false
/// for different lengths.
bool equal_secrets(std::string_view a, std::string_view b);

}  // namespace we::server
