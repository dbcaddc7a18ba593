#include "robot/mission/schedule.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <vector>

namespace we::mission {
namespace {

// Europe/Berlin 2026: clocks forward on 29 March at 01:00 UTC (02:00 CET ->
// 03:00 CEST), back on 25 October at 01:00 UTC (03:00 CEST -> 02:00 CET).
constexpr const char* kBerlin = "Europe/Berlin";

UnixSeconds at(const std::string& text, const std::string& zone = kBerlin) {
  std::string why;
  const auto t = parse_time(text, zone, &why);
  if (!t) throw std::invalid_argument(why);
  return *t;
}

std::vector<std::string> local_times(const ScheduleRule& rule, const std::string& from_local,
                                     int count) {
  std::vector<std::string> out;
  for (const auto t : rule.next_n(at(from_local), count))
    out.push_back(format_local(t, rule.spec().time_zone));
  return out;
}

ScheduleSpec cron(const std::string& rule, const std::string& zone = kBerlin) {
  ScheduleSpec s;
  s.name = "test";
  s.mission_id = 1;
  s.time_zone = zone;
  s.kind = ScheduleKind::kCron;
  s.cron = rule;
  return s;
}

ScheduleSpec interval(const std::string& anchor_local, std::int64_t every_s) {
  ScheduleSpec s;
  s.name = "test";
  s.mission_id = 1;
  s.time_zone = kBerlin;
  s.kind = ScheduleKind::kInterval;
  s.anchor_utc_s = at(anchor_local);
  s.every_s = every_s;
  return s;
}

TEST(ScheduleTime, ParsesLocalTimesInTheZoneAndInstantsWithTheirOffset) {
  EXPECT_EQ(format_utc(at("2026-01-15T12:00")), "2026-01-15T11:00:00Z");        // CET
  EXPECT_EQ(format_utc(at("2026-07-15T12:00")), "2026-07-15T10:00:00Z");        // CEST
  EXPECT_EQ(format_utc(at("2026-07-15T12:00:30Z")), "2026-07-15T12:00:30Z");    // an instant
  EXPECT_EQ(format_utc(at("2026-07-15T12:00-04:00")), "2026-07-15T16:00:00Z");  // an offset
  EXPECT_EQ(format_local(at("2026-07-15T10:00Z"), kBerlin), "2026-07-15T12:00:00+02:00");
  EXPECT_EQ(format_local(at("2026-07-15T10:00Z"), "America/New_York"), "2026-07-15T06:00:00-04:00");
  // A local time passed twice is its first passing (CEST).
  EXPECT_EQ(format_utc(at("2026-10-25T02:30")), "2026-10-25T00:30:00Z");
}

TEST(ScheduleTime, RefusesTimesThatAreNotTimesWithTheReason) {
  std::string why;
  EXPECT_FALSE(parse_time("2026-03-29T02:30", kBerlin, &why));
  EXPECT_NE(why.find("does not exist in Europe/Berlin"), std::string::npos) << why;
  EXPECT_FALSE(parse_time("2026-02-30T10:00", kBerlin, &why));
  EXPECT_NE(why.find("not a calendar date"), std::string::npos) << why;
  EXPECT_FALSE(parse_time("tomorrow", kBerlin, &why));
  EXPECT_NE(why.find("is not a time like"), std::string::npos) << why;
  EXPECT_FALSE(parse_time("2026-06-01T10:00+2", kBerlin, &why));
  EXPECT_FALSE(parse_time("2026-06-01T10:00", "Mars/Olympus_Mons", &why));
  EXPECT_NE(why.find("no time zone"), std::string::npos) << why;
  EXPECT_EQ(parse_time_of_day("22:00"), 22 * 60);
  EXPECT_EQ(parse_time_of_day("24:00"), 1440);
  EXPECT_FALSE(parse_time_of_day("24:30"));
  EXPECT_FALSE(parse_time_of_day("7:00"));
}

TEST(ScheduleRule, CronDailyRunsAtTheLocalTimeOnBothSidesOfEachChange) {
  const ScheduleRule daily(cron("0 6 * * *"));
  EXPECT_EQ(local_times(daily, "2026-03-27T12:00", 4),
            (std::vector<std::string>{"2026-03-28T06:00:00+01:00", "2026-03-29T06:00:00+02:00",
                                      "2026-03-30T06:00:00+02:00", "2026-03-31T06:00:00+02:00"}));
  EXPECT_EQ(local_times(daily, "2026-10-24T12:00", 2),
            (std::vector<std::string>{"2026-10-25T06:00:00+01:00", "2026-10-26T06:00:00+01:00"}));
}

TEST(ScheduleRule, CronTimeTheClocksSkipRunsOnceWhenTheyJump) {
  // 02:30 does not exist on 29 March: the run is at the jump (03:00 CEST),
  // and a rule for 03:00 the same day is the same instant, run once.
  const ScheduleRule skipped(cron("30 2 * * *"));
  EXPECT_EQ(local_times(skipped, "2026-03-28T12:00", 2),
            (std::vector<std::string>{"2026-03-29T03:00:00+02:00", "2026-03-30T02:30:00+02:00"}));
  const ScheduleRule both(cron("0,30 2,3 * * *"));
  EXPECT_EQ(local_times(both, "2026-03-29T00:00", 3),
            (std::vector<std::string>{"2026-03-29T03:00:00+02:00", "2026-03-29T03:30:00+02:00",
                                      "2026-03-30T02:00:00+02:00"}));
}

TEST(ScheduleRule, CronTimeTheClocksPassTwiceRunsOnceUnlessTheHourIsAWildcard) {
  const ScheduleRule fixed(cron("30 2 * * *"));
  EXPECT_EQ(local_times(fixed, "2026-10-25T00:00", 2),
            (std::vector<std::string>{"2026-10-25T02:30:00+02:00", "2026-10-26T02:30:00+01:00"}));
  // Every hour at :30: the repeated 02:30 runs in both passings, so the
  // runs stay an hour apart in elapsed time.
  const ScheduleRule hourly(cron("30 * * * *"));
  EXPECT_EQ(local_times(hourly, "2026-10-25T01:45", 3),
            (std::vector<std::string>{"2026-10-25T02:30:00+02:00", "2026-10-25T02:30:00+01:00",
                                      "2026-10-25T03:30:00+01:00"}));
}

TEST(ScheduleRule, CronInTheSouthernHemisphereFollowsItsOwnChanges) {
  // Australia/Sydney 2026: back on 5 April (03:00 AEDT -> 02:00 AEST),
  // forward on 4 October (02:00 AEST -> 03:00 AEDT).
  const ScheduleRule night(cron("15 2 * * *", "Australia/Sydney"));
  EXPECT_EQ(local_times(night, "2026-04-04T12:00", 2),
            (std::vector<std::string>{"2026-04-05T02:15:00+11:00", "2026-04-06T02:15:00+10:00"}));
  std::string why;
  const auto from = parse_time("2026-10-03T12:00", "Australia/Sydney", &why);
  ASSERT_TRUE(from) << why;
  const auto runs = night.next_n(*from, 2);
  ASSERT_EQ(runs.size(), 2u);
  EXPECT_EQ(format_local(runs[0], "Australia/Sydney"), "2026-10-04T03:00:00+11:00");
  EXPECT_EQ(format_local(runs[1], "Australia/Sydney"), "2026-10-05T02:15:00+11:00");
}

TEST(ScheduleRule, CronDayOfMonthAndDayOfWeekFollowVixieCron) {
  // Both restricted: either matches (the 1st, and every Monday).
  const ScheduleRule either(cron("0 12 1 * mon"));
  EXPECT_EQ(local_times(either, "2026-06-01T13:00", 3),
            (std::vector<std::string>{"2026-06-08T12:00:00+02:00", "2026-06-15T12:00:00+02:00",
                                      "2026-06-22T12:00:00+02:00"}));
  EXPECT_EQ(local_times(either, "2026-06-29T13:00", 1),
            (std::vector<std::string>{"2026-07-01T12:00:00+02:00"}));
  // Steps, ranges and lists.
  const ScheduleRule steps(cron("*/20 22-23,0-1 * * *"));
  EXPECT_EQ(local_times(steps, "2026-06-01T23:30", 4),
            (std::vector<std::string>{"2026-06-01T23:40:00+02:00", "2026-06-02T00:00:00+02:00",
                                      "2026-06-02T00:20:00+02:00", "2026-06-02T00:40:00+02:00"}));
  // 29 February: the next leap year.
  const ScheduleRule leap(cron("0 0 29 feb *"));
  EXPECT_EQ(local_times(leap, "2026-01-01T00:00", 1),
            (std::vector<std::string>{"2028-02-29T00:00:00+01:00"}));
}

TEST(ScheduleRule, RefusesMalformedCronRulesNamingTheField) {
  std::string why;
  EXPECT_FALSE(detail::parse_cron("0 6 * *", &why));
  EXPECT_NE(why.find("five fields"), std::string::npos) << why;
  EXPECT_FALSE(detail::parse_cron("0 25 * * *", &why));
  EXPECT_NE(why.find("hour: '25' is outside 0-23"), std::string::npos) << why;
  EXPECT_FALSE(detail::parse_cron("*/0 * * * *", &why));
  EXPECT_NE(why.find("minute:"), std::string::npos) << why;
  EXPECT_FALSE(detail::parse_cron("0 0 * foo *", &why));
  EXPECT_NE(why.find("month: 'foo' is not a value"), std::string::npos) << why;
  EXPECT_FALSE(detail::parse_cron("0 0 5-1 * *", &why));
  EXPECT_NE(why.find("runs backwards"), std::string::npos) << why;
  EXPECT_FALSE(detail::parse_cron("0 0 30 2 *", &why));
  EXPECT_NE(why.find("no day of the year"), std::string::npos) << why;
  EXPECT_FALSE(detail::parse_cron("0 0 1,,2 * *", &why));
  EXPECT_THROW(ScheduleRule(cron("0 0 30 2 *")), std::invalid_argument);
  const auto sunday = detail::parse_cron("0 0 * * 7", &why);
  ASSERT_TRUE(sunday);
  EXPECT_EQ(sunday->days_of_week, 1u);
}

TEST(ScheduleRule, IntervalKeepsElapsedTimeSoTheLocalClockShiftsAtAChange) {
  // Every six hours from midnight CET: after the spring change the runs are
  // at 01, 07, 13, 19 local (same solar time), and back at 00, 06 ... after
  // the autumn one.
  const ScheduleRule six(interval("2026-03-01T00:00", 6 * 3600));
  EXPECT_EQ(local_times(six, "2026-03-28T20:00", 5),
            (std::vector<std::string>{"2026-03-29T00:00:00+01:00", "2026-03-29T07:00:00+02:00",
                                      "2026-03-29T13:00:00+02:00", "2026-03-29T19:00:00+02:00",
                                      "2026-03-30T01:00:00+02:00"}));
  EXPECT_EQ(local_times(six, "2026-10-24T20:00", 3),
            (std::vector<std::string>{"2026-10-25T01:00:00+02:00", "2026-10-25T06:00:00+01:00",
                                      "2026-10-25T12:00:00+01:00"}));
  // Nothing before the anchor.
  EXPECT_EQ(local_times(six, "2026-01-01T00:00", 1),
            (std::vector<std::string>{"2026-03-01T00:00:00+01:00"}));
}

TEST(ScheduleRule, WindowKeepsOnlyOccurrencesInsideItAcrossMidnight) {
  ScheduleSpec s = interval("2026-06-01T00:00", 3 * 3600);
  s.window = LocalWindow{22 * 60, 5 * 60};  // night only: 22:00 to 05:00
  const ScheduleRule night(s);
  EXPECT_EQ(local_times(night, "2026-06-01T04:00", 3),
            (std::vector<std::string>{"2026-06-02T00:00:00+02:00", "2026-06-02T03:00:00+02:00",
                                      "2026-06-03T00:00:00+02:00"}));
  s.end_utc_s = at("2026-06-02T01:00");
  EXPECT_EQ(ScheduleRule(s).next_n(at("2026-06-01T04:00"), 5).size(), 1u);
}

TEST(ScheduleRule, DueRunsTheLatestOnTimeOccurrenceAndCountsTheMissed) {
  ScheduleSpec s = interval("2026-06-01T00:00", 3600);
  s.late_grace_s = 300;
  const ScheduleRule hourly(s);
  const UnixSeconds last = at("2026-06-01T10:00");
  EXPECT_FALSE(hourly.due(last, at("2026-06-01T10:59")));
  // On time: run.
  auto d = hourly.due(last, at("2026-06-01T11:02"));
  ASSERT_TRUE(d);
  EXPECT_TRUE(d->run);
  EXPECT_EQ(d->due_utc_s, at("2026-06-01T11:00"));
  EXPECT_EQ(d->missed, 0);
  // Down from 10:30 to 14:03: 11, 12 and 13 missed, 14 on time.
  d = hourly.due(last, at("2026-06-01T14:03"));
  ASSERT_TRUE(d);
  EXPECT_TRUE(d->run);
  EXPECT_FALSE(d->catch_up);
  EXPECT_EQ(d->due_utc_s, at("2026-06-01T14:00"));
  EXPECT_EQ(d->missed, 3);
  EXPECT_EQ(d->first_missed_utc_s, at("2026-06-01T11:00"));
  // Back at 14:30, beyond the grace: skip them all ...
  d = hourly.due(last, at("2026-06-01T14:30"));
  ASSERT_TRUE(d);
  EXPECT_FALSE(d->run);
  EXPECT_EQ(d->missed, 4);
  EXPECT_EQ(d->due_utc_s, at("2026-06-01T14:00"));
  // ... or run once for them.
  s.catch_up = CatchUpPolicy::kRunOnce;
  d = ScheduleRule(s).due(last, at("2026-06-01T14:30"));
  ASSERT_TRUE(d);
  EXPECT_TRUE(d->run);
  EXPECT_TRUE(d->catch_up);
  EXPECT_EQ(d->missed, 4);
}

TEST(ScheduleSpec, ValidateNamesEveryBadField) {
  ScheduleSpec s;
  s.name = "";
  s.mission_id = 0;
  s.time_zone = "Europe/Atlantis";
  s.every_s = 10;
  s.window = LocalWindow{600, 600};
  s.late_grace_s = -1;
  const auto errors = s.validate();
  std::string all;
  for (const auto& e : errors) all += e + "\n";
  for (const char* field :
       {"name:", "mission_id:", "time_zone:", "every_s:", "window:", "late_grace_s:"})
    EXPECT_NE(all.find(field), std::string::npos) << field << " missing from\n" << all;
  EXPECT_TRUE(interval("2026-06-01T00:00", 3600).validate().empty());
}

}  // namespace
}  // namespace we::mission
