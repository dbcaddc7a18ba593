#include "robot/config/yaml_reader.hpp"

#include <algorithm>
#include <sstream>

namespace we::config {

namespace {
std::string summary(const std::string& source, const std::vector<std::string>& errors) {
  std::ostringstream m;
  m << source << ": " << errors.size() << (errors.size() == 1 ? " error" : " errors");
  for (const auto& e : errors) m << "\n  " << e;
  return m.str();
}

std::string line_of(const YAML::Node& n) {
  if (!n.IsDefined()) return "";
  const auto mark = n.Mark();
  if (mark.line < 0) return "";
  return " [line " + std::to_string(mark.line + 1) + "]";
}
}  // namespace

ConfigError::ConfigError(const std::string& source, std::vector<std::string> errors)
    : std::runtime_error(summary(source, errors)), errors_(std::move(errors)) {}

YAML::Node load_yaml_file(const std::filesystem::path& file) {
  try {
    return YAML::LoadFile(file.string());
  } catch (const YAML::BadFile&) {
    throw ConfigError(file.string(), {"cannot open the file"});
  } catch (const YAML::ParserException& e) {
    throw ConfigError(file.string(), {"line " + std::to_string(e.mark.line + 1) + ", column " +
                                      std::to_string(e.mark.column + 1) + ": " + e.msg});
  }
}

namespace {
void set_path(YAML::Node node, const std::vector<std::string>& keys, std::size_t i,
              const YAML::Node& value, const std::string& assignment) {
  if (i + 1 == keys.size()) {
    node[keys[i]] = value;
    return;
  }
  YAML::Node child = node[keys[i]];
  if (!child.IsDefined() || child.IsNull()) child = YAML::Node(YAML::NodeType::Map);
  if (!child.IsMap()) {
    std::string prefix;
    for (std::size_t k = 0; k <= i; ++k) prefix += (k ? "." : "") + keys[k];
    throw ConfigError("--set " + assignment,
                      {prefix + ": is not a map, cannot set a key inside it"});
  }
  set_path(child, keys, i + 1, value, assignment);
}
}  // namespace

void apply_override(YAML::Node& root, const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw ConfigError("--set " + assignment, {"expected key.path=value"});
  }
  const std::string key_path = assignment.substr(0, eq);
  std::vector<std::string> keys;
  std::stringstream ss(key_path);
  for (std::string k; std::getline(ss, k, '.');) {
    if (k.empty()) throw ConfigError("--set " + assignment, {"empty key in '" + key_path + "'"});
    keys.push_back(k);
  }
  if (key_path.back() == '.')
    throw ConfigError("--set " + assignment, {"empty key in '" + key_path + "'"});
  YAML::Node value;
  try {
    value = YAML::Load(assignment.substr(eq + 1));
  } catch (const YAML::Exception& e) {
    throw ConfigError("--set " + assignment, {"value is not valid YAML: " + e.msg});
  }
  if (!root.IsDefined() || root.IsNull()) root = YAML::Node(YAML::NodeType::Map);
  if (!root.IsMap())
    throw ConfigError("--set " + assignment, {"the configuration root is not a map"});
  set_path(root, keys, 0, value, assignment);
}

std::string YamlReader::join(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}

std::string YamlReader::dump(const YAML::Node& n) {
  YAML::Emitter out;
  out << YAML::Flow << n;
  std::string s = out.c_str();
  return s.size() > 60 ? s.substr(0, 57) + "..." : s;
}

void YamlReader::add(const std::string& path, const std::string& message, const YAML::Node& at) {
  errors_.push_back(path + ": " + message + line_of(at));
}

bool YamlReader::expect_map(const YAML::Node& node, const std::string& path) {
  if (!node.IsDefined() || node.IsMap()) return true;
  add(path.empty() ? "(root)" : path, "expected a map of keys (got '" + dump(node) + "')", node);
  return false;
}

YAML::Node merge_over(const YAML::Node& base, const YAML::Node& over) {
  if (!is_map(base) || !is_map(over)) return YAML::Clone(over.IsDefined() ? over : base);
  YAML::Node out = YAML::Clone(base);
  for (const auto& kv : over) {
    if (!kv.first.IsScalar()) {  // a list or map as a key: kept, the reader's key check names it
      out[YAML::Clone(kv.first)] = YAML::Clone(kv.second);
      continue;
    }
    const auto key = kv.first.Scalar();
    out[key] = merge_over(base[key], kv.second);
  }
  return out;
}

void YamlReader::read_fields(const YAML::Node& map, const std::string& path,
                             std::initializer_list<Field> fields,
                             std::initializer_list<const char*> other_keys) {
  if (!is_map(map)) return;
  std::vector<const char*> allowed(other_keys);
  for (const auto& f : fields) {
    allowed.push_back(f.key);
    std::visit([&](auto* target) { get(map, f.key, path, *target); }, f.target);
  }
  report_unknown(map, path, allowed);
}

void YamlReader::expect_keys(const YAML::Node& map, const std::string& path,
                             std::initializer_list<const char*> allowed) {
  report_unknown(map, path, std::vector<const char*>(allowed));
}

void YamlReader::report_unknown(const YAML::Node& map, const std::string& path,
                                const std::vector<const char*>& allowed) {
  if (!is_map(map)) return;
  for (const auto& kv : map) {
    // `{a: 1}: 2` or `[x]: 2` parses as YAML, but no key of ours is a list
    // or a map (as<std::string> threw yaml-cpp's BadConversion here).
    if (!kv.first.IsScalar()) {
      add(path.empty() ? "(root)" : path,
          "a key must be a plain name (got '" + dump(kv.first) + "')", kv.first);
      continue;
    }
    const auto key = kv.first.Scalar();
    const bool known =
        std::any_of(allowed.begin(), allowed.end(), [&](const char* a) { return key == a; });
    if (!known) {
      std::string list;
      for (const char* a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
      add(join(path, key), "unknown key (expected one of: " + list + ")", kv.first);
    }
  }
}

void YamlReader::add_validation(const YAML::Node& map, const std::string& path,
                                const std::vector<std::string>& errors) {
  for (const auto& e : errors) {
    const auto colon = e.find(':');
    const std::string field = colon == std::string::npos ? "" : e.substr(0, colon);
    YAML::Node at;
    if (is_map(map) && !field.empty() && field.find('.') == std::string::npos &&
        field.find('[') == std::string::npos) {
      // A missing key's node is invalid: assigning it throws
      // YAML::InvalidNode (a site file without `name:` did), so keep the
      // line only of a field that is there.
      const YAML::Node n = map[field];
      if (n.IsDefined()) at = n;
    }
    errors_.push_back(join(path, e) + line_of(at));
  }
}

void YamlReader::throw_if_errors() const {
  if (!errors_.empty()) throw ConfigError(source_, errors_);
}

bool read_vec(YamlReader& r, const YAML::Node& n, const std::string& path, std::size_t size,
              std::vector<double>& out) {
  if (!is_sequence(n) || n.size() != size) {
    r.add(path,
          "expected a list of " + std::to_string(size) + " numbers (got '" + YamlReader::dump(n) +
              "')",
          n);
    return false;
  }
  out.clear();
  for (std::size_t i = 0; i < size; ++i) {
    try {
      out.push_back(n[i].as<double>());
    } catch (const YAML::Exception&) {
      r.add(path + "[" + std::to_string(i) + "]",
            "expected a number (got '" + YamlReader::dump(n[i]) + "')", n[i]);
      return false;
    }
  }
  return true;
}

}  // namespace we::config
