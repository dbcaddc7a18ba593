#pragma once

#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <filesystem>
#include <initializer_list>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

namespace we::config {

/// Every problem found in a configuration, reported at once. Each entry reads
/// "<yaml path>: <what is wrong> (got <value>)", with the line where known.
class ConfigError : public std::runtime_error {
 public:
  ConfigError(const std::string& source, std::vector<std::string> errors);
  const std::vector<std::string>& errors() const { return errors_; }

 private:
  std::vector<std::string> errors_;
};

/// Parses a YAML file. Throws ConfigError naming the file and line on a
/// syntax error, or when the file cannot be read.
YAML::Node load_yaml_file(const std::filesystem::path& file);

/// Applies a command-line override "key.path=value" (value parsed as YAML, so
/// `3`, `true`, `[1, 2]` and `text` all work). Throws ConfigError when the
/// assignment is malformed or walks through a non-map.
void apply_override(YAML::Node& root, const std::string& assignment);

/// A copy of `base` with `over` laid on top: maps merge key by key (recursively),
/// anything else in `over` replaces what `base` has.
YAML::Node merge_over(const YAML::Node& base, const YAML::Node& over);

/// yaml-cpp throws on type queries of a missing key's node; these do not.
inline bool is_map(const YAML::Node& n) { return n.IsDefined() && n.IsMap(); }
inline bool is_sequence(const YAML::Node& n) { return n.IsDefined() && n.IsSequence(); }
/// n[key] when n is a map, else an undefined node (yaml-cpp throws on
/// indexing the node of a missing key).
inline YAML::Node child(const YAML::Node& n, const char* key) {
  return is_map(n) ? n[key] : YAML::Node(YAML::NodeType::Undefined);
}

/// Maps YAML onto plain Params structs while collecting every error with its
/// path. Missing keys keep the struct's default; unknown keys are errors (a
/// typo must not silently fall back to a default).
class YamlReader {
 public:
  explicit YamlReader(std::string source) : source_(std::move(source)) {}

  /// Reads `map[key]` into `out` if present. `path` is the map's YAML path.
  template <class T>
  bool get(const YAML::Node& map, const std::string& key, const std::string& path, T& out) {
    if (!is_map(map)) return false;
    const YAML::Node n = map[key];
    if (!n.IsDefined()) return false;
    try {
      out = n.as<T>();
      return true;
    } catch (const YAML::Exception&) {
      add(join(path, key), std::string("expected ") + type_name<T>() + " (got '" + dump(n) + "')",
          n);
      return false;
    }
  }

  /// Reports keys of `map` that are not in `allowed`.
  /// A key of a map section and the Params field it fills.
  struct Field {
    const char* key;
    std::variant<double*, int*, bool*, std::uint64_t*, std::size_t*, std::string*> target;
  };
  /// Reads every field present in `map` and reports keys that are neither a
  /// field nor in `other_keys` (sub-sections read separately): each key is
  /// named once, for both the read and the unknown-key check.
  void read_fields(const YAML::Node& map, const std::string& path,
                   std::initializer_list<Field> fields,
                   std::initializer_list<const char*> other_keys = {});

  void expect_keys(const YAML::Node& map, const std::string& path,
                   std::initializer_list<const char*> allowed);
  /// Requires `node` to be a map (or absent). Returns false and records an error otherwise.
  bool expect_map(const YAML::Node& node, const std::string& path);
  /// Adds the messages of a Params::validate() ("field: message") under `path`,
  /// with the line of the offending field when it is in `map`.
  void add_validation(const YAML::Node& map, const std::string& path,
                      const std::vector<std::string>& errors);
  void add(const std::string& path, const std::string& message,
           const YAML::Node& at = YAML::Node());

  bool ok() const { return errors_.empty(); }
  const std::vector<std::string>& errors() const { return errors_; }
  /// Throws ConfigError when any error was recorded.
  void throw_if_errors() const;

  static std::string join(const std::string& path, const std::string& key);
  static std::string dump(const YAML::Node& n);

 private:
  template <class T>
  static const char* type_name() {
    if constexpr (std::is_same_v<T, bool>) {
      return "true or false";
    } else if constexpr (std::is_integral_v<T>) {
      return "an integer";
    } else if constexpr (std::is_floating_point_v<T>) {
      return "a number";
    } else if constexpr (std::is_same_v<T, std::string>) {
      return "a string";
    } else {
      return "a value of the right type";
    }
  }

  void report_unknown(const YAML::Node& map, const std::string& path,
                      const std::vector<const char*>& allowed);

  std::string source_;
  std::vector<std::string> errors_;
};

/// Reads `n` as a list of exactly `size` numbers into `out`; records the
/// error (with `path`) and returns false otherwise.
bool read_vec(YamlReader& r, const YAML::Node& n, const std::string& path, std::size_t size,
              std::vector<double>& out);

}  // namespace we::config
