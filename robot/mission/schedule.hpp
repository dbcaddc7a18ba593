#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace date {
class time_zone;
}

namespace we::mission {

/// Unix time [s] (UTC, no leap seconds): what schedules store and compare.
using UnixSeconds = std::int64_t;

/// How a schedule's occurrences are laid out.
enum class ScheduleKind {
  /// Every `every_s` of elapsed time from an anchor instant. Across a
  /// daylight-saving change the local clock times shift by the change and
  /// the solar times stay: what a diel flux series wants.
  kInterval,
  /// A five-field cron rule (minute hour day-of-month month day-of-week) on
  /// the site's local wall clock, with Vixie cron's rules at a change: a
  /// time the clocks skip runs when they jump; a time they pass twice runs
  /// once, unless the hour field is '*' (then every passing runs).
  kCron,
};
const char* to_string(ScheduleKind k);
std::optional<ScheduleKind> parse_schedule_kind(std::string_view text);

/// What happens to occurrences missed while the robot was off (or busy past
/// an occurrence's grace): never run them, or run once when it is back.
enum class CatchUpPolicy { kSkip, kRunOnce };
const char* to_string(CatchUpPolicy p);
std::optional<CatchUpPolicy> parse_catch_up(std::string_view text);

/// Local time of day [min since midnight].
struct LocalWindow {
  int start_min = 0;  ///< first minute inside
  int end_min = 0;    ///< first minute outside; <= start_min wraps midnight ("22:00-05:00")
  bool contains(int minute_of_day) const;
};

/// A recurring run of a stored mission (table `schedules`).
struct ScheduleSpec {
  std::string name;
  std::int64_t mission_id = 0;    ///< the stored mission it starts
  std::string time_zone = "UTC";  ///< IANA name: the site's, for cron rules and windows
  ScheduleKind kind = ScheduleKind::kInterval;
  UnixSeconds anchor_utc_s = 0;  ///< kInterval: one occurrence (the others every every_s from it)
  std::int64_t every_s = 3600;   ///< kInterval: the period [s], at least 60
  std::string cron;              ///< kCron: "m h dom mon dow", local time
  /// Occurrences outside this local window do not exist ("night only").
  std::optional<LocalWindow> window;
  CatchUpPolicy catch_up = CatchUpPolicy::kSkip;
  /// An occurrence is on time while it is at most this old [s]; older ones
  /// are missed and go by the catch-up policy.
  double late_grace_s = 300.0;
  std::optional<UnixSeconds> end_utc_s;  ///< no occurrence after this
  bool enabled = true;

  /// Field errors ("every_s: must be at least 60 (got 5)"), the time zone
  /// and the cron rule included.
  std::vector<std::string> validate() const;
};

namespace detail {
/// A parsed cron rule: one bit per value that matches.
struct CronFields {
  std::uint64_t minutes = 0;        ///< bit m: minute m (0..59)
  std::uint32_t hours = 0;          ///< bit 0..23
  std::uint32_t days_of_month = 0;  ///< bit 1..31
  std::uint16_t months = 0;         ///< bit 1..12
  std::uint8_t days_of_week = 0;    ///< bit 0..6, 0 Sunday (7 is read as 0)
  bool dom_star = true;             ///< the day-of-month field starts with '*' ...
  bool dow_star = true;             ///< ... or the day-of-week one: both must match; else either
  bool hour_star = true;  ///< the hour field starts with '*': repeated local hours run again
};
/// Empty with `why` naming the field and the fault when `text` is not a
/// five-field rule ("hour: 25 is outside 0-23").
std::optional<CronFields> parse_cron(const std::string& text, std::string* why);
}  // namespace detail

/// A ScheduleSpec compiled: the zone looked up in the system tzdata, the
/// cron rule parsed. Cheap to copy; thread-safe to query.
class ScheduleRule {
 public:
  /// Throws std::invalid_argument with every field error of the spec.
  explicit ScheduleRule(const ScheduleSpec& spec);

  const ScheduleSpec& spec() const { return spec_; }
  /// The first occurrence strictly after `after` (window and end applied);
  /// empty when there is none within ten years.
  std::optional<UnixSeconds> next_after(UnixSeconds after) const;
  /// Up to `count` occurrences after `after`, in order.
  std::vector<UnixSeconds> next_n(UnixSeconds after, int count) const;

  /// What the scheduler does at `now` given the last occurrence it dealt
  /// with (`last_due`): nothing, a run, or missed occurrences to record.
  struct Due {
    UnixSeconds due_utc_s = 0;  ///< the latest occurrence at or before now
    bool run = false;           ///< start the mission now
    bool catch_up = false;      ///< the run is the catch-up for missed occurrences
    /// Occurrences after last_due that will never run (late beyond the
    /// grace, or superseded by a later one), counted up to kMaxCounted.
    std::int64_t missed = 0;
    UnixSeconds first_missed_utc_s = 0;
  };
  static constexpr std::int64_t kMaxCounted = 100000;
  std::optional<Due> due(UnixSeconds last_due, UnixSeconds now) const;

 private:
  bool in_window(UnixSeconds t) const;
  std::optional<UnixSeconds> next_raw(UnixSeconds after) const;
  std::optional<UnixSeconds> next_cron(UnixSeconds after) const;

  ScheduleSpec spec_;
  const date::time_zone* zone_ = nullptr;
  detail::CronFields cron_;
};

/// "2026-03-29T01:00:00Z".
std::string format_utc(UnixSeconds t);
/// "2026-03-29T03:00:00+02:00" in `time_zone` (IANA); throws
/// std::invalid_argument for an unknown zone.
std::string format_local(UnixSeconds t, const std::string& time_zone);
/// Parses "YYYY-MM-DDTHH:MM[:SS]" followed by "Z", "+HH:MM" or "-HH:MM"
/// (an instant), or by nothing (a local time in `time_zone`; a time the
/// clocks skip is refused, one they pass twice is its first passing).
/// Empty with `why` set when the text is not such a time.
std::optional<UnixSeconds> parse_time(const std::string& text, const std::string& time_zone,
                                      std::string* why);
/// "HH:MM" -> minutes since midnight; empty unless 00:00 to 24:00.
std::optional<int> parse_time_of_day(const std::string& text);
std::string format_time_of_day(int minute_of_day);
/// Whether the system tzdata knows the IANA zone name.
bool is_known_time_zone(const std::string& time_zone);

}  // namespace we::mission
