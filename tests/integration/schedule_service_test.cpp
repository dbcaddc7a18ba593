#include "server/api/schedule_service.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <memory>
#include <string>
#include <vector>

#include "db/migrations.hpp"
#include "db/mission_repository.hpp"
#include "db/schedule_repository.hpp"
#include "db/site_repository.hpp"
#include "tests/test_paths.hpp"

namespace we::server {
namespace {

using mission::UnixSeconds;
constexpr const char* kZone = "Europe/Copenhagen";  // the same rules as Berlin: 29 Mar, 25 Oct

UnixSeconds at(const std::string& local) {
  std::string why;
  const auto t = mission::parse_time(local, kZone, &why);
  EXPECT_TRUE(t) << why;
  return t.value_or(0);
}

// The robot as the scheduler sees it: whether a mission runs, the starts it
// was asked for, and what it says became of them.
struct FakePort final : MissionPort {
  bool active = false;
  Fate fate_of_starts = Fate::kStarted;
  std::string refusal;
  std::vector<runtime::StartMission> starts;
  bool mission_active() override { return active; }
  runtime::CommandResult start(const runtime::StartMission& cmd) override {
    starts.push_back(cmd);
    return {true, "queued"};
  }
  Fate fate(const std::string&, std::string* why) override {
    if (fate_of_starts == Fate::kRefused && why) *why = refusal;
    return fate_of_starts;
  }
};

// A database with the site, a stored mission and one schedule, and a
// scheduler on a clock the test moves.
struct Rig {
  explicit Rig(mission::ScheduleSpec schedule, UnixSeconds created) : now(created) {
    db::Database db(path());
    db::migrate(db);
    site::Site s;
    s.name = "fen";
    s.time_zone = kZone;
    s.datum = {56.2, 9.6, 60.0};
    s.rings = {{"R1", {0.0, 0.0}, 0.05, 0.2, 0.0}};
    db::SiteRepository(db).upsert(s);
    mission::MissionSpec m;
    m.name = "transect";
    m.site = "fen";
    m.rings = {"R1"};
    const auto mid = db::MissionRepository(db).add(m);
    EXPECT_TRUE(mid.ok()) << mid.message;
    schedule.mission_id = mid.id;
    const auto sid = db::ScheduleRepository(db).add(schedule, created);
    EXPECT_TRUE(sid.ok()) << sid.message;
    schedule_id = sid.id;
    restart();
  }
  std::filesystem::path path() const { return dir.path() / "robot.db"; }
  // A new service on the same file: what a reboot of the robot does.
  void restart() {
    service.reset();
    service = std::make_unique<ScheduleService>(path(), port, [this] { return now; });
  }
  // Ticks every `step_s` from now to `until`.
  void run_until(UnixSeconds until, int step_s = 60) {
    for (; now <= until; now += step_s) service->tick();
    now = until;
  }
  std::vector<db::FiringRow> firings() {
    db::Database db(path());
    auto f = db::ScheduleRepository(db).firings(schedule_id, 1000);
    std::reverse(f.begin(), f.end());
    return f;
  }
  std::vector<std::string> local_dues() {
    std::vector<std::string> out;
    for (const auto& f : firings()) out.push_back(mission::format_local(f.due_utc_s, kZone));
    return out;
  }

  test::TempDir dir;
  FakePort port;
  UnixSeconds now;
  std::int64_t schedule_id = 0;
  std::unique_ptr<ScheduleService> service;
};

mission::ScheduleSpec cron(const std::string& rule) {
  mission::ScheduleSpec s;
  s.name = "night";
  s.kind = mission::ScheduleKind::kCron;
  s.cron = rule;
  s.time_zone = kZone;
  return s;
}

mission::ScheduleSpec hourly(UnixSeconds anchor) {
  mission::ScheduleSpec s;
  s.name = "hourly";
  s.kind = mission::ScheduleKind::kInterval;
  s.anchor_utc_s = anchor;
  s.every_s = 3600;
  s.time_zone = kZone;
  return s;
}

TEST(ScheduleService, FiresAtTheLocalTimeAcrossTheSpringChangeAndSurvivesARestart) {
  Rig rig(cron("30 2 * * *"), at("2026-03-27T12:00"));
  rig.run_until(at("2026-03-29T12:00"));
  rig.restart();
  rig.run_until(at("2026-03-31T12:00"));
  // 02:30 does not exist on the 29th: that run is at the jump, 03:00 CEST.
  EXPECT_EQ(rig.local_dues(),
            (std::vector<std::string>{"2026-03-28T02:30:00+01:00", "2026-03-29T03:00:00+02:00",
                                      "2026-03-30T02:30:00+02:00", "2026-03-31T02:30:00+02:00"}));
  for (const auto& f : rig.firings()) {
    EXPECT_EQ(f.outcome, "started") << f.message;
    EXPECT_EQ(f.missed, 0);
  }
  ASSERT_EQ(rig.port.starts.size(), 4u);
  EXPECT_EQ(rig.port.starts[0].spec.name, "transect");
  EXPECT_EQ(rig.port.starts[0].spec.rings, (std::vector<std::string>{"R1"}));
  EXPECT_EQ(rig.port.starts[0].schedule_id, rig.schedule_id);
  EXPECT_EQ(rig.port.starts[1].run_key, "schedule-" + std::to_string(rig.schedule_id) + "-" +
                                            std::to_string(at("2026-03-29T03:00")));
}

TEST(ScheduleService, FiresOnceInTheAutumnsRepeatedHourAndTwiceForAWildcardHour) {
  Rig rig(cron("30 2 * * *"), at("2026-10-24T12:00"));
  rig.run_until(at("2026-10-26T12:00"));
  EXPECT_EQ(rig.local_dues(),
            (std::vector<std::string>{"2026-10-25T02:30:00+02:00", "2026-10-26T02:30:00+01:00"}));

  Rig every_hour(cron("30 * * * *"), at("2026-10-25T01:45"));
  every_hour.run_until(at("2026-10-25T03:45"));
  EXPECT_EQ(every_hour.local_dues(),
            (std::vector<std::string>{"2026-10-25T02:30:00+02:00", "2026-10-25T02:30:00+01:00",
                                      "2026-10-25T03:30:00+01:00"}));
}

TEST(ScheduleService, SkipsAnOccurrenceWhileThePreviousRunIsStillGoing) {
  Rig rig(hourly(at("2026-06-01T10:00")), at("2026-06-01T09:00"));
  rig.run_until(at("2026-06-01T10:30"));
  rig.port.active = true;  // the 10:00 mission is still out at 11:00
  rig.run_until(at("2026-06-01T11:30"));
  rig.port.active = false;
  rig.run_until(at("2026-06-01T12:30"));
  const auto f = rig.firings();
  ASSERT_EQ(f.size(), 3u);
  EXPECT_EQ(f[0].outcome, "started");
  EXPECT_EQ(f[1].outcome, "skipped_active");
  EXPECT_NE(f[1].message.find("still running"), std::string::npos) << f[1].message;
  EXPECT_TRUE(f[1].run_key.empty());
  EXPECT_EQ(f[2].outcome, "started");
  EXPECT_EQ(rig.port.starts.size(), 2u);
}

TEST(ScheduleService, AfterDowntimeTheMissedOccurrencesGoByTheCatchUpPolicy) {
  for (const auto policy : {mission::CatchUpPolicy::kSkip, mission::CatchUpPolicy::kRunOnce}) {
    SCOPED_TRACE(mission::to_string(policy));
    auto spec = hourly(at("2026-06-01T10:00"));
    spec.catch_up = policy;
    Rig rig(spec, at("2026-06-01T09:00"));
    rig.run_until(at("2026-06-01T10:05"));
    // Off from 10:05 to 15:20: 11, 12, 13, 14 and 15 (20 min late, beyond
    // the 5 min grace) were missed.
    rig.service.reset();
    rig.now = at("2026-06-01T15:20");
    rig.restart();
    rig.service->tick();
    rig.service->tick();
    const auto f = rig.firings();
    ASSERT_EQ(f.size(), 2u);
    EXPECT_EQ(f[1].due_utc_s, at("2026-06-01T15:00"));
    EXPECT_EQ(f[1].missed, 5);
    EXPECT_NE(f[1].message.find("5 occurrence(s) from 2026-06-01T09:00:00Z missed"),
              std::string::npos)
        << f[1].message;
    if (policy == mission::CatchUpPolicy::kSkip) {
      EXPECT_EQ(f[1].outcome, "skipped_missed");
      EXPECT_EQ(rig.port.starts.size(), 1u);
    } else {
      EXPECT_EQ(f[1].outcome, "started");
      EXPECT_NE(f[1].message.find("catch-up"), std::string::npos) << f[1].message;
      EXPECT_EQ(rig.port.starts.size(), 2u);
    }
    // Nothing is owed twice: the next run is 16:00, on time.
    rig.run_until(at("2026-06-01T16:01"));
    EXPECT_EQ(rig.firings().size(), 3u);
    EXPECT_EQ(rig.firings().back().missed, 0);
  }
}

TEST(ScheduleService, ARefusedOrUnansweredStartIsRecordedWithTheReason) {
  Rig rig(hourly(at("2026-06-01T10:00")), at("2026-06-01T09:00"));
  rig.port.fate_of_starts = MissionPort::Fate::kRefused;
  rig.port.refusal = "the battery (25 %) has 47 Wh above the low-battery threshold";
  rig.run_until(at("2026-06-01T10:02"));
  rig.port.fate_of_starts = MissionPort::Fate::kPending;  // the robot never answers
  rig.run_until(at("2026-06-01T11:02"), 10);
  const auto f = rig.firings();
  ASSERT_EQ(f.size(), 2u);
  EXPECT_EQ(f[0].outcome, "refused");
  EXPECT_EQ(f[0].message, rig.port.refusal);
  EXPECT_EQ(f[1].outcome, "refused");
  EXPECT_NE(f[1].message.find("did not start it within 30 s"), std::string::npos) << f[1].message;
}

TEST(ScheduleService, ADisabledScheduleDoesNotFireAndEnablingOwesNothing) {
  Rig rig(hourly(at("2026-06-01T10:00")), at("2026-06-01T09:00"));
  {
    db::Database db(rig.path());
    ASSERT_TRUE(db::ScheduleRepository(db).set_enabled(rig.schedule_id, false, rig.now).ok());
  }
  rig.restart();
  rig.run_until(at("2026-06-01T13:30"));
  EXPECT_TRUE(rig.firings().empty());
  // Enabled through a store job (as the REST route does) at 13:30.
  bool replied = false;
  ASSERT_TRUE(rig.service->submit([&](ScheduleService::Store* store, const std::string& error) {
    ASSERT_NE(store, nullptr) << error;
    EXPECT_TRUE(
        db::ScheduleRepository(store->db).set_enabled(rig.schedule_id, true, store->now).ok());
    store->changed();
    replied = true;
  }));
  rig.service->run_jobs();
  EXPECT_TRUE(replied);
  rig.run_until(at("2026-06-01T14:01"));
  const auto f = rig.firings();
  ASSERT_EQ(f.size(), 1u);
  EXPECT_EQ(f[0].due_utc_s, at("2026-06-01T14:00"));
  EXPECT_EQ(f[0].missed, 0);
}

}  // namespace
}  // namespace we::server
