#include "server/api/schedule_service.hpp"

#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <exception>

#include "db/database.hpp"
#include "db/mission_repository.hpp"
#include "db/schedule_repository.hpp"
#include "robot/common/checks.hpp"
#include "robot/runtime/robot_handle.hpp"

namespace we::server {

namespace {

using mission::UnixSeconds;

class RobotMissionPort final : public MissionPort {
 public:
  explicit RobotMissionPort(const runtime::RobotHandle& robot) : robot_(robot) {
    sub_ = robot_.subscribe_events([this](const runtime::Event& e) {
      // Runs on the robot loop: only note the refusal, keyed by the run key
      // the robot names in it.
      if (e.kind != "mission" || !e.message.starts_with("mission refused: ")) return;
      const auto at = e.message.rfind(" [run ");
      if (at == std::string::npos || e.message.back() != ']') return;
      const std::string key = e.message.substr(at + 6, e.message.size() - at - 7);
      std::lock_guard lock(mutex_);
      refusals_[key] = e.message.substr(17, at - 17);
      if (refusals_.size() > 64) refusals_.erase(refusals_.begin());
    });
  }
  ~RobotMissionPort() override { robot_.unsubscribe(sub_); }

  bool mission_active() override {
    const auto state = robot_.telemetry().mission.state;
    return state != "idle" && state != "completed" && state != "aborted" && state != "failed";
  }
  runtime::CommandResult start(const runtime::StartMission& cmd) override {
    return robot_.post(cmd);
  }
  Fate fate(const std::string& run_key, std::string* why) override {
    {
      std::lock_guard lock(mutex_);
      if (const auto it = refusals_.find(run_key); it != refusals_.end()) {
        if (why) *why = it->second;
        refusals_.erase(it);
        return Fate::kRefused;
      }
    }
    return robot_.telemetry().mission.run_key == run_key ? Fate::kStarted : Fate::kPending;
  }

 private:
  runtime::RobotHandle robot_;
  std::uint64_t sub_ = 0;
  std::mutex mutex_;
  std::map<std::string, std::string> refusals_;
};

UnixSeconds system_now() {
  return std::chrono::duration_cast<std::chrono::seconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

}  // namespace

std::unique_ptr<MissionPort> make_robot_mission_port(const runtime::RobotHandle& robot) {
  return std::make_unique<RobotMissionPort>(robot);
}

std::vector<std::string> ScheduleServiceParams::validate() const {
  std::vector<std::string> errors;
  if (!(tick_s > 0.0 && tick_s <= 60.0))
    common::fail(errors, "tick_s", "must be within (0, 60] s", tick_s);
  if (!(start_timeout_s > 0.0 && std::isfinite(start_timeout_s)))
    common::fail(errors, "start_timeout_s", "must be a positive number of seconds",
                 start_timeout_s);
  if (max_queued == 0) errors.push_back("max_queued: must be at least 1");
  return errors;
}

ScheduleService::ScheduleService(std::filesystem::path db_path, MissionPort& port, Clock clock,
                                 ScheduleServiceParams params)
    : path_(std::move(db_path)),
      port_(port),
      clock_(clock ? std::move(clock) : Clock(system_now)),
      params_(common::validated(params, "scheduler")),
      jobs_(params_.max_queued) {
  open();
}

ScheduleService::~ScheduleService() { stop(); }

void ScheduleService::open() {
  try {
    db_ = std::make_unique<db::Database>(path_);
    open_error_.clear();
  } catch (const db::DbError& e) {
    db_.reset();
    open_error_ = e.what();
    spdlog::error("scheduler: {}", open_error_);
  }
}

void ScheduleService::start() {
  if (started_ || jobs_.closed()) return;
  started_ = true;
  thread_ = std::thread([this] { run(); });
}

void ScheduleService::stop() {
  jobs_.close();
  if (thread_.joinable()) thread_.join();
  run_jobs();  // what was queued before the stop still gets its reply
}

bool ScheduleService::submit(Job job) { return jobs_.push(std::move(job)); }

void ScheduleService::run_jobs() {
  while (auto next = jobs_.pop()) {
    Job& job = *next;
    if (!db_) open();
    if (!db_) {
      job(nullptr, open_error_);
      continue;
    }
    Store store{*db_, clock_(), [this] { reload_ = true; }};
    try {
      job(&store, "");
    } catch (const std::exception& e) {
      // A job replies before it can throw past its reply only by a bug;
      // the service must outlive it.
      spdlog::error("scheduler: a store job failed: {}", e.what());
    }
  }
}

void ScheduleService::run() {
  const auto period = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(params_.tick_s));
  auto next_tick = std::chrono::steady_clock::now();
  for (;;) {
    jobs_.wait_until(next_tick);
    if (jobs_.closed()) return;  // stop() answers what is left
    run_jobs();
    if (std::chrono::steady_clock::now() >= next_tick) {
      try {
        tick();
      } catch (const std::exception& e) {
        // A database that cannot be written (disk full, locked): the
        // occurrence stays due and is tried at the next tick.
        spdlog::error("scheduler: {}", e.what());
        reload_ = true;
      }
      next_tick = std::chrono::steady_clock::now() + period;
    }
  }
}

void ScheduleService::reload() {
  db::ScheduleRepository repo(*db_);
  std::vector<Loaded> loaded;
  for (const auto& row : repo.list()) {
    if (!row.spec.enabled) continue;
    try {
      Loaded l{row.id, mission::ScheduleRule(row.spec), row.last_due_utc_s, std::nullopt};
      l.next = l.rule.next_after(l.last_due);
      loaded.push_back(std::move(l));
    } catch (const std::invalid_argument& e) {
      // A row that no longer compiles (its site moved to a zone this
      // tzdata lacks): it is skipped, loudly, and the others run.
      spdlog::error("scheduler: schedule {} '{}' cannot run: {}", row.id, row.spec.name, e.what());
    }
  }
  schedules_ = std::move(loaded);
  reload_ = false;
}

void ScheduleService::tick() {
  if (!db_) open();
  if (!db_) return;
  if (reload_) reload();
  const UnixSeconds now = clock_();
  db::ScheduleRepository repo(*db_);

  // Requests posted at earlier ticks: started, refused, or given up on.
  for (auto it = pending_.begin(); it != pending_.end();) {
    std::string why;
    const auto fate = port_.fate(it->run_key, &why);
    if (fate == MissionPort::Fate::kPending &&
        static_cast<double>(now - it->posted) < params_.start_timeout_s) {
      ++it;
      continue;
    }
    if (fate == MissionPort::Fate::kStarted) {
      repo.set_firing_outcome(it->firing_id, "started", "");
    } else {
      if (fate == MissionPort::Fate::kPending)
        why = "the robot did not start it within " +
              std::to_string(static_cast<int>(params_.start_timeout_s)) + " s";
      repo.set_firing_outcome(it->firing_id, "refused", why);
      spdlog::warn("scheduler: run {} refused: {}", it->run_key, why);
    }
    it = pending_.erase(it);
  }

  for (auto& s : schedules_) {
    if (!s.next || *s.next > now) continue;
    const auto due = s.rule.due(s.last_due, now);
    if (!due) continue;
    db::FiringRow f;
    f.schedule_id = s.id;
    f.due_utc_s = due->due_utc_s;
    f.missed = due->missed;
    const auto& spec = s.rule.spec();
    std::string missed_text;
    if (due->missed > 0) {
      missed_text = std::to_string(due->missed) +
                    (due->missed >= mission::ScheduleRule::kMaxCounted ? " or more" : "") +
                    " occurrence(s) from " + mission::format_utc(due->first_missed_utc_s) +
                    " missed (the robot was off or the scheduler late beyond " +
                    std::to_string(static_cast<int>(spec.late_grace_s)) + " s)";
    }
    std::optional<runtime::StartMission> start;
    if (!due->run) {
      f.outcome = "skipped_missed";
      f.message = missed_text + "; catch_up: skip";
    } else if (port_.mission_active()) {
      f.outcome = "skipped_active";
      f.message =
          "the previous mission is still running" + (missed_text.empty() ? "" : "; " + missed_text);
    } else if (const auto m = db::MissionRepository(*db_).find(spec.mission_id); !m) {
      f.outcome = "refused";
      f.message = "mission " + std::to_string(spec.mission_id) + " is no longer stored";
    } else {
      f.outcome = "requested";
      f.run_key = "schedule-" + std::to_string(s.id) + "-" + std::to_string(due->due_utc_s);
      f.message = due->catch_up ? "catch-up run for " + missed_text
                                : (missed_text.empty() ? "" : "on time; " + missed_text);
      start = runtime::StartMission{m->spec, f.run_key, s.id};
    }
    // The occurrence is marked dealt with before the robot is asked, so a
    // crash between the two loses this run rather than repeating it.
    f.id = repo.record_firing(f, due->due_utc_s);
    s.last_due = due->due_utc_s;
    s.next = s.rule.next_after(s.last_due);
    spdlog::info("scheduler: '{}' due {} ({}): {}{}", spec.name,
                 mission::format_local(due->due_utc_s, spec.time_zone), f.outcome, f.message,
                 f.run_key.empty() ? "" : " [" + f.run_key + "]");
    if (!start) continue;
    const auto r = port_.start(*start);
    if (!r.accepted) {
      repo.set_firing_outcome(f.id, "refused", r.message);
      continue;
    }
    pending_.push_back({f.id, f.run_key, now});
  }
}

}  // namespace we::server
