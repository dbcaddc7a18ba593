#include "db/user_repository.hpp"

#include <gtest/gtest.h>

#include "db/migrations.hpp"
#include "tests/db/scalar_query.hpp"
#include "tests/test_paths.hpp"

namespace we::db {
namespace {

using test_util::count;

struct Users {
  Users() : db(dir.path() / "u.db") { migrate(db); }
  test::TempDir dir;
  Database db;
};

TEST(UserRepository, UsersRoundTripAndNamesAreUnique) {
  Users u;
  UserRepository users(u.db);
  const auto id = users.add("ana", "$argon2id$v=19$m=65536,t=2,p=1$c2FsdA$aGFzaA", Role::kOperator);
  ASSERT_TRUE(id);
  EXPECT_FALSE(users.add("ana", "$argon2id$other", Role::kAdmin));  // taken: a value, not a throw
  const auto ana = users.find("ana");
  ASSERT_TRUE(ana);
  EXPECT_EQ(ana->id, *id);
  EXPECT_EQ(ana->role, Role::kOperator);
  EXPECT_EQ(ana->password_hash, "$argon2id$v=19$m=65536,t=2,p=1$c2FsdA$aGFzaA");
  EXPECT_FALSE(ana->created_utc.empty());
  ASSERT_TRUE(users.add("bo", "$argon2id$bo", Role::kViewer));
  ASSERT_EQ(users.list().size(), 2u);
  EXPECT_EQ(users.list()[0].name, "ana");
  EXPECT_TRUE(users.set_role("bo", Role::kAdmin));
  EXPECT_EQ(users.find("bo")->role, Role::kAdmin);
  EXPECT_TRUE(users.set_password_hash("bo", "$argon2id$new"));
  EXPECT_EQ(users.find("bo")->password_hash, "$argon2id$new");
  EXPECT_FALSE(users.set_role("nobody", Role::kAdmin));
  EXPECT_FALSE(users.find("nobody"));
  EXPECT_THROW(users.add("", "$argon2id$x", Role::kViewer), std::invalid_argument);
  EXPECT_THROW(users.add("cy", "", Role::kViewer), std::invalid_argument);
  EXPECT_EQ(parse_role("operator"), Role::kOperator);
  EXPECT_FALSE(parse_role("root"));
}

TEST(UserRepository, ATokenNamesItsUserUntilItExpiresOrIsRevoked) {
  Users u;
  UserRepository users(u.db);
  const auto ana = *users.add("ana", "$argon2id$a", Role::kOperator);
  const double now = 1.8e9;
  const auto token = users.add_token(ana, "sha256:abc", now + 3600);
  const auto found = users.user_of_token("sha256:abc", now);
  ASSERT_TRUE(found);
  EXPECT_EQ(found->name, "ana");
  EXPECT_EQ(found->role, Role::kOperator);
  EXPECT_FALSE(users.user_of_token("sha256:abc", now + 3601));  // expired
  EXPECT_FALSE(users.user_of_token("sha256:zzz", now));         // unknown
  EXPECT_TRUE(users.revoke_token(token));
  EXPECT_FALSE(users.revoke_token(token));  // already
  EXPECT_FALSE(users.user_of_token("sha256:abc", now));
  ASSERT_EQ(users.tokens_of(ana).size(), 1u);
  EXPECT_TRUE(users.tokens_of(ana)[0].revoked);
  users.add_token(ana, "sha256:old", now - 10);
  EXPECT_EQ(users.purge_expired_tokens(now), 1);
  EXPECT_EQ(count(u.db, "SELECT count(*) FROM tokens WHERE token_hash = 'sha256:old'"), 0);
  // A user removed takes its tokens along.
  users.add_token(ana, "sha256:live", now + 60);
  EXPECT_TRUE(users.remove("ana"));
  EXPECT_FALSE(users.remove("ana"));
  EXPECT_EQ(count(u.db, "SELECT count(*) FROM tokens"), 0);
  // Token hashes are unique: the same hash twice is a database error.
  const auto bo = *users.add("bo", "$argon2id$b", Role::kViewer);
  users.add_token(bo, "sha256:same", now + 60);
  EXPECT_THROW(users.add_token(bo, "sha256:same", now + 60), DbError);
}

TEST(UserRepository, AFoundTokenSaysItsKindExpiryAndOwnerAndAUsersTokensAreRevokedTogether) {
  Users u;
  UserRepository users(u.db);
  EXPECT_EQ(users.count(), 0);
  const auto ana = *users.add("ana", "$argon2id$a", Role::kAdmin);
  const auto bo = *users.add("bo", "$argon2id$b", Role::kViewer);
  EXPECT_EQ(users.count(), 2);
  const double now = 1.8e9;
  const auto session = users.add_token(ana, "h:s", now + 3600.25, TokenKind::kSession, "login");
  const auto script = users.add_token(ana, "h:t", now + 86400, TokenKind::kScript, "laptop");
  users.add_token(bo, "h:b", now + 60);
  const auto found = users.find_token("h:s", now);
  ASSERT_TRUE(found);
  EXPECT_EQ(found->token_id, session);
  EXPECT_EQ(found->kind, TokenKind::kSession);
  EXPECT_EQ(found->user.name, "ana");
  EXPECT_NEAR(found->expires_unix_s, now + 3600.25, 0.01);
  const auto row = users.token(script);
  ASSERT_TRUE(row);
  EXPECT_EQ(row->label, "laptop");
  EXPECT_EQ(row->user_name, "ana");
  EXPECT_EQ(row->last_used_utc, "");
  users.touch_token(script, now);
  EXPECT_EQ(users.token(script)->last_used_utc.substr(0, 10), "2027-01-15");
  EXPECT_EQ(users.all_tokens().size(), 3u);
  EXPECT_EQ(users.revoke_tokens_of(ana), 2);
  EXPECT_FALSE(users.find_token("h:s", now));
  EXPECT_FALSE(users.find_token("h:t", now));
  EXPECT_TRUE(users.find_token("h:b", now));  // another user's stays
  EXPECT_EQ(users.revoke_tokens_of(ana), 0);
}

}  // namespace
}  // namespace we::db
