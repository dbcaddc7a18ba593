#pragma once

// The crash-safety harness shared by the short ctest and the long benchmark:
// a child process writes poses, events and gas samples through the
// RecordWriter as fast as it can and reports, over a pipe, what it offered
// and what the writer acknowledged as committed; the parent kills it with
// SIGKILL at a random moment, then opens the file and checks that it is
// intact and that every acknowledged record is in it.

#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <string>
#include <thread>

#include "db/database.hpp"
#include "db/migrations.hpp"
#include "db/record_writer.hpp"

namespace we::db::test_harness {

struct KillRound {
  bool child_ran = false;          ///< the child was still writing when it was killed
  bool intact = false;             ///< PRAGMA integrity_check said ok
  std::uint64_t offered = 0;       ///< last sequence number the child reported offering
  std::uint64_t acknowledged = 0;  ///< last committed_seq it reported
  std::uint64_t missing = 0;       ///< acknowledged records not in the file (must be 0)
  std::uint64_t present_max = 0;   ///< highest sequence number in the file
  std::string detail;
};

/// Migrates a new file for the rounds, with indices for the checks (which
/// would otherwise scan tables that grow by about 4 MB per kill).
inline void prepare_file(const std::filesystem::path& db) {
  Database d(db);
  migrate(d);
  d.exec(
      "CREATE INDEX IF NOT EXISTS crash_poses ON poses (source, t_s);"
      "CREATE INDEX IF NOT EXISTS crash_events ON events (kind, t_s);"
      "CREATE INDEX IF NOT EXISTS crash_samples ON gas_samples (analyzer, t_s);");
}

/// Record kinds by sequence number, so the parent knows what each one was.
inline int kind_of(std::uint64_t seq) { return static_cast<int>(seq % 3); }

/// Record number `seq`: its kind by kind_of(), its number in t_s, `tag` in
/// a text column, so the parent can find it.
inline runtime::Record tagged_record(std::uint64_t seq, const std::string& tag) {
  const double t = static_cast<double>(seq);
  switch (kind_of(seq)) {
    case 0: {
      runtime::PoseRecord pose;
      pose.t_s = t;
      pose.source = tag;
      return pose;
    }
    case 1:
      return runtime::EventRecord{{t, runtime::EventLevel::kInfo, tag, "crash test"}};
    default: {
      runtime::GasSampleRecord g;
      g.visit_key = tag;
      g.analyzer = tag;
      g.t_s = t;
      g.co2_ppm = 420.0;
      return g;
    }
  }
}

/// Offers `rate` records per second until it is killed; reports what it
/// offered and what was acknowledged over `fd` every millisecond.
[[noreturn]] inline void child_writes(const std::filesystem::path& db, int round, int fd,
                                      double rate) {
  const std::string tag = "round-" + std::to_string(round);
  try {
    WriterParams p;
    p.flush_interval_s = 0.02;
    RecordWriter w(db, p);
    std::uint64_t expected = 1;
    const auto start = std::chrono::steady_clock::now();
    auto last_report = start;
    while (true) {
      const double due =
          rate * std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      if (static_cast<double>(expected) > due + 1.0) {
        std::this_thread::sleep_for(std::chrono::microseconds(100));
      } else if (const std::uint64_t got = w.offer_seq(tagged_record(expected, tag)); got == 0) {
        std::this_thread::sleep_for(std::chrono::microseconds(50));  // thinned or full: again
      } else if (got != expected) {
        ::_exit(3);
      } else {
        ++expected;
      }
      const auto now = std::chrono::steady_clock::now();
      if (now - last_report >= std::chrono::milliseconds(1)) {
        const std::uint64_t msg[2] = {expected - 1, w.stats().committed_seq};
        if (::write(fd, msg, sizeof msg) != static_cast<ssize_t>(sizeof msg)) ::_exit(4);
        last_report = now;
      }
    }
  } catch (...) {
    ::_exit(2);
  }
}

/// Reads one whole report (offered, acknowledged) into `r`; false at the end
/// of the pipe or on a report cut short by the kill.
inline bool read_report(int fd, KillRound& r) {
  std::uint64_t msg[2];
  char* bytes = reinterpret_cast<char*>(msg);
  std::size_t have = 0;
  while (have < sizeof msg) {
    const ssize_t n = ::read(fd, bytes + have, sizeof msg - have);
    if (n <= 0) return false;
    have += static_cast<std::size_t>(n);
  }
  r.offered = msg[0];
  r.acknowledged = msg[1];
  return true;
}

/// One child writing `rate` records/s, killed after `delay`; the file must
/// have been made by prepare_file().
inline KillRound kill_round(const std::filesystem::path& db, int round,
                            std::chrono::microseconds delay, double rate) {
  KillRound r;
  int fds[2];
  if (::pipe(fds) != 0) {
    r.detail = "pipe failed";
    return r;
  }
  const pid_t child = ::fork();
  if (child < 0) {
    r.detail = "fork failed";
    return r;
  }
  if (child == 0) {
    ::close(fds[0]);
    child_writes(db, round, fds[1], rate);
  }
  ::close(fds[1]);
  // The delay counts from the child's first report (its writer is running),
  // so a slow start (a sanitizer build, a loaded machine) does not turn every
  // round into a kill before the first commit.
  pollfd first{fds[0], POLLIN, 0};
  if (::poll(&first, 1, 20000) == 1) read_report(fds[0], r);
  std::this_thread::sleep_for(delay);
  ::kill(child, SIGKILL);
  int status = 0;
  ::waitpid(child, &status, 0);
  r.child_ran = WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL;
  if (!r.child_ran) r.detail = "the child ended by itself, status " + std::to_string(status);
  while (read_report(fds[0], r)) {
  }
  ::close(fds[0]);

  Database d(db);
  {
    auto check = d.prepare("PRAGMA integrity_check");
    check.step();
    r.intact = check.column_text(0) == "ok";
    if (!r.intact) r.detail += " integrity_check: " + check.column_text(0);
  }
  const std::string tag = "round-" + std::to_string(round);
  const char* tables[3][2] = {{"poses", "source"}, {"events", "kind"}, {"gas_samples", "analyzer"}};
  for (int k = 0; k < 3; ++k) {
    const std::string where =
        std::string(" FROM ") + tables[k][0] + " WHERE " + tables[k][1] + " = ?1 AND t_s <= ?2";
    auto st = d.prepare("SELECT count(DISTINCT t_s), count(*)" + where);
    st.bind(1, tag).bind(2, static_cast<double>(r.acknowledged));
    st.step();
    // Sequence numbers 1..acknowledged of this kind.
    const std::uint64_t a = r.acknowledged;
    const std::uint64_t expected =
        a / 3 + (k != 0 && a % 3 >= static_cast<std::uint64_t>(k) ? 1 : 0);
    const auto distinct = static_cast<std::uint64_t>(st.column_int(0));
    if (distinct < expected) r.missing += expected - distinct;
    if (st.column_int(1) != st.column_int(0))
      r.detail += std::string(" duplicates in ") + tables[k][0];
    auto top = d.prepare(std::string("SELECT coalesce(max(t_s), 0) FROM ") + tables[k][0] +
                         " WHERE " + tables[k][1] + " = ?1");
    top.bind(1, tag);
    top.step();
    r.present_max = std::max(r.present_max, static_cast<std::uint64_t>(top.column_double(0)));
  }
  return r;
}

}  // namespace we::db::test_harness
