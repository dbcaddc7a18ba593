#include "cli/user_commands.hpp"

#include <chrono>
#include <iostream>

#include "db/database.hpp"
#include "db/migrations.hpp"
#include "db/user_repository.hpp"
#include "server/api/auth_service.hpp"
#include "server/api/credentials.hpp"

namespace we::server {

namespace {

double unix_now() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

int refuse(const std::string& what, const std::string& why) {
  std::cerr << "wetexplorer " << what << ": " << why << "\n";
  return 2;
}

// The first line of `in`, without its line end; empty when there is none.
bool read_password(std::istream& in, std::string& out) {
  if (!std::getline(in, out)) return false;
  if (!out.empty() && out.back() == '\r') out.pop_back();
  return true;
}

}  // namespace

int run_user(const std::string& action, const UserCli& cli, std::istream& in) {
  const std::string what = "user " + action;
  const AuthParams params;  // hashes made here take the default work factors
  try {
    db::Database database(cli.db);
    db::migrate(database);
    db::UserRepository users(database);
    if (action == "list") {
      for (const auto& u : users.list())
        std::cout << u.name << "\t" << db::to_string(u.role) << "\t" << u.created_utc << "\n";
      return 0;
    }
    if (auto why = user_name_problem(cli.name); !why.empty()) return refuse(what, why);
    std::optional<db::Role> role;
    if (action == "add" || action == "set-role") {
      role = db::parse_role(cli.role);
      if (!role)
        return refuse(what, "--role is viewer, operator or admin (got '" + cli.role + "')");
    }
    std::string password;
    if (action == "add" || action == "passwd") {
      if (!cli.password_stdin)
        return refuse(what,
                      "give --password-stdin and the password on standard input (a password "
                      "given as an argument lands in the shell's history and in ps)");
      if (!read_password(in, password)) return refuse(what, "no password on standard input");
      if (auto why = password_problem(password, params); !why.empty()) return refuse(what, why);
    }
    const auto user = users.find(cli.name);
    if (action == "add") {
      if (user) return refuse(what, "user '" + cli.name + "' exists");
      users.add(cli.name, hash_password(password, params.hash), *role);
      std::cerr << "wetexplorer user add: '" << cli.name << "' (" << cli.role << ") in " << cli.db
                << "\n";
      return 0;
    }
    if (!user) return refuse(what, "no user '" + cli.name + "' in " + cli.db);
    int admins = 0;
    for (const auto& u : users.list()) admins += u.role == db::Role::kAdmin;
    const bool last_admin = user->role == db::Role::kAdmin && admins == 1;
    if (action == "remove") {
      if (last_admin) return refuse(what, "'" + cli.name + "' is the last admin");
      users.remove(cli.name);
    } else if (action == "set-role") {
      if (last_admin && *role != db::Role::kAdmin)
        return refuse(what, "'" + cli.name + "' is the last admin");
      users.set_role(cli.name, *role);
      users.revoke_tokens_of(user->id);
    } else if (action == "passwd") {
      users.set_password_hash(cli.name, hash_password(password, params.hash));
      users.revoke_tokens_of(user->id);
    } else {
      return refuse(what, "unknown action");
    }
    std::cerr << "wetexplorer " << what << ": done (" << cli.name << "'s logins ended)\n";
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "wetexplorer " << what << ": " << e.what() << "\n";
    return 1;
  }
}

int run_token(const std::string& action, const UserCli& cli) {
  const std::string what = "token " + action;
  const AuthParams params;
  try {
    db::Database database(cli.db);
    db::migrate(database);
    db::UserRepository users(database);
    if (action == "create") {
      const auto user = users.find(cli.name);
      if (!user) return refuse(what, "no user '" + cli.name + "' in " + cli.db);
      if (!(cli.ttl_days > 0.0 && cli.ttl_days <= params.max_script_token_ttl_days))
        return refuse(what, "--ttl-days must be in (0, " +
                                std::to_string(static_cast<int>(params.max_script_token_ttl_days)) +
                                "]");
      const std::string token = new_token();
      const auto id =
          users.add_token(user->id, hash_token(token), unix_now() + cli.ttl_days * 86400.0,
                          db::TokenKind::kScript, cli.label.empty() ? "command line" : cli.label);
      std::cout << token << "\n";
      std::cerr << "wetexplorer token create: token " << id << " for '" << cli.name << "' ("
                << db::to_string(user->role) << "), " << cli.ttl_days << " days\n";
      return 0;
    }
    if (action == "list") {
      std::optional<db::UserRow> user;
      if (!cli.name.empty()) {
        user = users.find(cli.name);
        if (!user) return refuse(what, "no user '" + cli.name + "' in " + cli.db);
      }
      for (const auto& t : user ? users.tokens_of(user->id) : users.all_tokens()) {
        std::cout << t.id << "\t" << t.user_name << "\t" << db::to_string(t.kind) << "\t"
                  << (t.revoked ? "revoked" : "live") << "\t" << t.expires_utc << "\t" << t.label
                  << "\n";
      }
      return 0;
    }
    if (action == "revoke") {
      if (!users.revoke_token(cli.token_id))
        return refuse(what, "no live token " + std::to_string(cli.token_id));
      std::cerr << "wetexplorer token revoke: token " << cli.token_id << " revoked\n";
      return 0;
    }
    return refuse(what, "unknown action");
  } catch (const std::exception& e) {
    std::cerr << "wetexplorer " << what << ": " << e.what() << "\n";
    return 1;
  }
}

}  // namespace we::server
