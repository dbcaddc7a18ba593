#include "robot/gas/licor_file.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <ctime>
#include <fstream>
#include <limits>
#include <sstream>

namespace we::gas {

namespace {

std::vector<std::string> split_tabs(const std::string& line) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (true) {
    const auto tab = line.find('\t', start);
    out.push_back(line.substr(start, tab == std::string::npos ? std::string::npos : tab - start));
    if (tab == std::string::npos) break;
    start = tab + 1;
  }
  return out;
}

std::string trim(const std::string& s) {
  const auto a = s.find_first_not_of(" \r\"");
  if (a == std::string::npos) return "";
  const auto b = s.find_last_not_of(" \r\"");
  return s.substr(a, b - a + 1);
}

bool parse_double(const std::string& text, double& out) {
  const std::string t = trim(text);
  if (t.empty()) {
    out = std::numeric_limits<double>::quiet_NaN();
    return true;
  }
  const auto r = std::from_chars(t.data(), t.data() + t.size(), out);
  return r.ec == std::errc() && r.ptr == t.data() + t.size();
}

bool is_text_column(const std::string& name) {
  return name == "REMARK" || name == "DATE" || name == "TIME";
}

}  // namespace

const std::vector<double>* AnalyzerSeries::column(const std::string& name) const {
  const auto it = numeric.find(name);
  return it == numeric.end() ? nullptr : &it->second;
}

std::vector<Gas> AnalyzerSeries::gases() const {
  std::vector<Gas> out;
  for (const auto& [name, gas] :
       {std::pair{"CO2", Gas::kCo2}, {"CH4", Gas::kCh4}, {"N2O", Gas::kN2o}}) {
    if (numeric.contains(name)) out.push_back(gas);
  }
  return out;
}

AnalyzerSeries parse_licor_data(std::istream& in, const std::string& source) {
  AnalyzerSeries s;
  s.source = source;
  std::string line;
  int line_no = 0;
  bool have_header = false;
  auto fail = [&](const std::string& what) -> ImportError {
    return ImportError(source + ":" + std::to_string(line_no) + ": " + what);
  };
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    const auto fields = split_tabs(line);
    const std::string& tag = fields[0];
    if (tag == "DATAH") {
      if (have_header) throw fail("a second DATAH line");
      s.columns.assign(fields.begin() + 1, fields.end());
      const bool has_time =
          std::find(s.columns.begin(), s.columns.end(), "SECONDS") != s.columns.end() &&
          std::find(s.columns.begin(), s.columns.end(), "NANOSECONDS") != s.columns.end();
      if (!has_time) throw fail("DATAH has no SECONDS and NANOSECONDS columns");
      for (std::size_t i = 0; i < s.columns.size(); ++i)
        for (std::size_t k = 0; k < i; ++k)
          if (s.columns[k] == s.columns[i])
            throw fail("DATAH names column " + s.columns[i] + " twice");
      for (const auto& c : s.columns) {
        if (!is_text_column(c)) s.numeric[c];
      }
      have_header = true;
    } else if (tag == "DATAU") {
      if (!have_header) throw fail("DATAU before DATAH");
      // Files may repeat DATAU; the first one counts.
      if (s.units.empty()) {
        for (std::size_t i = 1; i < fields.size() && i - 1 < s.columns.size(); ++i)
          s.units[s.columns[i - 1]] = fields[i];
      }
    } else if (tag == "DATA") {
      if (!have_header) throw fail("DATA before DATAH");
      if (fields.size() != s.columns.size() + 1) {
        throw fail("expected " + std::to_string(s.columns.size()) + " fields after DATA, found " +
                   std::to_string(fields.size() - 1));
      }
      for (std::size_t i = 0; i < s.columns.size(); ++i) {
        const auto& name = s.columns[i];
        if (name == "REMARK") {
          s.remarks.push_back(trim(fields[i + 1]));
          continue;
        }
        if (is_text_column(name)) continue;
        double v = 0.0;
        if (!parse_double(fields[i + 1], v))
          throw fail("field " + name + ": expected a number (got '" + fields[i + 1] + "')");
        s.numeric[name].push_back(v);
      }
      const double sec = s.numeric["SECONDS"].back();
      const double nsec = s.numeric["NANOSECONDS"].back();
      if (!std::isfinite(sec) || !std::isfinite(nsec))
        throw fail("field SECONDS/NANOSECONDS: empty");
      s.t_unix_s.push_back(sec + nsec * 1e-9);
    } else if (!have_header) {
      const auto colon = line.find(':');
      if (colon == std::string::npos)
        throw fail("expected a 'Key: value' header line or DATAH (got '" + line.substr(0, 40) +
                   "')");
      const std::string key = line.substr(0, colon);
      const std::string value = trim(line.substr(colon + 1));
      const auto first = value.find_first_not_of(" \t");  // a value of only tabs is empty
      const std::string v = first == std::string::npos ? std::string() : value.substr(first);
      if (key == "Model") s.model = v;
      if (key == "SN") s.serial = v;
      if (key == "Software Version") s.software_version = v;
      if (key == "Timezone") s.timezone = v;
    } else {
      throw fail("unexpected line starting with '" + tag.substr(0, 20) + "'");
    }
  }
  if (!have_header) throw ImportError(source + ": no DATAH line: not a LI-COR .data file");
  if (s.t_unix_s.empty()) throw ImportError(source + ": no DATA rows");
  return s;
}

AnalyzerSeries read_licor_data(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw ImportError(file.string() + ": cannot open the file");
  return parse_licor_data(in, file.string());
}

Closure closure_from_series(const AnalyzerSeries& series, Gas gas, double start_unix_s,
                            double duration_s, const Chamber& chamber, const std::string& id,
                            SampleClock clock) {
  const std::string col = gas == Gas::kCo2 ? "CO2" : gas == Gas::kCh4 ? "CH4" : "N2O";
  const auto* c = series.column(col);
  if (c == nullptr) throw ImportError(series.source + ": no " + col + " column");
  const auto* h2o = series.column("H2O");
  Closure out;
  out.id = id;
  out.gas = gas;
  out.chamber = chamber;
  const auto* whole = series.column("SECONDS");
  if (clock == SampleClock::kWholeSecond && whole == nullptr)
    throw ImportError(series.source + ": no SECONDS column for the whole-second clock");
  for (std::size_t i = 0; i < series.t_unix_s.size(); ++i) {
    const double t =
        (clock == SampleClock::kWholeSecond ? (*whole)[i] : series.t_unix_s[i]) - start_unix_s;
    if (t < -1e-9 || t > duration_s + 1e-9 || !std::isfinite((*c)[i])) continue;
    out.t_s.push_back(t);
    out.conc.push_back((*c)[i]);
    if (h2o != nullptr) out.h2o_ppm.push_back((*h2o)[i]);
  }
  return out;
}

std::optional<double> parse_iso8601_utc(const std::string& s) {
  int y = 0, mo = 0, d = 0, h = 0, mi = 0;
  double sec = 0.0;
  char sep = 0;
  int consumed = 0;
  if (std::sscanf(s.c_str(), "%4d-%2d-%2d%c%2d:%2d:%lf%n", &y, &mo, &d, &sep, &h, &mi, &sec,
                  &consumed) != 7) {
    return std::nullopt;
  }
  if ((sep != 'T' && sep != ' ') || mo < 1 || mo > 12 || d < 1 || d > 31 || h > 23 || mi > 59 ||
      sec < 0 || sec >= 61) {
    return std::nullopt;
  }
  std::string rest = s.substr(static_cast<std::size_t>(consumed));
  double offset = 0.0;
  if (rest == "Z" || rest.empty()) {
    offset = 0.0;
  } else {
    int oh = 0, om = 0;
    char sign = 0;
    if (std::sscanf(rest.c_str(), "%c%2d:%2d", &sign, &oh, &om) != 3 ||
        (sign != '+' && sign != '-'))
      return std::nullopt;
    offset = (sign == '+' ? 1 : -1) * (oh * 3600.0 + om * 60.0);
  }
  std::tm tm{};
  tm.tm_year = y - 1900;
  tm.tm_mon = mo - 1;
  tm.tm_mday = d;
  tm.tm_hour = h;
  tm.tm_min = mi;
  tm.tm_sec = 0;
  return static_cast<double>(timegm(&tm)) + sec - offset;
}

}  // namespace we::gas
