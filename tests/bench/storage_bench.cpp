// Google Benchmark: storage (issue "Storage and datasets"). Targets on this
// 2-core machine: batched inserts >= 200,000 rows/s for poses and for gas
// samples (the latter with synchronous=FULL commits); offer() never blocks
// under a saturated writer (its maximum is reported); exporting 1,000,000
// gas samples to CSV in <= 3 s with flat memory.
// Run: build/bench/storage_bench --benchmark_repetitions=5
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <thread>

#include "db/database.hpp"
#include "db/dataset_export.hpp"
#include "db/migrations.hpp"
#include "db/record_writer.hpp"

namespace {

namespace fs = std::filesystem;
using we::db::Database;

fs::path bench_dir() {
  std::random_device rd;
  const auto dir = fs::temp_directory_path() / ("we_storage_bench_" + std::to_string(rd()));
  fs::create_directories(dir);
  return dir;
}

fs::path fresh_db(const fs::path& dir, const std::string& name) {
  const auto path = dir / name;
  for (const char* suffix : {"", "-wal", "-shm"}) fs::remove(path.string() + suffix);
  Database db(path);
  we::db::migrate(db);
  return path;
}

/// Resident set size now [MB] (/proc/self/statm).
double rss_mb() {
  std::ifstream statm("/proc/self/statm");
  long pages = 0, resident = 0;
  statm >> pages >> resident;
  return static_cast<double>(resident) * static_cast<double>(sysconf(_SC_PAGESIZE)) / 1e6;
}

we::runtime::Record make_record(bool gas, int i) {
  if (gas) {
    we::runtime::GasSampleRecord g;
    g.visit_key = "none";
    g.analyzer = "LI-7810";
    g.t_s = i;
    g.co2_ppm = 420.0 + 0.01 * i;
    g.ch4_ppb = 2000.0;
    g.h2o_ppm = 12000.0;
    g.cell_pressure_pa = 99000.0;
    g.cell_temperature_k = 328.0;
    return g;
  }
  we::runtime::PoseRecord p;
  p.t_s = i;
  p.x = i * 1e-3;
  return p;
}

// 200,000 records offered as fast as the loop can, then flushed: the rows/s
// counter is the writer's end-to-end rate, commits included.
void BM_WriterBatchedInserts(benchmark::State& state) {
  const bool gas = state.range(0) == 1;
  const int n = 200000;
  const auto dir = bench_dir();
  for (auto _ : state) {
    state.PauseTiming();
    const auto path = fresh_db(dir, "insert.db");
    we::db::WriterParams p;
    p.pose_capacity = 4 * n;  // room for all, below the thinning threshold
    p.science_capacity = n;
    we::db::RecordWriter w(path, p);
    state.ResumeTiming();
    for (int i = 0; i < n; ++i) w.offer(make_record(gas, i));
    const bool flushed = w.flush(120.0);
    state.PauseTiming();
    if (!flushed || w.stats().written() != static_cast<std::uint64_t>(n)) {
      state.SkipWithError("records were dropped or not committed");
      break;
    }
    w.stop();
    state.ResumeTiming();
  }
  state.counters["rows_per_s"] =
      benchmark::Counter(static_cast<double>(n), benchmark::Counter::kIsIterationInvariantRate);
  state.SetLabel(gas ? "gas samples, synchronous=FULL" : "poses");
  fs::remove_all(dir);
}
BENCHMARK(BM_WriterBatchedInserts)
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(3);

// The loop's side while the writer cannot keep up: offers of poses and gas
// samples for 2 s as fast as one thread can make them. Reports the largest
// and the 99.9th-percentile time one offer() took.
void BM_OfferUnderASaturatedWriter(benchmark::State& state) {
  const auto dir = bench_dir();
  double worst_s = 0.0;
  double p999_s = 0.0;
  std::uint64_t offers = 0;
  for (auto _ : state) {
    const auto path = fresh_db(dir, "offer.db");
    we::db::WriterParams p;
    p.pose_capacity = 20000;
    we::db::RecordWriter w(path, p);
    std::vector<double> times;
    times.reserve(4000000);
    const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(2);
    int i = 0;
    while (std::chrono::steady_clock::now() < end) {
      const auto t0 = std::chrono::steady_clock::now();
      w.offer(make_record(i % 50 == 0, i));
      times.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      ++i;
    }
    offers += times.size();
    worst_s = std::max(worst_s, *std::max_element(times.begin(), times.end()));
    const auto k = times.size() * 999 / 1000;
    std::nth_element(times.begin(), times.begin() + static_cast<std::ptrdiff_t>(k), times.end());
    p999_s = std::max(p999_s, times[k]);
    w.stop(0.0);
  }
  state.counters["offers"] = static_cast<double>(offers);
  state.counters["max_offer_us"] = worst_s * 1e6;
  state.counters["p999_offer_us"] = p999_s * 1e6;
  fs::remove_all(dir);
}
BENCHMARK(BM_OfferUnderASaturatedWriter)->Unit(benchmark::kMillisecond)->Iterations(1);

/// 1,000,000 gas samples in 3,334 closures of 300 samples (one site, ten rings).
fs::path million_sample_db(const fs::path& dir) {
  const auto path = fresh_db(dir, "million.db");
  Database db(path);
  db.exec(
      "INSERT INTO sites (id, name, datum_lat_deg, datum_lon_deg, datum_alt_m) "
      "VALUES (1, 'bench', 56, 10, 5)");
  for (int r = 0; r < 10; ++r)
    db.exec(
        "INSERT INTO rings (site_id, name, x_m, y_m, lat_deg, lon_deg, collar_height_m, "
        "inner_diameter_m) VALUES (1, 'R" +
        std::to_string(r) + "', 0, 0, 56, 10, 0.05, 0.2)");
  we::db::Transaction tx(db);
  auto run = db.prepare("INSERT INTO runs (id, status, run_key) VALUES (?1, 'completed', ?2)");
  auto visit = db.prepare(
      "INSERT INTO ring_visits (id, run_id, ring_id, started_utc, status, visit_key, "
      "chamber_area_m2, chamber_volume_m3, chamber_pressure_pa, chamber_temperature_k) "
      "VALUES (?1, ?2, ?3, '2026-06-01T00:00:00.000Z', 'done', ?4, 0.0318, 0.004244, 101325, "
      "288.15)");
  auto flux = db.prepare(
      "INSERT INTO fluxes (visit_id, gas, model, flux, flux_units, best, window_start_s, "
      "window_end_s) VALUES (?1, 'co2', 'lm', 1.0, 'umol m-2 s-1', 1, 20, 300)");
  auto sample = db.prepare(
      "INSERT INTO gas_samples (visit_id, analyzer, t_s, wall_utc_s, co2_ppm, ch4_ppb, h2o_ppm, "
      "cell_temperature_k, cell_pressure_pa, diag) VALUES (?1, 'LI-7810', ?2, ?3, ?4, 2000.5, "
      "12000, 328.15, 99000, 0)");
  const int samples = 1000000;
  for (int i = 0; i < samples; ++i) {
    const int v = i / 300 + 1;
    if (i % 300 == 0) {
      run.bind(1, v).bind(2, "run-" + std::to_string(v)).run();
      visit.bind(1, v).bind(2, v).bind(3, v % 10 + 1).bind(4, "run-" + std::to_string(v)).run();
      flux.bind(1, v).run();
    }
    sample.bind(1, v).bind(2, static_cast<double>(i % 300));
    sample.bind(3, 1.78e9 + i).bind(4, 420.0 + 0.05 * (i % 300)).run();
  }
  tx.commit();
  return path;
}

void BM_ExportMillionSamplesCsv(benchmark::State& state) {
  const auto dir = bench_dir();
  const auto path = million_sample_db(dir);
  double growth_mb = 0.0;
  std::uint64_t rows = 0;
  for (auto _ : state) {
    Database db(path, 5000, Database::Mode::kReadOnly);
    std::ofstream out(dir / "samples.csv", std::ios::binary | std::ios::trunc);
    const double before = rss_mb();
    double peak = before;
    const auto s = we::db::export_dataset(
        db, we::db::ExportFormat::kSamplesCsv, {}, out,
        [&](std::uint64_t, std::uint64_t) { peak = std::max(peak, rss_mb()); });
    rows = s.rows;
    growth_mb = std::max(growth_mb, peak - before);
    out.close();
    state.counters["MB_out"] = static_cast<double>(fs::file_size(dir / "samples.csv")) / 1e6;
  }
  if (rows != 1000000) state.SkipWithError("not every sample was exported");
  state.counters["rows_per_s"] =
      benchmark::Counter(static_cast<double>(rows), benchmark::Counter::kIsIterationInvariantRate);
  state.counters["rss_growth_MB"] = growth_mb;
  fs::remove_all(dir);
}
BENCHMARK(BM_ExportMillionSamplesCsv)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);

}  // namespace

BENCHMARK_MAIN();
