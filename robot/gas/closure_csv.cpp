#include "robot/gas/closure_csv.hpp"

#include <charconv>
#include <sstream>

#include "robot/gas/licor_file.hpp"

namespace we::gas {

std::vector<std::string> split_fields(const std::string& line, char sep) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  for (std::string f; std::getline(ss, f, sep);) out.push_back(f);
  if (!line.empty() && line.back() == sep) out.emplace_back();
  return out;
}

double parse_number(const std::string& text, const std::string& where) {
  std::string t = text;
  while (!t.empty() && (t.back() == '\r' || t.back() == ' ')) t.pop_back();
  while (!t.empty() && t.front() == ' ') t.erase(t.begin());
  double v = 0.0;
  const auto r = std::from_chars(t.data(), t.data() + t.size(), v);
  if (t.empty() || r.ec != std::errc() || r.ptr != t.data() + t.size()) {
    throw ImportError(where + ": expected a number (got '" + text + "')");
  }
  return v;
}

Closure read_closure_csv(std::istream& in, const std::string& file, Gas gas, double scale) {
  std::string line;
  if (!std::getline(in, line)) throw ImportError(file + ":1: empty file");
  const auto header = split_fields(line, ',');
  if (header.size() < 2 || header[0] != "time_s" ||
      (header[1] != "conc" && header[1] != "conc\r")) {
    throw ImportError(file + ":1: expected the header 'time_s,conc' (optionally ',h2o_ppm')");
  }
  const bool has_h2o = header.size() >= 3;
  Closure c;
  c.gas = gas;
  for (int line_no = 2; std::getline(in, line); ++line_no) {
    if (line.empty() || line == "\r") continue;
    const auto f = split_fields(line, ',');
    const std::string where = file + ":" + std::to_string(line_no);
    if (f.size() < header.size())
      throw ImportError(where + ": expected " + std::to_string(header.size()) + " fields");
    c.t_s.push_back(parse_number(f[0], where + ": field time_s"));
    c.conc.push_back(parse_number(f[1], where + ": field conc") * scale);
    if (has_h2o) c.h2o_ppm.push_back(parse_number(f[2], where + ": field h2o_ppm"));
  }
  return c;
}

}  // namespace we::gas
