#pragma once
// The server on an ephemeral loopback port with a temporary database that
// holds three users (vic the viewer, olga the operator, ada the admin) and a
// script token for each; requests send no token unless given one.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <nlohmann/json.hpp>
#include <thread>

#include "server/app.hpp"
#include "server/app_config.hpp"
#include "tests/integration/http_client.hpp"
#include "tests/test_paths.hpp"

namespace we::server {

using namespace we::test::http_client;
using nlohmann::json;

/// Every row of a one-column query, one per line.
inline std::string sql_text(const std::filesystem::path& db, const std::string& sql) {
  sqlite3* h = nullptr;
  sqlite3_open_v2(db.c_str(), &h, SQLITE_OPEN_READONLY, nullptr);
  sqlite3_stmt* st = nullptr;
  sqlite3_prepare_v2(h, sql.c_str(), -1, &st, nullptr);
  std::string out;
  while (st && sqlite3_step(st) == SQLITE_ROW) {
    const auto* text = sqlite3_column_text(st, 0);
    out += text ? reinterpret_cast<const char*>(text) : "";
    out += "\n";
  }
  sqlite3_finalize(st);
  sqlite3_close(h);
  return out;
}

class LoggedInServer : public ::testing::Test {
 protected:
  void start(std::vector<std::string> extra = {}, bool with_users = true) {
    db_ = dir_.path() / "auth.db";
    std::vector<std::string> o{"server.address=127.0.0.1", "server.port=0",
                               "database.path=" + db_.string(), "logging.level=warn",
                               "robot.loop.executor.sim_speed=4",
                               // Fast hashes: the logins here are not what is measured.
                               "server.auth.hash_ops_limit=1", "server.auth.hash_mem_limit_mib=1"};
    o.insert(o.end(), extra.begin(), extra.end());
    auto cfg = load_app_config(test::source_dir() / "config" / "wetexplorer.yaml", o);
    if (with_users) {
      viewer_ = grant(db_, "vic", db::Role::kViewer, "viewer password");
      operator_ = grant(db_, "olga", db::Role::kOperator, "operator password");
      admin_ = grant(db_, "ada", db::Role::kAdmin, "admin password");
    }
    default_token() = "-";
    cfg_ = cfg;
    app_ = std::make_unique<App>(cfg, WE_BUILD_DIR);
    port_ = app_->start();
  }
  /// Stops the server and starts it again on the same database and config.
  void restart() {
    app_.reset();
    app_ = std::make_unique<App>(cfg_, WE_BUILD_DIR);
    port_ = app_->start();
  }
  void TearDown() override {
    app_.reset();
    default_token().clear();
  }
  test::http_client::Reply as(const std::string& token, http::verb verb, const std::string& target,
                              const std::string& body = "") {
    return request_as(token, port_, verb, target, body);
  }
  std::string robot_mode() {
    return json::parse(as(viewer_, http::verb::get, "/api/v1/status").body)["robot_mode"];
  }
  // The first event of `kind` whose message has `text`, waiting for the
  // writer to store it.
  bool stored_event(const std::string& kind, const std::string& text) {
    for (int i = 0; i < 60; ++i) {
      const auto rows = sql_text(db_, "SELECT message FROM events WHERE kind = '" + kind + "'");
      if (rows.find(text) != std::string::npos) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    return false;
  }

  test::TempDir dir_;
  std::filesystem::path db_;
  AppConfig cfg_;
  std::unique_ptr<App> app_;
  std::uint16_t port_ = 0;
  std::string viewer_, operator_, admin_;
};

}  // namespace we::server
