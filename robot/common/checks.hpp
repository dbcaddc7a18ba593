#pragma once

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

// The one place where Params::validate() rules are phrased, so every part
// reports a bad value the same way: "field: must be ... (got value)".
namespace we::common {

inline std::string format_value(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

/// Adds "name: rule (got v)" to `errors`.
inline void fail(std::vector<std::string>& errors, std::string_view name, std::string_view rule,
                 double v) {
  errors.push_back(std::string(name) + ": " + std::string(rule) + " (got " + format_value(v) + ")");
}

/// v must be a finite number above zero.
inline void require_positive(std::vector<std::string>& errors, std::string_view name, double v) {
  if (!(v > 0.0) || !std::isfinite(v)) fail(errors, name, "must be a positive number", v);
}

/// v must be finite and at least zero.
inline void require_non_negative(std::vector<std::string>& errors, std::string_view name,
                                 double v) {
  if (!(v >= 0.0) || !std::isfinite(v)) fail(errors, name, "must be >= 0", v);
}

/// Appends `in` to `out` with `prefix` before each entry ("kinematics." + "gear_ratio: ...").
inline void add_prefixed(std::vector<std::string>& out, std::string_view prefix,
                         const std::vector<std::string>& in) {
  for (const auto& e : in) out.push_back(std::string(prefix) + e);
}

/// "what: e1; e2;" for an exception message.
inline std::string join_errors(std::string_view what, const std::vector<std::string>& errors) {
  std::string msg = std::string(what) + ":";
  for (const auto& e : errors) msg += " " + e + ";";
  return msg;
}

/// `params` when its validate() finds nothing, else std::invalid_argument
/// naming `what` and every problem: for constructors that check their
/// Params in the member-initialiser list.
template <class Params>
const Params& validated(const Params& params, std::string_view what) {
  if (auto errors = params.validate(); !errors.empty())
    throw std::invalid_argument(join_errors(what, errors));
  return params;
}

}  // namespace we::common
