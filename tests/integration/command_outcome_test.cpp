// What became of a command, through the running server: the REST reply
// carries the command's id and the loop's outcome (applied or refused with
// the reason), and the same outcome reaches the WebSocket under that id.
// Also the lift maintenance routes, which are such commands.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <thread>

#include "tests/integration/logged_in_server.hpp"

namespace we::server {
namespace {

class CommandOutcomes : public LoggedInServer {
 protected:
  json status() { return json::parse(as(viewer_, http::verb::get, "/api/v1/status").body); }
  /// Polls telemetry until `done` holds or `timeout_s` of wall time passes.
  template <typename Pred>
  bool wait_for(Pred done, double timeout_s = 20.0) {
    const auto until = std::chrono::steady_clock::now() +
                       std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                           std::chrono::duration<double>(timeout_s));
    while (std::chrono::steady_clock::now() < until) {
      if (done(status())) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return false;
  }
  bool standing(const json& s) {
    return s["robot_mode"] == "idle" && std::abs(s["twist"]["vx_mps"].get<double>()) < 0.01 &&
           std::abs(s["twist"]["wz_rps"].get<double>()) < 0.01;
  }
  /// The next command outcome on the socket, skipping everything else.
  static json outcome_of(WsClient& ws, std::uint64_t id) {
    for (;;) {
      const auto m = ws.next_of("command");
      if (m["id"] == id) return m;
    }
  }
};

TEST_F(CommandOutcomes, ARefusalOnTheLoopIs409WithTheIdAndTheReasonAndReachesTheWebSocket) {
  start();
  WsClient ws(port_, viewer_);
  ws.next_of("hello");
  // The shipped config drives the demo route from the start (and the lift
  // homes first): the loop refuses a closure that RobotHandle::post queued.
  const auto r = as(operator_, http::verb::post, "/api/v1/robot/sample", "{}");
  ASSERT_EQ(r.status, 409u) << r.body;
  EXPECT_EQ(r.content_type, "application/problem+json");
  const auto body = json::parse(r.body);
  ASSERT_TRUE(body["command_id"].is_number_unsigned()) << r.body;
  EXPECT_GT(body["command_id"].get<std::uint64_t>(), 0u);
  EXPECT_EQ(body["outcome"], "refused");
  EXPECT_NE(body["detail"].get<std::string>().find("sampling refused: the "), std::string::npos)
      << r.body;
  const auto m = outcome_of(ws, body["command_id"].get<std::uint64_t>());
  EXPECT_EQ(m["outcome"], "refused");
  EXPECT_EQ(m["accepted"], false);
  EXPECT_EQ(m["message"], body["detail"]);

  // With no mission there is nothing to abort: refused, not "queued".
  const auto abort = as(operator_, http::verb::post, "/api/v1/missions/abort");
  EXPECT_EQ(abort.status, 409u) << abort.body;
  EXPECT_NE(abort.body.find("no mission is running"), std::string::npos) << abort.body;
}

TEST_F(CommandOutcomes, AnAppliedCommandIs200WithItsIdAndIdsIncrease) {
  start();
  const auto stop = as("-", http::verb::post, "/api/v1/robot/estop");
  ASSERT_EQ(stop.status, 200u) << stop.body;
  const auto a = json::parse(stop.body);
  EXPECT_EQ(a["outcome"], "accepted");
  EXPECT_EQ(a["accepted"], true);
  EXPECT_TRUE(a["sim_time_s"].is_number());
  EXPECT_TRUE(wait_for([](const json& s) { return s["robot_mode"] == "estop"; }, 2.0));
  const auto release = as(operator_, http::verb::post, "/api/v1/robot/estop/release");
  ASSERT_EQ(release.status, 200u) << release.body;
  EXPECT_GT(json::parse(release.body)["id"].get<std::uint64_t>(), a["id"].get<std::uint64_t>());
  // A command that takes no body refuses one instead of ignoring it.
  const auto with_body =
      as(operator_, http::verb::post, "/api/v1/robot/navigate/cancel", R"({"now": true})");
  EXPECT_EQ(with_body.status, 400u) << with_body.body;
}

// A stored mission run from the store's thread is a robot command like the
// others (it answered a bare 202 whatever the robot then decided).
TEST_F(CommandOutcomes, AStoredMissionsRunIsAnsweredWithTheLoopsOutcome) {
  start();
  const auto stored = as(operator_, http::verb::post, "/api/v1/missions",
                         R"({"name": "one ring", "rings": ["R1"], "closure_s": 60})");
  ASSERT_EQ(stored.status, 201u) << stored.body;
  const auto id = json::parse(stored.body)["id"].get<std::int64_t>();
  const std::string run = "/api/v1/missions/" + std::to_string(id) + "/run";
  const auto first = as(operator_, http::verb::post, run);
  ASSERT_EQ(first.status, 200u) << first.body;
  const auto a = json::parse(first.body);
  EXPECT_EQ(a["outcome"], "accepted");
  EXPECT_EQ(a["mission_id"], id);
  EXPECT_GT(a["id"].get<std::uint64_t>(), 0u);
  const auto second = as(operator_, http::verb::post, run);
  ASSERT_EQ(second.status, 409u) << second.body;
  const auto b = json::parse(second.body);
  EXPECT_EQ(b["outcome"], "refused");
  EXPECT_GT(b["command_id"].get<std::uint64_t>(), a["id"].get<std::uint64_t>());
  ASSERT_EQ(as(operator_, http::verb::post, "/api/v1/missions/abort").status, 200u);
}

TEST_F(CommandOutcomes, WithNoWaitTheAnswerIs202AndTheOutcomeFollowsOnTheWebSocket) {
  start({"server.command_reply_timeout_s=0"});
  WsClient ws(port_, viewer_);
  ws.next_of("hello");
  const auto r = as(operator_, http::verb::post, "/api/v1/robot/sample", "{}");
  ASSERT_EQ(r.status, 202u) << r.body;
  const auto queued = json::parse(r.body);
  EXPECT_EQ(queued["outcome"], "queued");
  const auto m = outcome_of(ws, queued["id"].get<std::uint64_t>());
  EXPECT_EQ(m["outcome"], "refused");
  EXPECT_NE(m["message"].get<std::string>().find("sampling refused"), std::string::npos);
}

TEST_F(CommandOutcomes,
       TheLiftMovesForMaintenanceOnlyWhileTheRobotStandsAndNothingDrivesWhileItIsDown) {
  start({"robot.loop.executor.sim_speed=10"});
  // Driving the demo route: refused, with the reason.
  auto r = as(operator_, http::verb::post, "/api/v1/robot/lift/lower");
  ASSERT_EQ(r.status, 409u) << r.body;
  EXPECT_NE(r.body.find("lift lower refused: the robot is demo"), std::string::npos) << r.body;
  EXPECT_EQ(as(viewer_, http::verb::post, "/api/v1/robot/lift/lower").status, 403u);
  EXPECT_EQ(as(operator_, http::verb::post, "/api/v1/robot/lift/sideways").status, 404u);

  ASSERT_EQ(as(operator_, http::verb::post, "/api/v1/robot/demo", R"({"enabled": false})").status,
            200u);
  ASSERT_TRUE(
      wait_for([&](const json& s) { return standing(s) && s["lift"]["state"] == "home_locked"; }));
  r = as(operator_, http::verb::post, "/api/v1/robot/lift/lower");
  ASSERT_EQ(r.status, 200u) << r.body;
  ASSERT_TRUE(wait_for([](const json& s) {
    return s["lift"]["state"] == "contact" || s["lift"]["state"] == "sealed";
  })) << status()["lift"].dump();
  // The chamber is down: driving is refused with the reason, and nothing moves.
  const double x0 = status()["pose"]["x_m"].get<double>();
  r = as(operator_, http::verb::post, "/api/v1/robot/navigate",
         R"({"goal": {"x_m": 8.0, "y_m": 8.0, "yaw_rad": 0.0}})");
  EXPECT_EQ(r.status, 409u) << r.body;
  EXPECT_NE(r.body.find("the chamber is down"), std::string::npos) << r.body;
  r = as(operator_, http::verb::post, "/api/v1/robot/demo", R"({"enabled": true})");
  EXPECT_EQ(r.status, 409u) << r.body;
  EXPECT_NE(r.body.find("raise it first"), std::string::npos) << r.body;
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const auto down = status();
  EXPECT_LT(std::abs(down["pose"]["x_m"].get<double>() - x0), 0.01) << down["pose"].dump();
  EXPECT_NE(down["lift"]["state"], "home_locked");
  EXPECT_EQ(down["robot_mode"], "idle");
  r = as(operator_, http::verb::post, "/api/v1/robot/lift/raise");
  ASSERT_EQ(r.status, 200u) << r.body;
  EXPECT_TRUE(wait_for([](const json& s) { return s["lift"]["state"] == "home_locked"; }))
      << status()["lift"].dump();
  // Raising what is up is refused by the lift itself.
  r = as(operator_, http::verb::post, "/api/v1/robot/lift/raise");
  EXPECT_EQ(r.status, 409u) << r.body;
  EXPECT_NE(r.body.find("nothing to raise"), std::string::npos) << r.body;
  EXPECT_EQ(as(operator_, http::verb::post, "/api/v1/robot/lift/home").status, 200u);
}

}  // namespace
}  // namespace we::server
