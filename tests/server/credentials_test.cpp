#include "server/api/credentials.hpp"

#include <gtest/gtest.h>

#include <set>

namespace we::server {
namespace {

constexpr PasswordHashParams kFast{1, 8192};

TEST(Credentials, APasswordHashIsArgon2idSaltedAndVerifiesOnlyItsPassword) {
  const auto a = hash_password("correct horse battery", kFast);
  const auto b = hash_password("correct horse battery", kFast);
  EXPECT_TRUE(a.starts_with("$argon2id$v=19$")) << a;
  EXPECT_NE(a, b);  // a fresh salt each time
  EXPECT_TRUE(verify_password(a, "correct horse battery"));
  EXPECT_TRUE(verify_password(b, "correct horse battery"));
  EXPECT_FALSE(verify_password(a, "correct horse batterz"));
  EXPECT_FALSE(verify_password(a, ""));
  EXPECT_FALSE(verify_password("not a hash", "correct horse battery"));
  EXPECT_FALSE(verify_password(std::string(300, '$'), "x"));
  EXPECT_FALSE(needs_rehash(a, kFast));
  EXPECT_TRUE(needs_rehash(a, PasswordHashParams{}));  // the default work factors are larger
}

TEST(Credentials, TokensAre256RandomBitsAndOnlyTheirHashIsKept) {
  std::set<std::string> seen;
  for (int i = 0; i < 200; ++i) {
    const auto t = new_token();
    EXPECT_EQ(t.size(), 43u);
    EXPECT_EQ(
        t.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789-_"),
        std::string::npos)
        << t;
    EXPECT_TRUE(seen.insert(t).second);
  }
  const auto h = hash_token("abc");
  EXPECT_EQ(h, hash_token("abc"));
  EXPECT_NE(h, hash_token("abd"));
  EXPECT_TRUE(h.starts_with("b2b:"));
  EXPECT_EQ(h.size(), 4u + 64u);
  EXPECT_EQ(h.find("abc"), std::string::npos);
}

TEST(Credentials, TheSetupSecretIsGroupedCrockfordBase32) {
  const auto s = new_setup_secret();
  ASSERT_EQ(s.size(), 19u);
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (i % 5 == 4) {
      EXPECT_EQ(s[i], '-');
    } else {
      EXPECT_NE(std::string("0123456789ABCDEFGHJKMNPQRSTVWXYZ").find(s[i]), std::string::npos) << s;
    }
  }
  EXPECT_NE(s, new_setup_secret());
  EXPECT_TRUE(equal_secrets("abc", "abc"));
  EXPECT_FALSE(equal_secrets("abc", "abd"));
  EXPECT_FALSE(equal_secrets("abc", "abcd"));
}

}  // namespace
}  // namespace we::server
