#pragma once

#include <istream>
#include <string>

namespace we::server {

/// `wetexplorer user ...` and `wetexplorer token ...`: users and script
/// tokens in a database file, from the robot's console. Passwords come on
/// standard input (--password-stdin), never as arguments (shell history,
/// `ps`). The file is created and migrated when needed, so the first admin
/// can exist before the server's first start.
struct UserCli {
  std::string db;
  std::string name;
  std::string role;  ///< viewer, operator, admin
  bool password_stdin = false;
  double ttl_days = 90.0;  ///< token create
  std::string label;       ///< token create
  long long token_id = 0;  ///< token revoke
};

/// `action`: add, list, remove, set-role, passwd. Exit 0, or 2 with a
/// message for a bad name, role, password or an unknown user.
int run_user(const std::string& action, const UserCli& cli, std::istream& in);
/// `action`: create (prints the token and nothing else on stdout), list,
/// revoke.
int run_token(const std::string& action, const UserCli& cli);

}  // namespace we::server
