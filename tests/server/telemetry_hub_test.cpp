// The WebSocket hub without sockets: clients are fakes of HubClient.
#include "server/api/telemetry_hub.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <future>
#include <memory>
#include <string>
#include <thread>
#include <vector>

namespace we::server {
namespace {

// A client that leaves the hub when it is destroyed, as a WebSocket session
// does, and whose last owner outside the hub lets go while a message is
// being queued to it (its socket closed on an io thread meanwhile).
class LeavingClient : public HubClient {
 public:
  explicit LeavingClient(TelemetryHub& hub) : hub_(hub) {}
  ~LeavingClient() override { hub_.leave(this); }
  void send_state(WsChannel, std::shared_ptr<const std::string> m) override {
    got.push_back(*m);
    owner.reset();
  }
  void send_reliable(WsChannel, std::shared_ptr<const std::string> m) override {
    got.push_back(*m);
    owner.reset();
  }
  void close() override {}
  void close_if_revoked(std::int64_t, std::int64_t) override {}

  std::shared_ptr<LeavingClient> owner;  // the session's own reference
  std::vector<std::string> got;

 private:
  TelemetryHub& hub_;
};

// Runs `f` on a thread; a deadlock fails the test instead of hanging ctest.
void finishes_within_seconds(const std::function<void()>& f, const char* what) {
  auto done = std::make_shared<std::promise<void>>();
  auto future = done->get_future();
  std::thread([f, done] {
    f();
    done->set_value();
  }).detach();
  if (future.wait_for(std::chrono::seconds(5)) != std::future_status::ready) {
    ADD_FAILURE() << what << " did not return within 5 s (a deadlock)";
    std::_Exit(1);
  }
}

// The hub held the client it had locked until after its own lock: when that
// was the client's last owner, its destructor's leave() waited on the lock
// the same thread held, and every broadcast after it hung the server's
// broadcast strand (seen as a WebSocket test hanging for minutes).
TEST(TelemetryHub, AClientWhoseLastOwnerGoesDuringABroadcastLeavesWithoutADeadlock) {
  for (const char* what : {"broadcast_event", "broadcast_reliable", "broadcast_state"}) {
    TelemetryHub hub;
    auto client = std::make_shared<LeavingClient>(hub);
    client->owner = client;
    const std::weak_ptr<LeavingClient> watch = client;
    hub.join(client);
    client.reset();  // only the client's own reference is left
    ASSERT_EQ(hub.size(), 1u);
    const std::string w = what;
    finishes_within_seconds(
        [&hub, w] {
          const auto m = std::make_shared<const std::string>("m");
          if (w == "broadcast_event") hub.broadcast_event(m);
          if (w == "broadcast_reliable") hub.broadcast_reliable(WsChannel::kGas, m);
          if (w == "broadcast_state") hub.broadcast_state(WsChannel::kTelemetry, m);
        },
        what);
    EXPECT_TRUE(watch.expired()) << what;
    EXPECT_EQ(hub.size(), 0u) << what;
  }
}

// Events reach every client in one order, and a client that joins later
// gets the recent ones first.
TEST(TelemetryHub, EventsGoToEveryClientInOrderAndALateJoinerGetsTheRecentOnes) {
  TelemetryHub hub;
  auto a = std::make_shared<LeavingClient>(hub);
  hub.join(a);
  for (int i = 0; i < 3; ++i)
    hub.broadcast_event(std::make_shared<const std::string>(std::to_string(i)));
  auto b = std::make_shared<LeavingClient>(hub);
  hub.join(b);
  hub.broadcast_event(std::make_shared<const std::string>("3"));
  EXPECT_EQ(a->got, (std::vector<std::string>{"0", "1", "2", "3"}));
  EXPECT_EQ(b->got, (std::vector<std::string>{"0", "1", "2", "3"}));
  EXPECT_EQ(hub.size(), 2u);
}

}  // namespace
}  // namespace we::server
