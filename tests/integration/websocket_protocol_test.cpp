// The WebSocket protocol v1 (docs/websocket.md) through the running server:
// channels, subscriptions, acknowledgements, teleop with its dead-man, the
// e-stop before a login.
#include <gtest/gtest.h>

#include <thread>

#include "tests/integration/logged_in_server.hpp"

namespace we::server {
namespace {

class WebSocketV1 : public LoggedInServer {
 protected:
  json status() { return json::parse(as(viewer_, http::verb::get, "/api/v1/status").body); }
  /// The left motor's measured speed [r/min].
  double left_rpm() { return status()["motors"]["left_rpm"].get<double>(); }
};

TEST_F(WebSocketV1, TheHelloListsTheChannelsAndTheSubprotocolIsNamedBack) {
  start();
  net::io_context ioc;
  websocket::stream<beast::tcp_stream> ws(ioc);
  beast::get_lowest_layer(ws).connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), port_));
  const std::string token = viewer_;
  ws.set_option(websocket::stream_base::decorator([token](websocket::request_type& req) {
    req.set(http::field::authorization, "Bearer " + token);
    req.set(http::field::sec_websocket_protocol, "other.v0, wetexplorer.v1");
  }));
  websocket::response_type res;
  ws.handshake(res, "127.0.0.1:" + std::to_string(port_), "/api/v1/ws");
  EXPECT_EQ(res[http::field::sec_websocket_protocol], "wetexplorer.v1");
  beast::flat_buffer buf;
  ws.read(buf);
  const auto hello = json::parse(beast::buffers_to_string(buf.data()));
  EXPECT_EQ(hello["type"], "hello");
  EXPECT_EQ(hello["protocol"], "wetexplorer.v1");
  EXPECT_EQ(hello["channels"], json({"telemetry", "events", "mission", "gas", "costmap"}));
  EXPECT_EQ(hello["subscribed"], json({"telemetry", "events"}));
  EXPECT_EQ(hello["teleop_deadman_ms"], 300);

  // A client that asks only for another protocol is refused.
  websocket::stream<beast::tcp_stream> other(ioc);
  beast::get_lowest_layer(other).connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), port_));
  other.set_option(websocket::stream_base::decorator([token](websocket::request_type& req) {
    req.set(http::field::authorization, "Bearer " + token);
    req.set(http::field::sec_websocket_protocol, "other.v0");
  }));
  beast::error_code ec;
  other.handshake("127.0.0.1:" + std::to_string(port_), "/api/v1/ws", ec);
  EXPECT_TRUE(ec);
}

TEST_F(WebSocketV1, AChannelLeftSendsNothingAfterItsAckAndAJoinedOneStarts) {
  start({"robot.loop.executor.sim_speed=20"});
  WsClient ws(port_, operator_);
  ws.next_of("hello");
  ws.next_of("telemetry");
  ws.send({{"type", "unsubscribe"}, {"channels", {"telemetry"}}, {"id", 1}});
  auto a = ws.next_of("ack");
  EXPECT_EQ(a["id"], 1);
  EXPECT_EQ(a["ok"], true);
  EXPECT_EQ(a["subscribed"], json({"events"}));
  ws.send({{"type", "ping"}, {"id", 2}});
  for (;;) {
    const auto m = ws.next();
    ASSERT_NE(m["type"], "telemetry") << "telemetry after its channel was left";
    if (m["type"] == "pong") {
      EXPECT_EQ(m["id"], 2);
      break;
    }
  }
  ws.send({{"type", "subscribe"}, {"channels", {"mission", "gas"}}, {"id", "m"}});
  a = ws.next_of("ack");
  EXPECT_EQ(a["id"], "m");
  EXPECT_EQ(a["subscribed"], json({"events", "mission", "gas"}));
  ws.send({{"type", "subscribe"}, {"channels", {"weather"}}, {"id", 4}});
  a = ws.next_of("ack");
  EXPECT_EQ(a["ok"], false);
  EXPECT_NE(a["message"].get<std::string>().find("weather"), std::string::npos);

  // A one-ring mission: its state on the mission channel, then the
  // closure's analyzer records on the gas channel, in time order.
  const auto run = as(operator_, http::verb::post, "/api/v1/missions/run",
                      R"({"rings": ["R1"], "closure_s": 40, "dead_band_s": 5})");
  ASSERT_EQ(run.status, 200u) << run.body;
  bool mission = false;
  int gas = 0;
  double last_t = -1.0;
  for (int i = 0; i < 20000 && gas < 5; ++i) {
    const auto m = ws.next();
    ASSERT_NE(m["type"], "telemetry");
    if (m["type"] == "mission" && m["mission"].is_object()) mission = true;
    if (m["type"] == "gas") {
      EXPECT_EQ(m["ring"], "R1");
      EXPECT_GE(m["t_s"].get<double>(), last_t);
      // The LI-7810 says CO2 and CH4, the LI-7820 N2O.
      EXPECT_TRUE((m["co2_ppm"].is_number() && m["co2_ppm"].get<double>() > 300.0) ||
                  (m["n2o_ppb"].is_number() && m["n2o_ppb"].get<double>() > 250.0))
          << m.dump();
      EXPECT_TRUE(m["analyzer"].is_string()) << m.dump();
      last_t = m["t_s"].get<double>();
      ++gas;
    }
  }
  EXPECT_TRUE(mission);
  EXPECT_EQ(gas, 5);
}

TEST_F(WebSocketV1, TeleopDrivesAndStopsWhenTheTwistsStop) {
  // The robot's own dead-man is made long, so what stops it is the socket's.
  start({"robot.teleop.timeout_s=60"});
  WsClient ws(port_, operator_);
  ws.next_of("hello");
  ws.send({{"type", "teleop"}, {"vx_mps", 0.2}, {"wz_rps", 0.0}, {"id", 1}});
  EXPECT_EQ(ws.next_of("ack")["ok"], true);
  for (int i = 0; i < 8; ++i) {
    ws.send({{"type", "teleop"}, {"vx_mps", 0.2}, {"wz_rps", 0.0}});
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  EXPECT_EQ(status()["robot_mode"], "teleop");
  const double driving = std::abs(left_rpm());
  EXPECT_GT(driving, 100.0);
  // Let go: the 300 ms dead-man commands zero and the tracks stop (the
  // velocity loop brakes them); without it they would run for 60 s.
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));
  EXPECT_LT(std::abs(left_rpm()), 0.05 * driving);

  // Drive again, then drop the socket mid-drive: zero at once.
  for (int i = 0; i < 4; ++i) {
    ws.send({{"type", "teleop"}, {"vx_mps", 0.2}, {"wz_rps", 0.0}});
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  EXPECT_GT(std::abs(left_rpm()), 0.5 * driving);
  beast::get_lowest_layer(ws.ws).socket().close();
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));
  EXPECT_LT(std::abs(left_rpm()), 0.05 * driving);

  // A viewer cannot drive; a bad twist is refused with the reason.
  WsClient viewer(port_, viewer_);
  viewer.next_of("hello");
  viewer.send({{"type", "teleop"}, {"vx_mps", 0.2}, {"wz_rps", 0.0}, {"id", 9}});
  const auto refused = viewer.next_of("ack");
  EXPECT_EQ(refused["ok"], false);
  EXPECT_NE(refused["message"].get<std::string>().find("operator"), std::string::npos);
  WsClient op(port_, operator_);
  op.next_of("hello");
  op.send({{"type", "teleop"}, {"vx_mps", 9.0}, {"wz_rps", 0.0}, {"id", 3}});
  const auto fast = op.next_of("ack");
  EXPECT_EQ(fast["ok"], false);
  EXPECT_NE(fast["message"].get<std::string>().find("at most"), std::string::npos);
  EXPECT_TRUE(stored_event("control", "olga (operator) from 127.0.0.1: websocket teleop"));
}

// A twist's ack is the loop's word on it, not the queue's: while e-stopped
// the loop refuses it (it was acknowledged "queued" before).
TEST_F(WebSocketV1, ATeleopAckSaysWhatTheLoopMadeOfTheTwist) {
  start();
  WsClient ws(port_, operator_);
  ws.next_of("hello");
  ws.send({{"type", "teleop"}, {"vx_mps", 0.1}, {"wz_rps", 0.0}, {"id", 1}});
  const auto applied = ws.next_of("ack");
  EXPECT_EQ(applied["ok"], true) << applied.dump();
  EXPECT_GT(applied["command_id"].get<std::uint64_t>(), 0u);
  ws.send({{"type", "estop"}, {"id", 2}});
  EXPECT_EQ(ws.next_of("ack")["ok"], true);
  ws.send({{"type", "teleop"}, {"vx_mps", 0.1}, {"wz_rps", 0.0}, {"id", 3}});
  const auto refused = ws.next_of("ack");
  EXPECT_EQ(refused["id"], 3);
  EXPECT_EQ(refused["ok"], false) << refused.dump();
  EXPECT_NE(refused["message"].get<std::string>().find("estop"), std::string::npos)
      << refused.dump();
}

TEST_F(WebSocketV1, TheEStopWorksOverTheSocketBeforeAnyLogin) {
  start();
  WsClient ws(port_, "-");
  EXPECT_EQ(ws.next()["type"], "auth_required");
  ws.send({{"type", "estop"}, {"id", 5}});
  const auto a = ws.next_of("ack");
  EXPECT_EQ(a["id"], 5);
  EXPECT_EQ(a["ok"], true);
  for (int i = 0; i < 40 && robot_mode() != "estop"; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_EQ(robot_mode(), "estop");
  // Still nothing else before a login.
  ws.send({{"type", "ping"}});
  beast::error_code ec;
  ws.ws.read(ws.buf, ec);
  EXPECT_EQ(ec, websocket::error::closed);
}

TEST_F(WebSocketV1, AClientTooFarBehindIsClosedWith4001AndTheOthersGetEveryEvent) {
  start({"server.ws_queue_limit=64", "server.ws_send_buffer_bytes=4096"});
  // A client that reads nothing, with a tiny receive buffer: the server's
  // socket fills, then its queue.
  net::io_context ioc;
  websocket::stream<beast::tcp_stream> slow(ioc);
  auto& sock = beast::get_lowest_layer(slow).socket();
  sock.open(tcp::v4());
  sock.set_option(net::socket_base::receive_buffer_size(1024));
  sock.connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), port_));
  const std::string token = viewer_;
  slow.set_option(websocket::stream_base::decorator([token](websocket::request_type& req) {
    req.set(http::field::authorization, "Bearer " + token);
  }));
  slow.handshake("127.0.0.1:" + std::to_string(port_), "/api/v1/ws");
  WsClient reader(port_, viewer_);
  reader.next_of("hello");
  reader.send({{"type", "unsubscribe"}, {"channels", {"telemetry"}}, {"id", 1}});
  reader.next_of("ack");
  // Every POST is a control event; the reader keeps up, the slow one does not.
  constexpr int kPosts = 300;
  int control = 0;
  for (int i = 0; i < kPosts; ++i) {
    ASSERT_EQ(as(operator_, http::verb::post, "/api/v1/robot/navigate/cancel").status, 200u);
    for (;;) {
      const auto m = reader.next();
      if (m["type"] == "event" && m["kind"] == "control") {
        ++control;
        break;
      }
    }
  }
  EXPECT_EQ(control, kPosts);  // the reader missed none
  // The slow one was closed as too slow (it reads its backlog, then the close).
  beast::flat_buffer buf;
  beast::error_code ec;
  int read = 0;
  for (; read < 3000 && !ec; ++read) {
    buf.consume(buf.size());
    slow.read(buf, ec);
  }
  EXPECT_EQ(ec, websocket::error::closed) << ec.message();
  EXPECT_EQ(slow.reason().code, 4001);
  EXPECT_EQ(std::string(slow.reason().reason.c_str()), "too slow");
}

}  // namespace
}  // namespace we::server
