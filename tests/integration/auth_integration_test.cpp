// Logins, roles and tokens through the running server: real HTTP and
// WebSocket over loopback, a real SQLite file, the twin behind it.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <nlohmann/json.hpp>
#include <thread>

#include "server/app.hpp"
#include "server/app_config.hpp"
#include "tests/integration/http_client.hpp"
#include "tests/integration/logged_in_server.hpp"
#include "tests/test_paths.hpp"

namespace we::server {
namespace {

using namespace we::test::http_client;
using nlohmann::json;

class Auth : public LoggedInServer {};

struct Route {
  http::verb verb;
  const char* target;
  const char* body;
  const char* least;  ///< the lowest role that gets past the access table
};

// Every route the server has, with the lowest role it asks for. A route
// whose handler then refuses the body (400, 404, 409) still counts as
// passed: what is checked is that nobody below its role gets in, and that
// its role does.
const Route kRoutes[] = {
    {http::verb::get, "/api/v1/status", "", "viewer"},
    {http::verb::get, "/api/v1/site", "", "viewer"},
    {http::verb::get, "/api/v1/robot/navigation/path", "", "viewer"},
    {http::verb::get, "/api/v1/runs", "", "viewer"},
    {http::verb::get, "/api/v1/fluxes", "", "viewer"},
    {http::verb::get, "/api/v1/samples", "", "viewer"},
    {http::verb::get, "/api/v1/events", "", "viewer"},
    {http::verb::get, "/api/v1/poses", "", "viewer"},
    {http::verb::get, "/api/v1/exports/fluxes.csv", "", "viewer"},
    {http::verb::get, "/api/v1/missions", "", "viewer"},
    {http::verb::get, "/api/v1/schedules", "", "viewer"},
    {http::verb::get, "/api/v1/auth/tokens", "", "viewer"},
    {http::verb::post, "/api/v1/auth/tokens", R"({"label": "x"})", "viewer"},
    {http::verb::post, "/api/v1/robot/estop/release", "", "operator"},
    {http::verb::post, "/api/v1/robot/demo", R"({"enabled": false})", "operator"},
    {http::verb::post, "/api/v1/robot/sample", "", "operator"},
    {http::verb::post, "/api/v1/robot/navigate", R"({"ring": "R1"})", "operator"},
    {http::verb::post, "/api/v1/robot/navigate/cancel", "", "operator"},
    {http::verb::post, "/api/v1/plan", R"({"ring": "R1"})", "operator"},
    {http::verb::post, "/api/v1/missions/run", R"({"rings": ["NOPE"]})", "operator"},
    {http::verb::post, "/api/v1/missions/pause", "", "operator"},
    {http::verb::post, "/api/v1/missions/resume", "", "operator"},
    {http::verb::post, "/api/v1/missions/abort", "", "operator"},
    {http::verb::post, "/api/v1/rings/teach", R"({"name": ""})", "operator"},
    {http::verb::post, "/api/v1/missions", R"({"name": ""})", "operator"},
    {http::verb::post, "/api/v1/schedules", R"({"name": ""})", "operator"},
    {http::verb::delete_, "/api/v1/schedules/999", "", "operator"},
    {http::verb::get, "/api/v1/users", "", "admin"},
    {http::verb::post, "/api/v1/users", R"({"name": "x"})", "admin"},
    {http::verb::get, "/api/v1/users/vic", "", "admin"},
};

TEST_F(Auth, EveryRouteRefusesAnonymousCallersAndRolesBelowItsOwn) {
  start();
  const std::map<std::string, int> rank{{"viewer", 0}, {"operator", 1}, {"admin", 2}};
  const std::pair<const char*, std::string*> roles[] = {
      {"viewer", &viewer_}, {"operator", &operator_}, {"admin", &admin_}};
  for (const auto& r : kRoutes) {
    SCOPED_TRACE(std::string(r.target) + " " + std::string(http::to_string(r.verb)));
    const auto anonymous = as("-", r.verb, r.target, r.body);
    EXPECT_EQ(anonymous.status, 401u) << anonymous.body;
    EXPECT_EQ(anonymous.content_type, "application/problem+json");
    for (const auto& [role, token] : roles) {
      const auto res = as(*token, r.verb, r.target, r.body);
      if (rank.at(role) < rank.at(r.least)) {
        EXPECT_EQ(res.status, 403u) << role << ": " << res.body;
        EXPECT_NE(res.body.find(r.least), std::string::npos) << res.body;
      } else {
        EXPECT_NE(res.status, 401u) << role << ": " << res.body;
        EXPECT_NE(res.status, 403u) << role << ": " << res.body;
      }
    }
  }
  // The public ones answer without a login.
  EXPECT_EQ(as("-", http::verb::get, "/healthz").status, 200u);
  EXPECT_EQ(as("-", http::verb::get, "/api/v1/auth/session").status, 200u);
  // An unknown login route is not some other route (a viewer passes the
  // access table for a GET under /api/v1/auth/ and must find nothing).
  // ("/api/v1/auth/u" is as long as "/api/v1/users/": a handler that cut
  // the user's name off any path would read "vic" here.)
  const auto unknown = as(viewer_, http::verb::get, "/api/v1/auth/uvic");
  EXPECT_EQ(unknown.status, 404u) << unknown.body;
  EXPECT_EQ(unknown.body.find("created_utc"), std::string::npos) << unknown.body;
  // A token nobody issued is as good as none.
  EXPECT_EQ(as("not-a-token", http::verb::get, "/api/v1/status").status, 401u);
}

TEST_F(Auth, ALoginGivesAStrictHttpOnlyCookieThatWorksUntilLogout) {
  start();
  const auto login = as("-", http::verb::post, "/api/v1/auth/login",
                        R"({"user": "olga", "password": "operator password"})");
  ASSERT_EQ(login.status, 200u) << login.body;
  EXPECT_EQ(json::parse(login.body)["role"], "operator");
  EXPECT_FALSE(json::parse(login.body).contains("token"));  // a browser never sees it
  const std::string& c = login.set_cookie;
  EXPECT_NE(c.find("HttpOnly"), std::string::npos) << c;
  EXPECT_NE(c.find("SameSite=Strict"), std::string::npos) << c;
  EXPECT_NE(c.find("Path=/"), std::string::npos) << c;
  const std::string cookie = c.substr(0, c.find(';'));
  ASSERT_TRUE(cookie.starts_with("wetexplorer_session=")) << c;

  auto with_cookie = [&](http::verb verb, const std::string& target, const std::string& body) {
    return request_as("-", port_, verb, target, body, "application/json", "", "", cookie);
  };
  const auto session = json::parse(with_cookie(http::verb::get, "/api/v1/auth/session", "").body);
  EXPECT_EQ(session["authenticated"], true);
  EXPECT_EQ(session["user"], "olga");
  EXPECT_EQ(session["kind"], "session");
  EXPECT_EQ(with_cookie(http::verb::get, "/api/v1/status", "").status, 200u);
  EXPECT_EQ(with_cookie(http::verb::post, "/api/v1/robot/demo", R"({"enabled": false})").status,
            200u);
  // Only a hash of it is stored.
  const std::string token = cookie.substr(cookie.find('=') + 1);
  EXPECT_EQ(sql_text(db_, "SELECT token_hash FROM tokens").find(token), std::string::npos);

  const auto out = with_cookie(http::verb::post, "/api/v1/auth/logout", "");
  EXPECT_EQ(out.status, 204u);
  EXPECT_NE(out.set_cookie.find("Max-Age=0"), std::string::npos) << out.set_cookie;
  EXPECT_EQ(with_cookie(http::verb::get, "/api/v1/status", "").status, 401u);

  const auto wrong =
      as("-", http::verb::post, "/api/v1/auth/login", R"({"user": "olga", "password": "not it"})");
  EXPECT_EQ(wrong.status, 401u);
  const auto nobody = as("-", http::verb::post, "/api/v1/auth/login",
                         R"({"user": "nobody", "password": "not it"})");
  EXPECT_EQ(nobody.status, 401u);
  EXPECT_EQ(json::parse(wrong.body)["detail"], json::parse(nobody.body)["detail"]);  // no hint
  EXPECT_EQ(
      as("-", http::verb::post, "/api/v1/auth/login", R"({"user": "olga", "pass": "x"})").status,
      400u);
}

TEST_F(Auth, TheFirstAdminComesOnlyFromTheOneTimeSecret) {
  start({}, false);
  const std::string secret = app_->setup_secret();
  ASSERT_EQ(secret.size(), 19u) << secret;  // XXXX-XXXX-XXXX-XXXX
  EXPECT_EQ(json::parse(as("-", http::verb::get, "/api/v1/auth/session").body)["setup_required"],
            true);
  const auto wrong =
      as("-", http::verb::post, "/api/v1/auth/setup",
         R"({"secret": "0000-0000-0000-0000", "user": "ada", "password": "admin password"})");
  EXPECT_EQ(wrong.status, 403u) << wrong.body;
  // Typed in lower case without dashes, as a person might.
  std::string typed;
  for (char ch : secret)
    if (ch != '-') typed += static_cast<char>(std::tolower(ch));
  std::this_thread::sleep_for(std::chrono::milliseconds(1100));  // the wrong guess's wait
  const auto made =
      as("-", http::verb::post, "/api/v1/auth/setup",
         json{{"secret", typed}, {"user", "ada"}, {"password", "admin password"}}.dump());
  ASSERT_EQ(made.status, 201u) << made.body;
  EXPECT_EQ(json::parse(made.body)["role"], "admin");
  EXPECT_NE(made.set_cookie.find("wetexplorer_session="), std::string::npos);
  EXPECT_EQ(app_->setup_secret(), "");
  const auto again =
      as("-", http::verb::post, "/api/v1/auth/setup",
         json{{"secret", typed}, {"user", "eve"}, {"password", "another password"}}.dump());
  EXPECT_EQ(again.status, 409u) << again.body;
  EXPECT_EQ(sql_text(db_, "SELECT name || ':' || role FROM users"), "ada:admin\n");
}

TEST_F(Auth, RepeatedWrongPasswordsAreThrottledButTheEStopIsNot) {
  start({"server.auth.login_burst=3", "server.auth.login_per_minute=1"});
  const std::string bad = R"({"user": "olga", "password": "wrong password"})";
  EXPECT_EQ(as("-", http::verb::post, "/api/v1/auth/login", bad).status, 401u);
  // The account now waits a second before its next try.
  auto r = request_as("-", port_, http::verb::post, "/api/v1/auth/login", bad);
  EXPECT_EQ(r.status, 429u) << r.body;
  // After the wait, one more wrong try; the account's wait has doubled to
  // 2 s, so even the right password is refused for now (the address's
  // bucket is LoginThrottle's unit test).
  std::this_thread::sleep_for(std::chrono::milliseconds(1100));
  EXPECT_EQ(as("-", http::verb::post, "/api/v1/auth/login", bad).status, 401u);
  r = as("-", http::verb::post, "/api/v1/auth/login",
         R"({"user": "olga", "password": "operator password"})");
  EXPECT_EQ(r.status, 429u) << r.body;
  // A stranger in the field can still stop the robot, as often as needed.
  for (int i = 0; i < 5; ++i)
    EXPECT_EQ(as("-", http::verb::post, "/api/v1/robot/estop").status, 200u);
  for (int i = 0; i < 40 && robot_mode() != "estop"; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_EQ(robot_mode(), "estop");
  // Releasing it takes an operator.
  EXPECT_EQ(as("-", http::verb::post, "/api/v1/robot/estop/release").status, 401u);
  EXPECT_EQ(as(viewer_, http::verb::post, "/api/v1/robot/estop/release").status, 403u);
  EXPECT_EQ(as(operator_, http::verb::post, "/api/v1/robot/estop/release").status, 200u);
  EXPECT_TRUE(stored_event("control", "anonymous from 127.0.0.1: POST /api/v1/robot/estop -> 200"));
  EXPECT_TRUE(stored_event("control",
                           "olga (operator) from 127.0.0.1: POST "
                           "/api/v1/robot/estop/release -> 200"));
  EXPECT_TRUE(stored_event("control",
                           "vic (viewer) from 127.0.0.1: POST "
                           "/api/v1/robot/estop/release -> 403"));
  EXPECT_TRUE(stored_event("auth", "failed login as 'olga' from 127.0.0.1"));
}

TEST_F(Auth, TheEStopCanBeMadeToAskForALogin) {
  start({"server.auth.estop_requires_login=true"});
  EXPECT_EQ(as("-", http::verb::post, "/api/v1/robot/estop").status, 401u);
  EXPECT_EQ(as(viewer_, http::verb::post, "/api/v1/robot/estop").status, 200u);
}

TEST_F(Auth, ARevokedTokenFailsAtOnceAndItsWebSocketIsClosed) {
  start();
  // A script token of vic's, made through the API.
  const auto made =
      as(viewer_, http::verb::post, "/api/v1/auth/tokens", R"({"label": "logger", "ttl_days": 1})");
  ASSERT_EQ(made.status, 201u) << made.body;
  const auto m = json::parse(made.body);
  const std::string token = m["token"];
  const auto id = m["id"].get<std::int64_t>();
  EXPECT_EQ(as(token, http::verb::get, "/api/v1/status").status, 200u);

  WsClient ws(port_, token);
  const auto hello = ws.next_of("hello");
  EXPECT_EQ(hello["user"], "vic");
  EXPECT_EQ(hello["role"], "viewer");
  ws.next_of("telemetry");

  // Olga cannot see or revoke vic's token; the admin can.
  EXPECT_EQ(as(operator_, http::verb::delete_, "/api/v1/auth/tokens/" + std::to_string(id)).status,
            404u);
  EXPECT_EQ(as(admin_, http::verb::delete_, "/api/v1/auth/tokens/" + std::to_string(id)).status,
            204u);
  EXPECT_EQ(as(token, http::verb::get, "/api/v1/status").status, 401u);
  EXPECT_EQ(as(viewer_, http::verb::get, "/api/v1/status").status, 200u);  // vic's other token
  beast::error_code ec;
  for (int i = 0; i < 200 && !ec; ++i) {
    ws.buf.consume(ws.buf.size());
    ws.ws.read(ws.buf, ec);
  }
  EXPECT_EQ(ec, websocket::error::closed) << ec.message();
  EXPECT_EQ(ws.ws.reason().code, websocket::close_code::policy_error);
  EXPECT_EQ(std::string(ws.ws.reason().reason.c_str()), "token revoked");
}

TEST_F(Auth, AWebSocketWithoutATokenMustSendOneFirst) {
  start();
  {
    WsClient ws(port_, "-");
    EXPECT_EQ(ws.next()["type"], "auth_required");
    ws.send({{"type", "auth"}, {"token", "wrong"}});
    beast::error_code ec;
    ws.ws.read(ws.buf, ec);
    EXPECT_EQ(ec, websocket::error::closed);
    EXPECT_EQ(std::string(ws.ws.reason().reason.c_str()), "authentication failed");
  }
  {
    WsClient ws(port_, "-");
    EXPECT_EQ(ws.next()["type"], "auth_required");
    ws.send({{"type", "ping"}});  // anything else first is refused
    beast::error_code ec;
    ws.ws.read(ws.buf, ec);
    EXPECT_EQ(ec, websocket::error::closed);
  }
  WsClient ws(port_, "-");
  EXPECT_EQ(ws.next()["type"], "auth_required");
  ws.send({{"type", "auth"}, {"token", operator_}});
  const auto hello = ws.next_of("hello");
  EXPECT_EQ(hello["user"], "olga");
  EXPECT_EQ(ws.next_of("telemetry")["type"], "telemetry");
  // A token that does not work is refused on the upgrade itself.
  net::io_context ioc;
  websocket::stream<beast::tcp_stream> bad(ioc);
  beast::get_lowest_layer(bad).connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), port_));
  bad.set_option(websocket::stream_base::decorator(
      [](websocket::request_type& req) { req.set(http::field::authorization, "Bearer nope"); }));
  beast::error_code ec;
  bad.handshake("127.0.0.1:" + std::to_string(port_), "/api/v1/ws", ec);
  EXPECT_TRUE(ec);
}

TEST_F(Auth, AdminsManageUsersAndAChangeEndsThatUsersLogins) {
  start();
  const auto added = as(admin_, http::verb::post, "/api/v1/users",
                        R"({"name": "tom", "role": "viewer", "password": "tom's password"})");
  ASSERT_EQ(added.status, 201u) << added.body;
  EXPECT_EQ(as(admin_, http::verb::post, "/api/v1/users",
               R"({"name": "tom", "role": "viewer", "password": "tom's password"})")
                .status,
            409u);
  EXPECT_EQ(as(admin_, http::verb::post, "/api/v1/users",
               R"({"name": "x y", "role": "viewer", "password": "long enough"})")
                .status,
            400u);
  EXPECT_EQ(as(admin_, http::verb::post, "/api/v1/users",
               R"({"name": "sam", "role": "root", "password": "long enough"})")
                .status,
            400u);
  EXPECT_EQ(as(admin_, http::verb::post, "/api/v1/users",
               R"({"name": "sam", "role": "viewer", "password": "short"})")
                .status,
            400u);
  const auto login = as("-", http::verb::post, "/api/v1/auth/login",
                        R"({"user": "tom", "password": "tom's password", "bearer": true})");
  ASSERT_EQ(login.status, 200u) << login.body;
  const std::string tom = json::parse(login.body)["token"];
  EXPECT_EQ(as(tom, http::verb::post, "/api/v1/robot/demo", R"({"enabled": false})").status, 403u);
  const auto promoted = as(admin_, http::verb::put, "/api/v1/users/tom", R"({"role": "operator"})");
  ASSERT_EQ(promoted.status, 200u) << promoted.body;
  EXPECT_EQ(as(tom, http::verb::get, "/api/v1/status").status, 401u);  // logs in again
  // The last admin stays.
  EXPECT_EQ(as(admin_, http::verb::delete_, "/api/v1/users/ada").status, 409u);
  EXPECT_EQ(as(admin_, http::verb::put, "/api/v1/users/ada", R"({"role": "viewer"})").status, 409u);
  EXPECT_EQ(as(admin_, http::verb::delete_, "/api/v1/users/tom").status, 204u);
  EXPECT_EQ(as(admin_, http::verb::get, "/api/v1/users/tom").status, 404u);
  const auto list = json::parse(as(admin_, http::verb::get, "/api/v1/users").body)["users"];
  EXPECT_EQ(list.size(), 3u);
  EXPECT_TRUE(stored_event("auth", "ada (admin) from 127.0.0.1 removed user 'tom'"));
}

}  // namespace
}  // namespace we::server
