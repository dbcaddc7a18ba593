#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

namespace we::server {

/// MIME type for a file name, by extension (text/html, application/javascript, ...).
std::string_view mime_type(std::string_view path);

/// Maps a request target ("/", "/assets/x.js?v=1") to a file under `root`;
/// empty when the target escapes the root or is malformed. "/" and folder
/// targets map to index.html.
std::optional<std::filesystem::path> resolve_static(const std::filesystem::path& root,
                                                    std::string_view target);

}  // namespace we::server
