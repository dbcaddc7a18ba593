#pragma once

#include <string>

namespace we::server {

/// `wetexplorer gnss decode FILE [--format jsonl|csv]`: one record per
/// message, then a summary line. Returns the exit code (1 unreadable file,
/// 3 no GNSS message in it).
int run_gnss_decode(const std::string& file, const std::string& format);

}  // namespace we::server
