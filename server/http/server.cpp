#include "server/http/server.hpp"

#include <spdlog/spdlog.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "robot/mapping/costmap.hpp"
#include "server/api/auth_service.hpp"
#include "server/api/beast.hpp"
#include "server/api/command_route.hpp"
#include "server/api/json_codec.hpp"
#include "server/api/server_context.hpp"
#include "server/http/http_session.hpp"

namespace we::server {

struct Server::Impl {
  Impl(const ServerParams& p, runtime::RobotHandle robot, AppInfo info)
      : tls(p.tls.enabled ? make_tls_context(p.tls.certificate_file, p.tls.private_key_file)
                          : nullptr),
        ctx(p, std::move(robot), std::move(info)),
        ioc(p.io_threads),
        acceptor(net::make_strand(ioc)),
        accept_timer(acceptor.get_executor()),
        broadcasts(net::make_strand(ioc)) {}

  void do_accept() {
    acceptor.async_accept(net::make_strand(ioc), [this](beast::error_code ec, tcp::socket socket) {
      if (!acceptor.is_open()) return;
      if (ec) {
        // Out of descriptors (EMFILE) and the like fail again at once: wait,
        // 10 ms doubling to 1 s, instead of spinning on the acceptor.
        if (ec == net::error::operation_aborted) return;
        accept_backoff = std::min(std::max(2 * accept_backoff, std::chrono::milliseconds(10)),
                                  std::chrono::milliseconds(1000));
        spdlog::warn("accept: {} (retrying in {} ms)", ec.message(), accept_backoff.count());
        accept_timer.expires_after(accept_backoff);
        accept_timer.async_wait([this](beast::error_code wait_ec) {
          if (!wait_ec) do_accept();
        });
        return;
      }
      accept_backoff = std::chrono::milliseconds(0);
      if (ctx.connections.load() >= ctx.params.max_connections) {
        ++ctx.refused_connections;
        beast::error_code ignored;
        socket.close(ignored);
      } else {
        std::make_shared<HttpSession>(std::move(socket), ctx, tls.get())->run();
      }
      do_accept();
    });
  }

  void on_telemetry(const runtime::Telemetry& t) {
    // Called on the robot loop: throttle by wall clock, then serialize on the
    // io_context so the loop only pays for a copy of the snapshot.
    const auto now = std::chrono::steady_clock::now();
    const auto min_gap = std::chrono::duration<double>(0.95 / ctx.params.telemetry_max_rate_hz);
    {
      std::lock_guard lock(throttle_mutex);
      if (now - last_telemetry < min_gap) return;
      last_telemetry = now;
    }
    net::post(broadcasts, [this, t] {
      auto body = telemetry_to_json(t);
      body["type"] = "telemetry";
      // When the frame left for the clients (wall clock): their delivery
      // latency is their receive time minus this.
      body["server_time_unix_ms"] = std::chrono::duration<double, std::milli>(
                                        std::chrono::system_clock::now().time_since_epoch())
                                        .count();
      ctx.hub.broadcast_state(WsChannel::kTelemetry,
                              std::make_shared<const std::string>(body.dump()));
      // The mission channel: the mission's part of telemetry, when it changed.
      nlohmann::json mission{{"type", "mission"}, {"mission", body["mission"]}};
      std::string m = mission.dump();
      if (m != last_mission) {
        last_mission = m;
        ctx.hub.broadcast_state(WsChannel::kMission,
                                std::make_shared<const std::string>(std::move(m)));
      }
      // The gas channel: each new analyzer record of the closure under way.
      if (!t.gas.visit_key.empty() &&
          (t.gas.visit_key != last_gas_visit || t.gas.count != last_gas_count)) {
        last_gas_visit = t.gas.visit_key;
        last_gas_count = t.gas.count;
        auto finite = [](double v) {
          return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json();
        };
        const nlohmann::json gas{{"type", "gas"},
                                 {"visit", t.gas.visit_key},
                                 {"ring", t.gas.ring},
                                 {"analyzer", t.gas.analyzer},
                                 {"record", t.gas.count},
                                 {"t_s", t.gas.t_s},
                                 {"co2_ppm", finite(t.gas.co2_ppm)},
                                 {"ch4_ppb", finite(t.gas.ch4_ppb)},
                                 {"n2o_ppb", finite(t.gas.n2o_ppb)},
                                 {"h2o_ppm", finite(t.gas.h2o_ppm)}};
        ctx.hub.broadcast_reliable(WsChannel::kGas,
                                   std::make_shared<const std::string>(gas.dump()));
      }
      // The costmap channel: a new costmap (an obstacle added or cleared).
      const auto costmap = ctx.robot.costmap();
      if (costmap && costmap.get() != last_costmap.get()) {
        last_costmap = costmap;
        const nlohmann::json c{{"type", "costmap"},
                               {"version", ++costmap_version},
                               {"width", costmap->width()},
                               {"height", costmap->height()},
                               {"resolution_m", costmap->resolution()},
                               {"origin_x_m", costmap->origin_x()},
                               {"origin_y_m", costmap->origin_y()}};
        ctx.hub.broadcast_state(WsChannel::kCostmap, std::make_shared<const std::string>(c.dump()));
      }
    });
  }

  void on_event(const runtime::Event& e) {
    // One strand for every broadcast: two events posted in order are sent
    // in order (on the bare io_context two threads could run them at once).
    net::post(broadcasts, [this, e] {
      auto body = event_to_json(e);
      body["type"] = "event";
      ctx.hub.broadcast_event(std::make_shared<const std::string>(body.dump()));
    });
  }

  void on_outcome(const runtime::CommandOutcome& o) {
    // A REST command's outcome, on the strand with the events, so that it
    // follows the refusal's event.
    net::post(broadcasts, [this, o] {
      auto body = outcome_to_json(o);
      body["type"] = "command";
      ctx.hub.broadcast_reliable(WsChannel::kEvents,
                                 std::make_shared<const std::string>(body.dump()));
    });
  }

  // The TLS and server contexts are declared first so that they are
  // destroyed last: the io_context's destructor destroys the handlers still
  // queued, and with them sessions whose destructors leave ctx.hub.
  std::unique_ptr<ssl::context> tls;
  ServerContext ctx;
  net::io_context ioc;
  tcp::acceptor acceptor;
  net::steady_timer accept_timer;
  std::chrono::milliseconds accept_backoff{0};
  net::strand<net::io_context::executor_type> broadcasts;
  std::optional<net::executor_work_guard<net::io_context::executor_type>> work;
  std::vector<std::thread> threads;
  std::mutex throttle_mutex;
  std::chrono::steady_clock::time_point last_telemetry{};
  // What the channels last sent (touched only on the broadcasts strand).
  std::string last_mission;
  std::string last_gas_visit;
  std::uint64_t last_gas_count = 0;
  std::shared_ptr<const mapping::Costmap> last_costmap;
  std::uint64_t costmap_version = 0;
  std::uint64_t telemetry_sub = 0;
  std::uint64_t event_sub = 0;
  std::uint64_t outcome_sub = 0;
  bool started = false;
  bool stopped = false;
};

Server::Server(const ServerParams& params, runtime::RobotHandle robot, AppInfo info) {
  if (auto errors = params.validate(); !errors.empty()) {
    std::string msg = "server:";
    for (const auto& e : errors) msg += " " + e + ";";
    throw std::invalid_argument(msg);
  }
  impl_ = std::make_unique<Impl>(params, std::move(robot), std::move(info));
}

Server::~Server() { stop(); }

std::uint16_t Server::start() {
  auto& im = *impl_;
  if (im.started) throw std::logic_error("server: already started");
  const auto endpoint = tcp::endpoint(net::ip::make_address(im.ctx.params.address),
                                      static_cast<unsigned short>(im.ctx.params.port));
  beast::error_code ec;
  im.acceptor.open(endpoint.protocol(), ec);
  if (!ec) im.acceptor.set_option(net::socket_base::reuse_address(true), ec);
  if (!ec) im.acceptor.bind(endpoint, ec);
  if (!ec) im.acceptor.listen(net::socket_base::max_listen_connections, ec);
  if (ec) {
    throw std::runtime_error("server: cannot listen on " + im.ctx.params.address + ":" +
                             std::to_string(im.ctx.params.port) + ": " + ec.message());
  }
  im.started = true;
  im.telemetry_sub =
      im.ctx.robot.subscribe_telemetry([&im](const runtime::Telemetry& t) { im.on_telemetry(t); });
  im.event_sub = im.ctx.robot.subscribe_events([&im](const runtime::Event& e) { im.on_event(e); });
  im.outcome_sub = im.ctx.robot.subscribe_outcomes(
      [&im](const runtime::CommandOutcome& o) { im.on_outcome(o); });
  if (im.ctx.info.auth)
    im.ctx.info.auth->on_revoked([&im](std::int64_t token_id, std::int64_t user_id) {
      im.ctx.hub.close_revoked(token_id, user_id);
    });
  im.do_accept();
  im.work.emplace(im.ioc.get_executor());
  for (int i = 0; i < im.ctx.params.io_threads; ++i)
    im.threads.emplace_back([&im] { im.ioc.run(); });
  return im.acceptor.local_endpoint().port();
}

void Server::stop() {
  if (!impl_) return;
  auto& im = *impl_;
  if (!im.started || im.stopped) return;
  im.stopped = true;
  im.ctx.robot.unsubscribe(im.telemetry_sub);
  im.ctx.robot.unsubscribe(im.event_sub);
  im.ctx.robot.unsubscribe(im.outcome_sub);
  if (im.ctx.info.auth) im.ctx.info.auth->on_revoked({});
  net::post(im.acceptor.get_executor(), [&im] {
    beast::error_code ec;
    im.acceptor.close(ec);
    im.accept_timer.cancel();
  });
  im.ctx.hub.close_all();
  im.ctx.deferred->close();
  im.work.reset();
  // Give close frames a moment to go out, then stop whatever is left
  // (HTTP keep-alive reads would otherwise wait for their timeout).
  auto timer = std::make_shared<net::steady_timer>(im.ioc, std::chrono::milliseconds(300));
  timer->async_wait([&im, timer](beast::error_code) { im.ioc.stop(); });
  for (auto& t : im.threads) t.join();
  im.threads.clear();
}

std::size_t Server::websocket_clients() const { return impl_->ctx.hub.size(); }
std::uint64_t Server::telemetry_dropped() const { return impl_->ctx.hub.dropped(); }
int Server::connections() const { return impl_->ctx.connections.load(); }
std::uint64_t Server::refused_connections() const { return impl_->ctx.refused_connections.load(); }

}  // namespace we::server
