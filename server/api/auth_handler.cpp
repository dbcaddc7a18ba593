#include "server/api/auth_handler.hpp"

#include <spdlog/spdlog.h>

#include <cctype>
#include <charconv>
#include <cmath>
#include <nlohmann/json.hpp>

#include "db/database.hpp"
#include "robot/mission/schedule.hpp"
#include "server/api/router.hpp"

namespace we::server {

using nlohmann::json;

namespace {

constexpr std::string_view kTokensPrefix = "/api/v1/auth/tokens/";
constexpr std::string_view kUsersPrefix = "/api/v1/users/";

std::string utc(double unix_s) {
  return mission::format_utc(static_cast<mission::UnixSeconds>(std::floor(unix_s)));
}

json token_json(const db::TokenRow& t, std::int64_t current) {
  return {{"id", t.id},
          {"user", t.user_name},
          {"kind", db::to_string(t.kind)},
          {"label", t.label},
          {"created_utc", t.created_utc},
          {"expires_utc", t.expires_utc},
          {"last_used_utc", t.last_used_utc.empty() ? json() : json(t.last_used_utc)},
          {"revoked", t.revoked},
          {"current", t.id == current}};
}

json user_json(const db::UserRow& u) {
  return {{"name", u.name}, {"role", db::to_string(u.role)}, {"created_utc", u.created_utc}};
}

// What a job needs of the request after the io thread has moved on.
struct Asked {
  http::verb method;
  std::string path;
  std::string query;
  std::string body;
  unsigned version;
  bool keep_alive;
  bool secure;  ///< over TLS: the cookie is Secure

  Response ok(http::status st, const json& body_json) const {
    return json_response(version, keep_alive, st, body_json);
  }
  Response error(http::status st, const std::string& message, const std::string& field = "") const {
    return problem_response(version, keep_alive, st, message, field);
  }
  Response no_content() const {
    Response res{http::status::no_content, version};
    res.set(http::field::server, "wetexplorer");
    res.set(http::field::cache_control, "no-store");
    res.keep_alive(keep_alive);
    res.prepare_payload();
    return res;
  }
};

// The body as a JSON object whose members are all in `known`, or the problem.
std::optional<Response> read_object(const Asked& a, json& out,
                                    std::initializer_list<std::string_view> known) {
  out = json::parse(a.body.empty() ? std::string("null") : a.body, nullptr, false);
  if (out.is_discarded() || !out.is_object())
    return a.error(http::status::bad_request, "the body must be a JSON object");
  if (auto extra = unknown_member(out, known); !extra.empty())
    return a.error(http::status::bad_request, "unknown member '" + extra + "'", extra);
  return std::nullopt;
}

// A string member: present (when `required`) and a string, else the problem.
std::optional<Response> string_member(const Asked& a, const json& body, const char* name,
                                      bool required, std::string& out) {
  if (!body.contains(name)) {
    if (!required) return std::nullopt;
    return a.error(http::status::bad_request, std::string("'") + name + "' is required", name);
  }
  if (!body[name].is_string())
    return a.error(http::status::bad_request, std::string("'") + name + "' must be a string", name);
  out = body[name].get<std::string>();
  return std::nullopt;
}

Response too_many(const Asked& a, double wait_s) {
  auto res = a.error(http::status::too_many_requests,
                     "too many login attempts; try again in " +
                         std::to_string(static_cast<int>(std::ceil(wait_s))) + " s");
  res.set(http::field::retry_after, std::to_string(static_cast<int>(std::ceil(wait_s))));
  return res;
}

// A login's answer: the cookie for a browser, the token in the body for a
// script ("bearer": true).
Response logged_in(const Asked& a, http::status st, const db::UserRow& user,
                   const std::string& token, double expires_unix_s, double ttl_s, bool bearer) {
  json body{{"user", user.name},
            {"role", db::to_string(user.role)},
            {"expires_utc", utc(expires_unix_s)}};
  if (bearer) body["token"] = token;
  auto res = a.ok(st, body);
  if (!bearer) res.set(http::field::set_cookie, session_cookie(token, ttl_s, a.secure));
  return res;
}

void note(ServerContext& ctx, runtime::EventLevel level, const std::string& message) {
  ctx.audit(level, "auth", message);
}

}  // namespace

std::string session_cookie(const std::string& token, double max_age_s, bool secure) {
  // Secure only over TLS: on plain http://192.168.x.x a browser drops a
  // Secure cookie (the robot's Wi-Fi is then the transport's only guard).
  const long age = token.empty() ? 0 : static_cast<long>(max_age_s);
  return std::string(kSessionCookie) + "=" + token + "; Path=/; HttpOnly; SameSite=Strict" +
         (secure ? "; Secure" : "") + "; Max-Age=" + std::to_string(age);
}

bool is_auth_route(const Request& req) {
  const std::string_view path = path_of(req);
  return path.starts_with("/api/v1/auth/") || path == "/api/v1/users" ||
         path.starts_with(kUsersPrefix);
}

void handle_auth(const Request& req, ServerContext& ctx, const Caller& caller,
                 std::function<void(Reply)> reply) {
  const std::string_view target = to_std(req.target());
  const auto q = target.find('?');
  const Asked a{req.method(),
                std::string(path_of(req)),
                q == std::string_view::npos ? std::string() : std::string(target.substr(q + 1)),
                req.body(),
                req.version(),
                req.keep_alive(),
                ctx.params.tls.enabled};
  const bool get = a.method == http::verb::get || a.method == http::verb::head;
  AuthService* auth = ctx.info.auth;
  if (auth == nullptr)
    return reply(a.error(http::status::service_unavailable, "this server has no user store"));
  const AuthParams& p = auth->params();

  if (a.path == "/api/v1/auth/session") {
    if (!get) return reply(method_not_allowed(req, "GET, HEAD"));
    json body{{"authenticated", caller.who.has_value()},
              {"setup_required", auth->setup_required()},
              {"estop_requires_login", p.estop_requires_login}};
    if (caller.who) {
      body["user"] = caller.who->user;
      body["role"] = db::to_string(caller.who->role);
      body["kind"] = db::to_string(caller.who->kind);
      body["expires_utc"] = utc(caller.who->expires_unix_s);
    }
    return reply(a.ok(http::status::ok, body));
  }

  // Everything else runs as a job on the login service's thread.
  AuthService::Job job;
  if (a.path == "/api/v1/auth/login" || a.path == "/api/v1/auth/setup") {
    if (a.method != http::verb::post) return reply(method_not_allowed(req, "POST"));
    const bool setup = a.path == "/api/v1/auth/setup";
    json body;
    if (auto bad = setup ? read_object(a, body, {"secret", "user", "password", "bearer"})
                         : read_object(a, body, {"user", "password", "bearer", "label"}))
      return reply(std::move(*bad));
    std::string user, password, secret, label;
    if (auto bad = string_member(a, body, "user", true, user)) return reply(std::move(*bad));
    if (auto bad = string_member(a, body, "password", true, password))
      return reply(std::move(*bad));
    if (setup)
      if (auto bad = string_member(a, body, "secret", true, secret)) return reply(std::move(*bad));
    if (auto bad = string_member(a, body, "label", false, label)) return reply(std::move(*bad));
    if (body.contains("bearer") && !body["bearer"].is_boolean())
      return reply(a.error(http::status::bad_request, "'bearer' must be true or false", "bearer"));
    const bool bearer = body.value("bearer", false);
    if (password.size() > p.password_max_length)
      return reply(a.error(http::status::bad_request, password_problem(password, p), "password"));
    if (setup) {
      if (auto why = user_name_problem(user); !why.empty())
        return reply(a.error(http::status::bad_request, why, "user"));
      if (auto why = password_problem(password, p); !why.empty())
        return reply(a.error(http::status::bad_request, why, "password"));
    }
    // The throttle's account for the setup is the setup itself: its secret
    // is what is guessed.
    const std::string account = setup ? std::string("#setup") : user;
    if (auto wait = auth->throttle().admit(caller.address, account, auth->now()))
      return reply(too_many(a, *wait));
    const std::string address = caller.address;
    job = [a, &ctx, auth, setup, bearer, user, password, secret, label, address, account, reply](
              AuthService::Store* store, const std::string& error) {
      if (!store) return reply(a.error(http::status::service_unavailable, error));
      const AuthParams& p = auth->params();
      if (setup) {
        if (!auth->setup_required())
          return reply(a.error(http::status::conflict,
                               "the first admin exists: log in, or ask an admin for an account"));
        // The secret is typed by a person: case and dashes do not matter.
        std::string typed;
        for (char c : secret)
          if (c != '-' && c != ' ') typed += static_cast<char>(std::toupper(c));
        std::string want;
        for (char c : auth->setup_secret())
          if (c != '-') want += c;
        if (!equal_secrets(typed, want)) {
          auth->throttle().failed(account, store->now_unix_s);
          note(ctx, runtime::EventLevel::kWarning,
               "first-start setup refused (wrong secret) from " + address);
          return reply(a.error(http::status::forbidden,
                               "that is not the setup secret the server printed at its start",
                               "secret"));
        }
        const auto id = store->users.add(user, hash_password(password, p.hash), db::Role::kAdmin);
        if (!id) return reply(a.error(http::status::conflict, "user '" + user + "' exists"));
        auth->refresh_setup(store->users);
      }
      auto found = store->users.find(user);
      // An unknown user costs a hash too: the answer's time says nothing.
      static const std::string dummy = hash_password("not anyone's password", p.hash);
      const bool good = verify_password(found ? found->password_hash : dummy, password) && found;
      if (!good) {
        auth->throttle().failed(account, store->now_unix_s);
        note(ctx, runtime::EventLevel::kWarning,
             "failed login as '" + user.substr(0, 64) + "' from " + address);
        return reply(a.error(http::status::unauthorized, "invalid user name or password"));
      }
      auth->throttle().succeeded(account);
      if (needs_rehash(found->password_hash, p.hash))
        store->users.set_password_hash(user, hash_password(password, p.hash));
      const double ttl_s = p.session_ttl_h * 3600.0;
      const double expires = store->now_unix_s + ttl_s;
      const std::string token = new_token();
      store->users.add_token(found->id, hash_token(token), expires,
                             bearer ? db::TokenKind::kScript : db::TokenKind::kSession,
                             label.empty() ? "login from " + address : label.substr(0, 128));
      note(ctx, runtime::EventLevel::kInfo,
           std::string(setup ? "first admin '" + user + "' created and logged in"
                             : "'" + user + "' logged in") +
               " from " + address);
      reply(logged_in(a, setup ? http::status::created : http::status::ok, *found, token, expires,
                      ttl_s, bearer));
    };
  } else if (a.path == "/api/v1/auth/logout") {
    if (a.method != http::verb::post) return reply(method_not_allowed(req, "POST"));
    const Principal who = *caller.who;  // the access table asked for a login
    const std::string desc = caller.describe();
    job = [a, &ctx, auth, who, desc, reply](AuthService::Store* store, const std::string& error) {
      if (!store) return reply(a.error(http::status::service_unavailable, error));
      store->users.revoke_token(who.token_id);
      auth->revoked(who.token_id, 0);
      note(ctx, runtime::EventLevel::kInfo, desc + " logged out");
      auto res = a.no_content();
      res.set(http::field::set_cookie, session_cookie("", 0, a.secure));
      res.set("Clear-Site-Data", "\"cookies\"");
      reply(std::move(res));
    };
  } else if (a.path == "/api/v1/auth/tokens" || a.path.starts_with(kTokensPrefix)) {
    const Principal who = *caller.who;
    const bool admin = who.role == db::Role::kAdmin;
    if (a.path == "/api/v1/auth/tokens") {
      if (a.method == http::verb::post) {
        json body;
        if (auto bad = read_object(a, body, {"label", "ttl_days"})) return reply(std::move(*bad));
        std::string label;
        if (auto bad = string_member(a, body, "label", true, label)) return reply(std::move(*bad));
        if (label.empty() || label.size() > 128)
          return reply(
              a.error(http::status::bad_request, "'label' has 1 to 128 characters", "label"));
        double ttl_days = p.script_token_ttl_days;
        if (body.contains("ttl_days")) {
          if (!body["ttl_days"].is_number() || !(body["ttl_days"].get<double>() > 0.0) ||
              body["ttl_days"].get<double>() > p.max_script_token_ttl_days)
            return reply(a.error(http::status::bad_request,
                                 "'ttl_days' must be a number in (0, " +
                                     std::to_string(static_cast<int>(p.max_script_token_ttl_days)) +
                                     "]",
                                 "ttl_days"));
          ttl_days = body["ttl_days"].get<double>();
        }
        const std::string desc = caller.describe();
        job = [a, &ctx, who, label, ttl_days, desc, reply](AuthService::Store* store,
                                                           const std::string& error) {
          if (!store) return reply(a.error(http::status::service_unavailable, error));
          const std::string token = new_token();
          const double expires = store->now_unix_s + ttl_days * 86400.0;
          const auto id = store->users.add_token(who.user_id, hash_token(token), expires,
                                                 db::TokenKind::kScript, label);
          note(ctx, runtime::EventLevel::kInfo,
               desc + " made script token " + std::to_string(id) + " '" + label + "'");
          reply(a.ok(
              http::status::created,
              {{"id", id}, {"token", token}, {"label", label}, {"expires_utc", utc(expires)}}));
        };
      } else if (get) {
        const bool all = a.query.find("all=true") != std::string::npos;
        if (all && !admin)
          return reply(a.error(http::status::forbidden, "only an admin sees everyone's tokens"));
        job = [a, who, all, reply](AuthService::Store* store, const std::string& error) {
          if (!store) return reply(a.error(http::status::service_unavailable, error));
          json list = json::array();
          for (const auto& t :
               all ? store->users.all_tokens() : store->users.tokens_of(who.user_id))
            list.push_back(token_json(t, who.token_id));
          reply(a.ok(http::status::ok, {{"tokens", list}}));
        };
      } else {
        return reply(method_not_allowed(req, "GET, HEAD, POST"));
      }
    } else {
      if (a.method != http::verb::delete_) return reply(method_not_allowed(req, "DELETE"));
      const std::string_view id_text = std::string_view(a.path).substr(kTokensPrefix.size());
      std::int64_t id = 0;
      const auto [end, ec] = std::from_chars(id_text.data(), id_text.data() + id_text.size(), id);
      if (ec != std::errc() || end != id_text.data() + id_text.size() || id <= 0)
        return reply(
            a.error(http::status::bad_request,
                    "a token id is a positive integer (got '" + std::string(id_text) + "')", "id"));
      const std::string desc = caller.describe();
      job = [a, &ctx, auth, who, admin, id, desc, reply](AuthService::Store* store,
                                                         const std::string& error) {
        if (!store) return reply(a.error(http::status::service_unavailable, error));
        const auto t = store->users.token(id);
        // Another user's token is "not found" to a non-admin: ids say nothing.
        if (!t || (!admin && t->user_id != who.user_id))
          return reply(a.error(http::status::not_found, "no token " + std::to_string(id)));
        store->users.revoke_token(id);
        auth->revoked(id, 0);
        note(ctx, runtime::EventLevel::kInfo,
             desc + " revoked token " + std::to_string(id) + " of '" + t->user_name + "'");
        reply(a.no_content());
      };
    }
  } else if (a.path.starts_with("/api/v1/auth/")) {
    return reply(a.error(http::status::not_found, "no such endpoint: " + a.path));
  } else {
    // /api/v1/users[/{name}]: admins only (the access table).
    const std::string name =
        a.path == "/api/v1/users" ? std::string() : a.path.substr(kUsersPrefix.size());
    const std::string desc = caller.describe();
    json body;
    const bool has_body = a.method == http::verb::post || a.method == http::verb::put;
    if (name.empty() && !get && a.method != http::verb::post)
      return reply(method_not_allowed(req, "GET, HEAD, POST"));
    if (!name.empty() && !get && a.method != http::verb::put && a.method != http::verb::delete_)
      return reply(method_not_allowed(req, "GET, HEAD, PUT, DELETE"));
    if (!name.empty())
      if (auto why = user_name_problem(name); !why.empty())
        return reply(a.error(http::status::not_found, "no user '" + name + "': " + why));
    std::string new_name, role_text, password;
    if (has_body) {
      if (auto bad = name.empty() ? read_object(a, body, {"name", "role", "password"})
                                  : read_object(a, body, {"role", "password"}))
        return reply(std::move(*bad));
      if (name.empty())
        if (auto bad = string_member(a, body, "name", true, new_name))
          return reply(std::move(*bad));
      if (auto bad = string_member(a, body, "role", name.empty(), role_text))
        return reply(std::move(*bad));
      if (auto bad = string_member(a, body, "password", name.empty(), password))
        return reply(std::move(*bad));
      if (name.empty())
        if (auto why = user_name_problem(new_name); !why.empty())
          return reply(a.error(http::status::bad_request, why, "name"));
      if (!role_text.empty() && !db::parse_role(role_text))
        return reply(a.error(http::status::bad_request,
                             "'role' is viewer, operator or admin (got '" + role_text + "')",
                             "role"));
      if (body.contains("password"))
        if (auto why = password_problem(password, p); !why.empty())
          return reply(a.error(http::status::bad_request, why, "password"));
      if (!name.empty() && !body.contains("role") && !body.contains("password"))
        return reply(a.error(http::status::bad_request, "give a 'role', a 'password' or both"));
    }
    job = [a, &ctx, auth, get, name, new_name, role_text, password, desc, reply](
              AuthService::Store* store, const std::string& error) {
      if (!store) return reply(a.error(http::status::service_unavailable, error));
      auto& users = store->users;
      const auto admins = [&users] {
        int n = 0;
        for (const auto& u : users.list()) n += u.role == db::Role::kAdmin;
        return n;
      };
      if (name.empty()) {
        if (get) {
          json list = json::array();
          for (const auto& u : users.list()) list.push_back(user_json(u));
          return reply(a.ok(http::status::ok, {{"users", list}}));
        }
        const auto role = *db::parse_role(role_text);
        const auto id = users.add(new_name, hash_password(password, auth->params().hash), role);
        if (!id)
          return reply(a.error(http::status::conflict, "user '" + new_name + "' exists", "name"));
        auth->refresh_setup(users);
        note(ctx, runtime::EventLevel::kInfo,
             desc + " added user '" + new_name + "' (" + role_text + ")");
        return reply(a.ok(http::status::created, user_json(*users.find(new_name))));
      }
      const auto u = users.find(name);
      if (!u) return reply(a.error(http::status::not_found, "no user '" + name + "'"));
      if (get) {
        json body = user_json(*u);
        json tokens = json::array();
        for (const auto& t : users.tokens_of(u->id)) tokens.push_back(token_json(t, 0));
        body["tokens"] = tokens;
        return reply(a.ok(http::status::ok, body));
      }
      const bool last_admin = u->role == db::Role::kAdmin && admins() == 1;
      if (a.method == http::verb::delete_) {
        if (last_admin)
          return reply(a.error(http::status::conflict,
                               "'" + name + "' is the last admin: make another admin first"));
        users.remove(name);  // its tokens go with it (foreign key)
        auth->revoked(0, u->id);
        note(ctx, runtime::EventLevel::kInfo, desc + " removed user '" + name + "'");
        return reply(a.no_content());
      }
      if (!role_text.empty()) {
        const auto role = *db::parse_role(role_text);
        if (last_admin && role != db::Role::kAdmin)
          return reply(a.error(http::status::conflict,
                               "'" + name + "' is the last admin: make another admin first",
                               "role"));
        users.set_role(name, role);
      }
      if (!password.empty())
        users.set_password_hash(name, hash_password(password, auth->params().hash));
      // A new role or password starts over: every login of the user ends.
      const int revoked = users.revoke_tokens_of(u->id);
      auth->revoked(0, u->id);
      note(ctx, runtime::EventLevel::kInfo,
           desc + " changed user '" + name + "'" + (role_text.empty() ? "" : " to " + role_text) +
               (password.empty() ? "" : ", new password") + "; " + std::to_string(revoked) +
               " token(s) revoked");
      return reply(a.ok(http::status::ok, user_json(*users.find(name))));
    };
  }
  if (!auth->submit(std::move(job)))
    reply(a.error(http::status::service_unavailable,
                  "the login service is busy; try again in a moment"));
}

}  // namespace we::server
