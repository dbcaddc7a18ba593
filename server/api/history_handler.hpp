#pragma once

#include <functional>
#include <map>
#include <optional>
#include <string>
#include <string_view>

#include "server/api/beast.hpp"
#include "server/api/server_context.hpp"

namespace we::server {

/// GET /api/v1/runs, /api/v1/runs/{id}, /api/v1/fluxes, /api/v1/samples,
/// /api/v1/poses and /api/v1/events: the stored history, read on the database reader's thread
/// (db::HistoryReader), never on an io thread.
///
/// Query parameters: site, ring, run (id), from and to (ISO 8601), after (the
/// previous page's next_after) and limit (1 to 1000, default 100); poses
/// take after, limit, from and to; events since (a sequence number), limit,
/// from and to. Lists answer
/// {"rows": [...], "next_after": id or null}. An unknown parameter or a bad
/// value is 400 naming it; an unknown run 404; a full reader queue 503.
bool is_history_route(const Request& req);
void handle_history(const Request& req, ServerContext& ctx, std::function<void(Reply)> reply);

/// The query of a request target, percent-decoded ('+' is a space, as in
/// HTML forms). Empty when the target has none; nullopt (with `error` set)
/// when it is malformed or names a parameter twice.
std::optional<std::map<std::string, std::string>> parse_query(std::string_view target,
                                                              std::string* error);

}  // namespace we::server
