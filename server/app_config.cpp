#include "server/app_config.hpp"

#include <nlohmann/json.hpp>

#include "server/api/yaml_json.hpp"

namespace we::server {

AppConfig load_app_config(const std::filesystem::path& file,
                          const std::vector<std::string>& overrides) {
  YAML::Node root = config::load_yaml_file(file);
  for (const auto& o : overrides) config::apply_override(root, o);

  AppConfig cfg;
  cfg.file = std::filesystem::absolute(file);
  cfg.effective_json = yaml_to_json(root).dump();
  config::YamlReader r(file.string());
  if (!root.IsMap()) {
    r.add("(root)", "the configuration must be a map of sections");
    r.throw_if_errors();
  }
  r.expect_keys(root, "",
                {"site_file", "robot", "sim", "planning", "lift", "sampling", "mission", "server",
                 "database", "scheduler", "logging"});
  cfg.robot = config::read_robot_config(root, cfg.file.parent_path(), r);

  const YAML::Node s = root["server"];
  if (r.expect_map(s, "server")) {
    r.expect_keys(
        s, "server",
        {"address", "port", "web_root", "io_threads", "body_limit_bytes", "ws_queue_limit",
         "ws_send_buffer_bytes", "telemetry_max_rate_hz", "command_reply_timeout_s",
         "request_timeout_s", "max_connections", "host_names", "tls", "auth"});
    auto& p = cfg.server;
    r.get(s, "address", "server", p.address);
    int port = p.port;
    if (r.get(s, "port", "server", port)) p.port = port;
    std::string web_root;
    if (r.get(s, "web_root", "server", web_root)) p.web_root = web_root;
    r.get(s, "io_threads", "server", p.io_threads);
    r.get(s, "body_limit_bytes", "server", p.body_limit_bytes);
    r.get(s, "ws_queue_limit", "server", p.ws_queue_limit);
    r.get(s, "ws_send_buffer_bytes", "server", p.ws_send_buffer_bytes);
    r.get(s, "command_reply_timeout_s", "server", p.command_reply_timeout_s);
    r.get(s, "telemetry_max_rate_hz", "server", p.telemetry_max_rate_hz);
    r.get(s, "request_timeout_s", "server", p.request_timeout_s);
    r.get(s, "max_connections", "server", p.max_connections);
    r.get(s, "host_names", "server", p.host_names);
    const YAML::Node t = s["tls"];
    if (t && r.expect_map(t, "server.tls")) {
      r.expect_keys(t, "server.tls", {"enabled", "certificate_file", "private_key_file"});
      r.get(t, "enabled", "server.tls", p.tls.enabled);
      // Relative to the configuration file, as the site file is.
      for (const auto& [key, out] : {std::pair{"certificate_file", &p.tls.certificate_file},
                                     std::pair{"private_key_file", &p.tls.private_key_file}}) {
        std::string file;
        if (r.get(t, key, "server.tls", file) && !file.empty())
          *out = std::filesystem::path(file).is_absolute() ? std::filesystem::path(file)
                                                           : cfg.file.parent_path() / file;
      }
    }
    r.add_validation(s, "server", p.validate());

    const YAML::Node a = s["auth"];
    if (a && r.expect_map(a, "server.auth")) {
      r.expect_keys(a, "server.auth",
                    {"session_ttl_h", "script_token_ttl_days", "max_script_token_ttl_days",
                     "estop_requires_login", "password_min_length", "hash_ops_limit",
                     "hash_mem_limit_mib", "login_per_minute", "login_burst",
                     "login_failure_delay_s", "login_failure_max_delay_s"});
      auto& ap = cfg.auth;
      r.get(a, "session_ttl_h", "server.auth", ap.session_ttl_h);
      r.get(a, "script_token_ttl_days", "server.auth", ap.script_token_ttl_days);
      r.get(a, "max_script_token_ttl_days", "server.auth", ap.max_script_token_ttl_days);
      r.get(a, "estop_requires_login", "server.auth", ap.estop_requires_login);
      r.get(a, "password_min_length", "server.auth", ap.password_min_length);
      r.get(a, "hash_ops_limit", "server.auth", ap.hash.ops_limit);
      double mib = static_cast<double>(ap.hash.mem_limit_bytes) / (1 << 20);
      if (r.get(a, "hash_mem_limit_mib", "server.auth", mib))
        ap.hash.mem_limit_bytes = static_cast<std::size_t>(mib * (1 << 20));
      r.get(a, "login_per_minute", "server.auth", ap.throttle.per_minute);
      r.get(a, "login_burst", "server.auth", ap.throttle.burst);
      r.get(a, "login_failure_delay_s", "server.auth", ap.throttle.first_delay_s);
      r.get(a, "login_failure_max_delay_s", "server.auth", ap.throttle.max_delay_s);
      r.add_validation(a, "server.auth", ap.validate());
    }
  }

  const YAML::Node d = root["database"];
  if (r.expect_map(d, "database")) {
    r.expect_keys(
        d, "database",
        {"path", "pose_capacity", "science_capacity", "batch_max", "flush_interval_s",
         "science_sync_full", "retry_initial_s", "retry_max_s", "busy_timeout_ms", "max_size_mb",
         "pose_full_rate_days", "pose_keep_every", "maintenance_interval_s", "on_fault"});
    std::string path;
    if (r.get(d, "path", "database", path)) {
      if (path.empty()) r.add("database.path", "must not be empty", d["path"]);
      cfg.database.path = path;
    }
    auto& w = cfg.database.writer;
    r.get(d, "pose_capacity", "database", w.pose_capacity);
    r.get(d, "science_capacity", "database", w.science_capacity);
    r.get(d, "batch_max", "database", w.batch_max);
    r.get(d, "flush_interval_s", "database", w.flush_interval_s);
    r.get(d, "science_sync_full", "database", w.science_sync_full);
    r.get(d, "retry_initial_s", "database", w.retry_initial_s);
    r.get(d, "retry_max_s", "database", w.retry_max_s);
    r.get(d, "busy_timeout_ms", "database", w.busy_timeout_ms);
    r.get(d, "max_size_mb", "database", w.max_size_mb);
    double days = w.pose_full_rate_s / 86400.0;
    if (r.get(d, "pose_full_rate_days", "database", days)) w.pose_full_rate_s = days * 86400.0;
    r.get(d, "pose_keep_every", "database", w.pose_keep_every);
    r.get(d, "maintenance_interval_s", "database", w.maintenance_interval_s);
    r.add_validation(d, "database", w.validate());
    std::string on_fault;
    if (r.get(d, "on_fault", "database", on_fault)) {
      if (on_fault == "continue")
        cfg.robot.robot.on_storage_fault = runtime::StorageFaultPolicy::kContinue;
      else if (on_fault == "abort")
        cfg.robot.robot.on_storage_fault = runtime::StorageFaultPolicy::kAbort;
      else
        r.add("database.on_fault", "must be continue or abort (got '" + on_fault + "')",
              d["on_fault"]);
    }
  }

  const YAML::Node sc = root["scheduler"];
  if (r.expect_map(sc, "scheduler")) {
    r.expect_keys(sc, "scheduler", {"tick_s", "start_timeout_s"});
    r.get(sc, "tick_s", "scheduler", cfg.scheduler.tick_s);
    r.get(sc, "start_timeout_s", "scheduler", cfg.scheduler.start_timeout_s);
    r.add_validation(sc, "scheduler", cfg.scheduler.validate());
  }

  const YAML::Node l = root["logging"];
  if (r.expect_map(l, "logging")) {
    r.expect_keys(l, "logging", {"level"});
    if (r.get(l, "level", "logging", cfg.log_level)) {
      static const char* kLevels[] = {"trace", "debug", "info", "warn", "error", "off"};
      bool ok = false;
      for (const char* k : kLevels) ok = ok || cfg.log_level == k;
      if (!ok)
        r.add("logging.level",
              "expected trace, debug, info, warn, error or off (got '" + cfg.log_level + "')",
              l["level"]);
    }
  }
  r.throw_if_errors();
  return cfg;
}

std::filesystem::path find_default_config(const std::filesystem::path& exe_dir) {
  const std::filesystem::path rel = std::filesystem::path("config") / "wetexplorer.yaml";
  for (const auto& base : {std::filesystem::current_path(), exe_dir, exe_dir.parent_path()}) {
    std::error_code ec;
    if (std::filesystem::is_regular_file(base / rel, ec)) return base / rel;
  }
  return {};
}

}  // namespace we::server
