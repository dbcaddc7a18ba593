#include "robot/mission/schedule.hpp"

#include <date/date.h>
#include <date/tz.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "robot/common/checks.hpp"

// Time zones come from Howard Hinnant's date library on the system tzdata
// (USE_OS_TZDB): the zone rules are the IANA files Debian updates, never a
// rule written here. The cron reader is hand-written: Debian has no C++
// cron library, and five bit masks are smaller than a dependency.

namespace we::mission {

namespace {

using std::chrono::seconds;

constexpr std::int64_t kDayS = 86400;
constexpr std::int64_t kHorizonS = 10 * 366 * kDayS;  // how far next_after looks
constexpr int kMaxWindowSteps = 1000000;              // occurrences tried against a window

std::int64_t floor_div(std::int64_t a, std::int64_t b) {
  std::int64_t q = a / b;
  if ((a % b != 0) && ((a < 0) != (b < 0))) --q;
  return q;
}

const date::time_zone* find_zone(const std::string& name) {
  try {
    return date::locate_zone(name);
  } catch (const std::runtime_error&) {
    return nullptr;
  }
}

std::int64_t offset_at(const date::time_zone* zone, UnixSeconds t) {
  return zone->get_info(date::sys_seconds{seconds{t}}).offset.count();
}

std::string lower(std::string s) {
  for (auto& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

struct CronField {
  const char* name;
  int lo, hi;
  const char* const* names;  // value lo + i is names[i]; null: numbers only
};
constexpr const char* kMonthNames[] = {"jan", "feb", "mar", "apr", "may", "jun",
                                       "jul", "aug", "sep", "oct", "nov", "dec"};
constexpr const char* kDayNames[] = {"sun", "mon", "tue", "wed", "thu", "fri", "sat"};
constexpr CronField kCronFields[] = {{"minute", 0, 59, nullptr},
                                     {"hour", 0, 23, nullptr},
                                     {"day of month", 1, 31, nullptr},
                                     {"month", 1, 12, kMonthNames},
                                     {"day of week", 0, 7, kDayNames}};

bool cron_value(const CronField& f, const std::string& text, int& out) {
  if (f.names != nullptr) {
    const std::string t = lower(text);
    for (int i = 0; i <= f.hi - f.lo && i < (f.lo == 0 ? 7 : 12); ++i) {
      if (t == f.names[i]) {
        out = f.lo + i;
        return true;
      }
    }
  }
  const auto r = std::from_chars(text.data(), text.data() + text.size(), out);
  return r.ec == std::errc() && r.ptr == text.data() + text.size();
}

// One field's bits, or why not.
bool parse_cron_field(const CronField& f, const std::string& text, std::uint64_t& bits,
                      std::string* why) {
  auto fail = [&](const std::string& what) {
    if (why) *why = std::string(f.name) + ": " + what;
    return false;
  };
  if (text.empty()) return fail("is empty");
  bits = 0;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t comma = text.find(',', start);
    const std::string item =
        text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    if (item.empty()) return fail("'" + text + "' has an empty list item");
    std::string range = item;
    int step = 1;
    if (const auto slash = item.find('/'); slash != std::string::npos) {
      range = item.substr(0, slash);
      const std::string s = item.substr(slash + 1);
      const auto r = std::from_chars(s.data(), s.data() + s.size(), step);
      if (r.ec != std::errc() || r.ptr != s.data() + s.size() || step < 1)
        return fail("'" + item + "': the step after '/' must be a positive integer");
    }
    int a = f.lo, b = f.hi;
    if (range != "*") {
      const auto dash = range.find('-');
      const std::string first = range.substr(0, dash);
      if (!cron_value(f, first, a))
        return fail("'" + first + "' is not a value (" + std::to_string(f.lo) + "-" +
                    std::to_string(f.hi) + (f.names ? " or a name" : "") + ")");
      b = a;
      if (dash != std::string::npos) {
        const std::string last = range.substr(dash + 1);
        if (!cron_value(f, last, b))
          return fail("'" + last + "' is not a value (" + std::to_string(f.lo) + "-" +
                      std::to_string(f.hi) + (f.names ? " or a name" : "") + ")");
      } else if (item.find('/') != std::string::npos) {
        b = f.hi;  // "5/15": from 5 to the end, as Vixie cron reads it
      }
      if (a < f.lo || a > f.hi || b < f.lo || b > f.hi)
        return fail("'" + range + "' is outside " + std::to_string(f.lo) + "-" +
                    std::to_string(f.hi));
      if (a > b) return fail("'" + range + "' runs backwards");
    }
    for (int v = a; v <= b; v += step) bits |= std::uint64_t{1} << v;
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return true;
}

}  // namespace

const char* to_string(ScheduleKind k) { return k == ScheduleKind::kCron ? "cron" : "interval"; }
std::optional<ScheduleKind> parse_schedule_kind(std::string_view text) {
  if (text == "interval") return ScheduleKind::kInterval;
  if (text == "cron") return ScheduleKind::kCron;
  return std::nullopt;
}
const char* to_string(CatchUpPolicy p) {
  return p == CatchUpPolicy::kRunOnce ? "run_once" : "skip";
}
std::optional<CatchUpPolicy> parse_catch_up(std::string_view text) {
  if (text == "skip") return CatchUpPolicy::kSkip;
  if (text == "run_once") return CatchUpPolicy::kRunOnce;
  return std::nullopt;
}

bool LocalWindow::contains(int minute_of_day) const {
  if (start_min < end_min) return minute_of_day >= start_min && minute_of_day < end_min;
  return minute_of_day >= start_min || minute_of_day < end_min;
}

namespace detail {

std::optional<CronFields> parse_cron(const std::string& text, std::string* why) {
  std::istringstream in(text);
  std::vector<std::string> fields;
  for (std::string f; in >> f;) fields.push_back(f);
  if (fields.size() != 5) {
    if (why)
      *why = "a cron rule has five fields, minute hour day-of-month month day-of-week (got " +
             std::to_string(fields.size()) + " in '" + text + "')";
    return std::nullopt;
  }
  std::uint64_t bits[5] = {};
  for (int i = 0; i < 5; ++i)
    if (!parse_cron_field(kCronFields[i], fields[static_cast<std::size_t>(i)], bits[i], why))
      return std::nullopt;
  CronFields c;
  c.minutes = bits[0];
  c.hours = static_cast<std::uint32_t>(bits[1]);
  c.days_of_month = static_cast<std::uint32_t>(bits[2]);
  c.months = static_cast<std::uint16_t>(bits[3]);
  c.days_of_week = static_cast<std::uint8_t>((bits[4] | (bits[4] >> 7)) & 0x7f);  // 7 is Sunday
  c.hour_star = fields[1].front() == '*';
  c.dom_star = fields[2].front() == '*';
  c.dow_star = fields[4].front() == '*';
  // A rule no calendar day satisfies ("0 0 30 2 *") would never run.
  if (c.dow_star || !c.dom_star) {
    bool possible = false;
    constexpr int kLongest[] = {0, 31, 29, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
    for (int m = 1; m <= 12 && !possible; ++m)
      if (c.months & (1u << m))
        for (int d = 1; d <= kLongest[m] && !possible; ++d) possible = (c.days_of_month >> d) & 1u;
    if (!possible) {
      if (why)
        *why = "no day of the year matches day of month '" + fields[2] + "' in month '" +
               fields[3] + "'";
      return std::nullopt;
    }
  }
  return c;
}

}  // namespace detail

std::vector<std::string> ScheduleSpec::validate() const {
  std::vector<std::string> errors;
  if (name.empty() || name.size() > 64)
    errors.push_back("name: must be 1 to 64 characters (got " + std::to_string(name.size()) + ")");
  if (mission_id <= 0)
    common::fail(errors, "mission_id", "must name a stored mission",
                 static_cast<double>(mission_id));
  if (find_zone(time_zone) == nullptr)
    errors.push_back(
        "time_zone: '" + time_zone +
        "' is not an IANA time zone the system tzdata knows (e.g. Europe/Berlin, UTC)");
  if (kind == ScheduleKind::kInterval) {
    if (every_s < 60 || every_s > 366 * kDayS)
      common::fail(errors, "every_s", "must be within [60, 31622400] s",
                   static_cast<double>(every_s));
  } else {
    std::string why;
    if (!detail::parse_cron(cron, &why)) errors.push_back("cron: " + why);
  }
  if (window) {
    auto bad = [](int m) { return m < 0 || m > 1440; };
    if (bad(window->start_min) || bad(window->end_min) || window->start_min == window->end_min)
      errors.push_back("window: start and end must be distinct times of day within 00:00-24:00");
  }
  if (!(late_grace_s >= 0.0 && late_grace_s <= kDayS))
    common::fail(errors, "late_grace_s", "must be within [0, 86400] s", late_grace_s);
  if (end_utc_s && kind == ScheduleKind::kInterval && *end_utc_s < anchor_utc_s)
    errors.push_back("end: must not be before the anchor");
  return errors;
}

ScheduleRule::ScheduleRule(const ScheduleSpec& spec) : spec_(common::validated(spec, "schedule")) {
  zone_ = find_zone(spec_.time_zone);
  if (spec_.kind == ScheduleKind::kCron) cron_ = *detail::parse_cron(spec_.cron, nullptr);
}

bool ScheduleRule::in_window(UnixSeconds t) const {
  if (!spec_.window) return true;
  const std::int64_t local = t + offset_at(zone_, t);
  const auto minute = static_cast<int>(floor_div(local - floor_div(local, kDayS) * kDayS, 60));
  return spec_.window->contains(minute);
}

std::optional<UnixSeconds> ScheduleRule::next_raw(UnixSeconds after) const {
  if (spec_.kind == ScheduleKind::kCron) return next_cron(after);
  const std::int64_t every = spec_.every_s;
  if (after < spec_.anchor_utc_s) return spec_.anchor_utc_s;
  return spec_.anchor_utc_s + (floor_div(after - spec_.anchor_utc_s, every) + 1) * every;
}

std::optional<UnixSeconds> ScheduleRule::next_cron(UnixSeconds after) const {
  const detail::CronFields& c = cron_;
  // The first matching local minute in [lo, hi); minutes before
  // `second_pass_until` are a repeated hour's second passing, which only an
  // hour field of '*' runs.
  auto first_match = [&](std::int64_t lo, std::int64_t hi,
                         std::int64_t second_pass_until) -> std::optional<std::int64_t> {
    for (std::int64_t day = floor_div(lo, kDayS); day * kDayS < hi; ++day) {
      const date::sys_days d{date::days{day}};
      const date::year_month_day ymd{d};
      if (!((c.months >> static_cast<unsigned>(ymd.month())) & 1u)) continue;
      const bool dom = (c.days_of_month >> static_cast<unsigned>(ymd.day())) & 1u;
      const bool dow = (c.days_of_week >> date::weekday{d}.c_encoding()) & 1u;
      if (!((c.dom_star || c.dow_star) ? (dom && dow) : (dom || dow))) continue;
      for (int h = 0; h < 24; ++h) {
        if (!((c.hours >> h) & 1u)) continue;
        const std::int64_t hour_start = day * kDayS + h * 3600;
        if (hour_start + 3600 <= lo) continue;
        if (hour_start >= hi) return std::nullopt;
        for (int m = 0; m < 60; ++m) {
          if (!((c.minutes >> m) & 1u)) continue;
          const std::int64_t lt = hour_start + m * 60;
          if (lt < lo) continue;
          if (lt >= hi) return std::nullopt;
          if (lt < second_pass_until && !c.hour_star) continue;
          return lt;
        }
      }
    }
    return std::nullopt;
  };

  const UnixSeconds horizon = after + kHorizonS;
  UnixSeconds t = (floor_div(after, 60) + 1) * 60;  // minutes strictly after `after`
  while (t <= horizon) {
    const date::sys_info info = zone_->get_info(date::sys_seconds{seconds{t}});
    const std::int64_t begin = info.begin.time_since_epoch().count();
    const std::int64_t end = std::min<std::int64_t>(info.end.time_since_epoch().count(), horizon);
    const std::int64_t off = info.offset.count();
    std::int64_t second_pass_until = std::numeric_limits<std::int64_t>::min();
    if (begin > std::numeric_limits<std::int64_t>::min() / 2) {
      const std::int64_t prev_off = offset_at(zone_, begin - 1);
      // The clocks jumped forward at `begin`: the local times they skipped
      // run at the jump, once, if the jump is after `after`.
      if (prev_off < off && begin > after &&
          first_match(begin + prev_off, begin + off, std::numeric_limits<std::int64_t>::min()))
        return begin;
      // They went back: local [begin + off, begin + prev_off) passes again.
      if (prev_off > off) second_pass_until = begin + prev_off;
    }
    if (const auto lt = first_match(t + off, end + off, second_pass_until)) return *lt - off;
    if (end >= horizon) break;
    t = std::max(t + 60, (floor_div(end - 1, 60) + 1) * 60);
  }
  return std::nullopt;
}

std::optional<UnixSeconds> ScheduleRule::next_after(UnixSeconds after) const {
  UnixSeconds t = after;
  for (int i = 0; i < kMaxWindowSteps; ++i) {
    const auto c = next_raw(t);
    if (!c || *c > after + kHorizonS) return std::nullopt;
    if (spec_.end_utc_s && *c > *spec_.end_utc_s) return std::nullopt;
    if (in_window(*c)) return c;
    t = *c;
  }
  return std::nullopt;
}

std::vector<UnixSeconds> ScheduleRule::next_n(UnixSeconds after, int count) const {
  std::vector<UnixSeconds> out;
  for (int i = 0; i < count; ++i) {
    const auto n = next_after(after);
    if (!n) break;
    out.push_back(*n);
    after = *n;
  }
  return out;
}

std::optional<ScheduleRule::Due> ScheduleRule::due(UnixSeconds last_due, UnixSeconds now) const {
  const auto first = next_after(last_due);
  if (!first || *first > now) return std::nullopt;
  Due d;
  UnixSeconds latest = *first;
  std::int64_t count = 1;
  while (count < kMaxCounted) {
    const auto n = next_after(latest);
    if (!n || *n > now) break;
    latest = *n;
    ++count;
  }
  if (count == kMaxCounted) {
    // Downtime beyond what is worth counting: find the latest occurrence
    // from a day before now (the count says "at least").
    for (UnixSeconds from = now - kDayS; from < now;) {
      const auto n = next_after(from);
      if (!n || *n > now) break;
      latest = *n;
      from = *n;
    }
  }
  d.due_utc_s = latest;
  const bool on_time = static_cast<double>(now - latest) <= spec_.late_grace_s;
  if (on_time) {
    d.run = true;
    d.missed = count - 1;
  } else {
    d.missed = count;
    d.run = spec_.catch_up == CatchUpPolicy::kRunOnce;
    d.catch_up = d.run;
  }
  if (d.missed > 0) d.first_missed_utc_s = *first;
  return d;
}

std::string format_utc(UnixSeconds t) {
  return date::format("%FT%TZ", date::sys_seconds{seconds{t}});
}

std::string format_local(UnixSeconds t, const std::string& time_zone) {
  const auto* zone = find_zone(time_zone);
  if (zone == nullptr) throw std::invalid_argument("unknown time zone '" + time_zone + "'");
  const std::int64_t off = offset_at(zone, t);
  const std::int64_t a = std::abs(off);
  char tail[48];
  std::snprintf(tail, sizeof tail, "%c%02lld:%02lld", off < 0 ? '-' : '+',
                static_cast<long long>(a / 3600), static_cast<long long>(a % 3600 / 60));
  return date::format("%FT%T", date::sys_seconds{seconds{t + off}}) + tail;
}

std::optional<UnixSeconds> parse_time(const std::string& text, const std::string& time_zone,
                                      std::string* why) {
  auto fail = [&](const std::string& w) -> std::optional<UnixSeconds> {
    if (why) *why = "'" + text + "' " + w;
    return std::nullopt;
  };
  const char* shape =
      "is not a time like 2026-06-01T22:00 (local), 2026-06-01T20:00Z or "
      "2026-06-01T22:00+02:00";
  // YYYY-MM-DDTHH:MM[:SS]
  int y = 0, mo = 0, d = 0, h = 0, mi = 0, s = 0;
  auto num = [&](std::size_t at, std::size_t len, int& out) {
    if (at + len > text.size()) return false;
    for (std::size_t i = at; i < at + len; ++i)
      if (!std::isdigit(static_cast<unsigned char>(text[i]))) return false;
    std::from_chars(text.data() + at, text.data() + at + len, out);
    return true;
  };
  if (!num(0, 4, y) || text.size() < 16 || text[4] != '-' || !num(5, 2, mo) || text[7] != '-' ||
      !num(8, 2, d) || (text[10] != 'T' && text[10] != ' ') || !num(11, 2, h) || text[13] != ':' ||
      !num(14, 2, mi))
    return fail(shape);
  std::size_t at = 16;
  if (at < text.size() && text[at] == ':') {
    if (!num(at + 1, 2, s)) return fail(shape);
    at += 3;
  }
  const date::year_month_day ymd{date::year{y}, date::month{static_cast<unsigned>(mo)},
                                 date::day{static_cast<unsigned>(d)}};
  if (!ymd.ok() || h > 23 || mi > 59 || s > 59) return fail("is not a calendar date and time");
  const std::int64_t local =
      date::sys_days{ymd}.time_since_epoch().count() * kDayS + h * 3600 + mi * 60 + s;
  const std::string tail = text.substr(at);
  if (tail == "Z" || tail == "z") return local;
  if (!tail.empty()) {
    int oh = 0, om = 0;
    if (tail.size() != 6 || (tail[0] != '+' && tail[0] != '-') || tail[3] != ':' ||
        !num(at + 1, 2, oh) || !num(at + 4, 2, om) || oh > 23 || om > 59)
      return fail(shape);
    const std::int64_t off = (oh * 3600 + om * 60) * (tail[0] == '-' ? -1 : 1);
    return local - off;
  }
  const auto* zone = find_zone(time_zone);
  if (zone == nullptr) return fail("is a local time, and '" + time_zone + "' is no time zone");
  const auto info = zone->get_info(date::local_seconds{seconds{local}});
  if (info.result == date::local_info::nonexistent)
    return fail("does not exist in " + time_zone + " (the clocks skip it)");
  return local - info.first.offset.count();  // a time passed twice: its first passing
}

std::optional<int> parse_time_of_day(const std::string& text) {
  int h = 0, m = 0;
  if (text.size() != 5 || text[2] != ':') return std::nullopt;
  for (std::size_t i : {0u, 1u, 3u, 4u})
    if (!std::isdigit(static_cast<unsigned char>(text[i]))) return std::nullopt;
  std::from_chars(text.data(), text.data() + 2, h);
  std::from_chars(text.data() + 3, text.data() + 5, m);
  if (m > 59 || h > 24 || (h == 24 && m != 0)) return std::nullopt;
  return h * 60 + m;
}

std::string format_time_of_day(int minute_of_day) {
  char out[32];
  std::snprintf(out, sizeof out, "%02d:%02d", minute_of_day / 60, minute_of_day % 60);
  return out;
}

bool is_known_time_zone(const std::string& time_zone) { return find_zone(time_zone) != nullptr; }

}  // namespace we::mission
