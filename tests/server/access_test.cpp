#include "server/api/access.hpp"

#include <gtest/gtest.h>

namespace we::server {
namespace {

Request make(http::verb verb, const std::string& target) {
  Request req{verb, target, 11};
  return req;
}

TEST(Access, TheTableGivesEachRouteItsLeastRoleAndNewChangesAreOperators) {
  using http::verb;
  EXPECT_EQ(required_access(make(verb::get, "/healthz"), false), Access::kPublic);
  EXPECT_EQ(required_access(make(verb::get, "/"), false), Access::kPublic);
  EXPECT_EQ(required_access(make(verb::get, "/runs/12/report"), false), Access::kPublic);
  EXPECT_EQ(required_access(make(verb::post, "/api/v1/auth/login"), false), Access::kPublic);
  EXPECT_EQ(required_access(make(verb::post, "/api/v1/robot/estop"), false), Access::kPublic);
  EXPECT_EQ(required_access(make(verb::post, "/api/v1/robot/estop"), true), Access::kViewer);
  EXPECT_EQ(required_access(make(verb::post, "/api/v1/robot/estop/release"), false),
            Access::kOperator);
  EXPECT_EQ(required_access(make(verb::get, "/api/v1/status?x=1"), false), Access::kViewer);
  EXPECT_EQ(required_access(make(verb::head, "/api/v1/runs"), false), Access::kViewer);
  EXPECT_EQ(required_access(make(verb::get, "/api/v1/ws"), false), Access::kViewer);
  EXPECT_EQ(required_access(make(verb::post, "/api/v1/auth/logout"), false), Access::kViewer);
  EXPECT_EQ(required_access(make(verb::delete_, "/api/v1/auth/tokens/3"), false), Access::kViewer);
  EXPECT_EQ(required_access(make(verb::get, "/api/v1/users"), false), Access::kAdmin);
  EXPECT_EQ(required_access(make(verb::put, "/api/v1/users/ana"), false), Access::kAdmin);
  EXPECT_EQ(required_access(make(verb::post, "/api/v1/some/new/route"), false), Access::kOperator);
  EXPECT_EQ(required_access(make(verb::delete_, "/api/v1/missions/1"), false), Access::kOperator);
  // A path that only starts like a public one is not public.
  EXPECT_EQ(required_access(make(verb::post, "/api/v1/auth/login2"), false), Access::kOperator);
  EXPECT_EQ(required_access(make(verb::post, "/api/v1/robot/estopx"), false), Access::kOperator);
}

TEST(Access, ATokenComesFromTheBearerHeaderElseTheSessionCookie) {
  auto req = make(http::verb::get, "/api/v1/status");
  EXPECT_EQ(request_token(req), "");
  req.set(http::field::cookie, "theme=dark; wetexplorer_session=abc123 ; other=1");
  EXPECT_EQ(request_token(req), "abc123");
  req.set(http::field::authorization, "Bearer  xyz ");
  EXPECT_EQ(request_token(req), "xyz");
  req.set(http::field::authorization, "Basic Zm9vOmJhcg==");
  EXPECT_EQ(request_token(req), "abc123");
  req.set(http::field::cookie, "wetexplorer_sessionx=no");
  EXPECT_EQ(request_token(req), "");
}

TEST(Access, RolesRankViewerOperatorAdmin) {
  Caller nobody{std::nullopt, "10.0.0.1"};
  EXPECT_TRUE(nobody.has(Access::kPublic));
  EXPECT_FALSE(nobody.has(Access::kViewer));
  Caller op{Principal{1, "olga", db::Role::kOperator, 2, db::TokenKind::kSession, 0}, "10.0.0.2"};
  EXPECT_TRUE(op.has(Access::kViewer));
  EXPECT_TRUE(op.has(Access::kOperator));
  EXPECT_FALSE(op.has(Access::kAdmin));
  EXPECT_EQ(op.describe(), "olga (operator) from 10.0.0.2");
  EXPECT_EQ(nobody.describe(), "anonymous from 10.0.0.1");
  const auto refused = refuse_access(make(http::verb::get, "/api/v1/users"), op, Access::kAdmin);
  ASSERT_TRUE(refused);
  EXPECT_EQ(refused->result(), http::status::forbidden);
  const auto anon = refuse_access(make(http::verb::get, "/api/v1/status"), nobody, Access::kViewer);
  ASSERT_TRUE(anon);
  EXPECT_EQ(anon->result(), http::status::unauthorized);
  EXPECT_NE((*anon)[http::field::www_authenticate], "");
}

}  // namespace
}  // namespace we::server
