#pragma once

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "robot/mission/schedule.hpp"
#include "robot/runtime/types.hpp"
#include "server/api/job_queue.hpp"

namespace we::db {
class Database;
}
namespace we::runtime {
class RobotHandle;
}

namespace we::server {

/// What the scheduler needs of the robot: whether a mission is under way,
/// a way to ask for one, and what became of the ask. RobotMissionPort is
/// the robot's; tests use a fake.
class MissionPort {
 public:
  virtual ~MissionPort() = default;
  /// A mission is running (or paused): a new run would be refused.
  virtual bool mission_active() = 0;
  /// Posts the start; a refusal found at once (validation) is the result.
  virtual runtime::CommandResult start(const runtime::StartMission& cmd) = 0;
  enum class Fate { kPending, kStarted, kRefused };
  /// What became of the start with `run_key`; `why` gets the refusal.
  virtual Fate fate(const std::string& run_key, std::string* why) = 0;
};

/// MissionPort on a RobotHandle: active from telemetry, a start's fate from
/// the run key in telemetry and the robot's "mission refused" events.
std::unique_ptr<MissionPort> make_robot_mission_port(const runtime::RobotHandle& robot);

struct ScheduleServiceParams {
  double tick_s = 1.0;            ///< how often schedules are looked at [s]
  double start_timeout_s = 30.0;  ///< a requested run not started by then is refused [s]
  std::size_t max_queued = 32;    ///< store jobs waiting (the routes answer 503 beyond)
  std::vector<std::string> validate() const;
};

/// The robot's scheduler (DESIGN.md section 6, issue "Missions"): on its own
/// thread with its own read-write connection, it starts the stored missions
/// of the stored schedules when they are due, on the wall clock in each
/// site's time zone, and runs the REST routes' reads and writes of missions
/// and schedules (one writer for them, never an io thread). Every occurrence
/// is a schedule_firings row; a schedule's last occurrence dealt with is
/// stored with it, so a restart neither repeats a run nor forgets one (the
/// missed ones go by the schedule's catch-up policy).
class ScheduleService {
 public:
  using Clock = std::function<mission::UnixSeconds()>;
  /// The service's view of the store, for jobs (on the service thread).
  struct Store {
    db::Database& db;
    mission::UnixSeconds now;
    /// Call after a change to schedules or missions: the schedules are re-read.
    std::function<void()> changed;
  };
  using Job = std::function<void(Store* store, const std::string& error)>;

  /// Opens (and migrates nothing: the App did) `db_path`. `clock` is Unix
  /// time [s]; the system clock when empty.
  ScheduleService(std::filesystem::path db_path, MissionPort& port, Clock clock = {},
                  ScheduleServiceParams params = {});
  ~ScheduleService();
  ScheduleService(const ScheduleService&) = delete;
  ScheduleService& operator=(const ScheduleService&) = delete;

  /// Starts the thread (ticks and jobs). Without it, tests call tick() and
  /// run_jobs() themselves.
  void start();
  /// Runs the jobs already queued, then joins. Idempotent.
  void stop();
  /// False when the queue is full or the service stopped.
  bool submit(Job job);

  /// One look at every schedule at the clock's now (the thread's loop body).
  void tick();
  /// Runs the queued jobs on the caller's thread (tests without start()).
  void run_jobs();
  mission::UnixSeconds now() const { return clock_(); }

 private:
  struct Loaded {
    std::int64_t id = 0;
    mission::ScheduleRule rule;
    mission::UnixSeconds last_due = 0;
    std::optional<mission::UnixSeconds> next;  ///< next_after(last_due), cached
  };
  struct Pending {
    std::int64_t firing_id = 0;
    std::string run_key;
    mission::UnixSeconds posted = 0;
  };
  void open();
  void reload();
  void run();

  std::filesystem::path path_;
  MissionPort& port_;
  Clock clock_;
  ScheduleServiceParams params_;
  std::unique_ptr<db::Database> db_;
  std::string open_error_;
  std::vector<Loaded> schedules_;
  std::vector<Pending> pending_;
  bool reload_ = true;

  JobQueue<Job> jobs_;
  bool started_ = false;
  std::thread thread_;
};

}  // namespace we::server
