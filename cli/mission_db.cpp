#include "cli/mission_db.hpp"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <system_error>
#include <thread>

#include "cli/mission_setup.hpp"
#include "db/database.hpp"
#include "db/migrations.hpp"
#include "db/site_repository.hpp"

namespace we::server {

namespace {

// The writer's file is capped this far above its size at the start (or
// lower, where the configuration caps it lower): the filler of a full disk
// then takes at most this much of the real disk, whatever cap the
// configuration allows [MB].
constexpr double kFaultRoomMb = 64.0;

std::int64_t pragma_int(db::Database& d, const char* sql) {
  auto st = d.prepare(sql);
  st.step();
  return st.column_int(0);
}

std::int64_t count_rows(const std::filesystem::path& path, const char* table) {
  db::Database d(path);
  auto st = d.prepare(std::string("SELECT count(*) FROM ") + table);
  st.step();
  return st.column_int(0);
}

}  // namespace

MissionDb::MissionDb(const std::filesystem::path& path, const site::Site& site,
                     db::WriterParams params, bool disk_full_room)
    : path_(path) {
  double size_mb = 0.0;
  {
    db::Database database(path);
    db::migrate(database);
    db::SiteRepository(database).upsert(site);
    size_mb = static_cast<double>(pragma_int(database, "PRAGMA page_count") *
                                  pragma_int(database, "PRAGMA page_size")) /
              1e6;
  }
  const double room_cap_mb = size_mb + kFaultRoomMb;
  if (disk_full_room && (params.max_size_mb <= 0.0 || params.max_size_mb > room_cap_mb))
    params.max_size_mb = room_cap_mb;
  cap_mb_ = params.max_size_mb;
  writer_ = std::make_unique<db::RecordWriter>(path, params);
}

MissionDb::~MissionDb() {
  try {
    audit();
  } catch (...) {
    // A destructor must not throw; the run's own audit reported any failure.
  }
}

bool MissionDb::offer(runtime::Record record) noexcept {
  const std::size_t kind = record.index();
  const bool ok = writer_->offer(std::move(record));
  (ok ? accepted_ : refused_)[kind].fetch_add(1, std::memory_order_relaxed);
  return ok;
}

std::uint64_t MissionDb::dropped() const { return writer_->stats().dropped(); }

std::string MissionDb::set_disk_full(bool on) {
  // Another connection, without the writer's cap: as another program
  // filling the disk, it may take the file past the cap; the writer then
  // cannot add a page until the filler is dropped and its pages are free.
  if (cap_mb_ <= 0.0) return "the file has no cap to fill up to";
  db::Database other(path_, 30000);
  if (on) {
    other.exec("CREATE TABLE IF NOT EXISTS fault_filler (b BLOB)");
    const std::int64_t page = pragma_int(other, "PRAGMA page_size");
    const auto cap_pages = static_cast<std::int64_t>(cap_mb_ * 1e6 / static_cast<double>(page));
    constexpr std::int64_t kChunk = 4 << 20;
    while (pragma_int(other, "PRAGMA page_count") - pragma_int(other, "PRAGMA freelist_count") <=
           cap_pages)
      other.exec("INSERT INTO fault_filler (b) VALUES (zeroblob(" + std::to_string(kChunk) + "))");
    filled_ = true;
    failed_at_fill_ = writer_->stats().failed_commits;
    return "";
  }
  if (!filled_) return "";
  const auto target = writer_->stats().last_seq;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (std::chrono::steady_clock::now() < deadline) {
    const auto s = writer_->stats();
    if (s.failed_commits > failed_at_fill_ || s.committed_seq >= target) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  const auto failed = writer_->stats().failed_commits - failed_at_fill_;
  other.exec("DROP TABLE IF EXISTS fault_filler");
  filled_ = false;
  return failed > 0 ? ""
                    : "the file had room for every record written while it was full: no commit "
                      "failed";
}

std::string MissionDb::audit() {
  if (audit_) return *audit_;
  if (filled_) set_disk_full(false);
  const bool flushed = writer_->flush(60.0);
  writer_->stop();
  std::string lost;
  auto add = [&](const std::string& s) { lost += (lost.empty() ? "" : "; ") + s; };
  if (!flushed) add("the writer could not commit everything it accepted");
  struct Check {
    db::RecordKind kind;
    const char* table;
  };
  for (const auto& c :
       {Check{db::RecordKind::kGasSample, "gas_samples"}, Check{db::RecordKind::kFlux, "fluxes"},
        Check{db::RecordKind::kEvent, "events"}}) {
    const auto k = static_cast<std::size_t>(c.kind);
    const auto accepted = static_cast<std::int64_t>(accepted_[k].load());
    const auto refused = refused_[k].load();
    const std::int64_t rows = count_rows(path_, c.table);
    if (rows != accepted)
      add(std::string(c.table) + ": " + std::to_string(rows) + " rows for " +
          std::to_string(accepted) + " accepted records");
    if (refused > 0) add(std::string(c.table) + ": " + std::to_string(refused) + " refused");
  }
  audit_ = lost;
  return lost;
}

void attach(MissionDb& db, bench::MissionSimulationOptions& opt) {
  opt.sink = &db;
  opt.external_fault = [&db](sim::FaultKind kind, bool on) {
    return kind == sim::FaultKind::kDiskFull ? db.set_disk_full(on) : std::string();
  };
  opt.audit_records = [&db] { return db.audit(); };
}

TempDbFile::TempDbFile() {
  const auto stamp = std::chrono::steady_clock::now().time_since_epoch().count();
  path = std::filesystem::temp_directory_path() /
         ("wetexplorer-run-" + std::to_string(::getpid()) + "-" + std::to_string(stamp) + ".db");
}

TempDbFile::~TempDbFile() {
  std::error_code ec;
  for (const char* suffix : {"", "-wal", "-shm"})
    std::filesystem::remove(path.string() + suffix, ec);
}

}  // namespace we::server
