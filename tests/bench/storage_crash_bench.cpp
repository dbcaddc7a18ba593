// Scenario runner: the crash-safety test at length. One database file, a
// child process writing poses, events and gas samples through the
// RecordWriter at --rate records/s (default 20,000), SIGKILLed at a seeded
// random moment (20-500 ms after it starts), N times. Prints a table: the file's
// integrity, acknowledged records missing (must be 0), and the loss window
// (records offered but not yet acknowledged when the child died).
// Run: build/bench/storage_crash_bench [--kills N] [--seed S] [--rate R]
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <vector>

#include "tests/db/kill_harness.hpp"

int main(int argc, char** argv) {
  int kills = 200;
  unsigned seed = 1;
  double rate = 20000.0;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (std::strcmp(argv[i], "--kills") == 0)
      kills = std::atoi(argv[i + 1]);
    else if (std::strcmp(argv[i], "--seed") == 0)
      seed = static_cast<unsigned>(std::atoi(argv[i + 1]));
    else if (std::strcmp(argv[i], "--rate") == 0)
      rate = std::atof(argv[i + 1]);
  }
  if (kills < 1 || !(rate > 0.0)) {
    std::fprintf(stderr,
                 "usage: storage_crash_bench [--kills N>=1] [--seed S] [--rate RECORDS_PER_S]\n");
    return 2;
  }
  namespace fs = std::filesystem;
  const auto dir = fs::temp_directory_path() / ("we_crash_bench_" + std::to_string(seed));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const auto path = dir / "crash.db";
  we::db::test_harness::prepare_file(path);
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> delay_us(20000, 500000);
  int intact = 0, ran = 0;
  std::uint64_t missing = 0, acknowledged = 0;
  std::vector<std::uint64_t> windows, unacked_but_stored;
  for (int round = 0; round < kills; ++round) {
    const auto r = we::db::test_harness::kill_round(path, round,
                                                    std::chrono::microseconds(delay_us(rng)), rate);
    ran += r.child_ran ? 1 : 0;
    intact += r.intact ? 1 : 0;
    missing += r.missing;
    acknowledged += r.acknowledged;
    windows.push_back(r.offered - r.acknowledged);
    unacked_but_stored.push_back(r.present_max > r.acknowledged ? r.present_max - r.acknowledged
                                                                : 0);
    if (!r.detail.empty()) std::fprintf(stderr, "round %d:%s\n", round, r.detail.c_str());
  }
  std::sort(windows.begin(), windows.end());
  std::sort(unacked_but_stored.begin(), unacked_but_stored.end());
  const auto file_mb = static_cast<double>(fs::file_size(path)) / 1e6;
  std::printf(
      "| kills | killed mid-write | intact files | acknowledged records | acknowledged missing "
      "| loss window median / max (records) | stored beyond the ack, max |\n");
  std::printf("|---|---|---|---|---|---|---|\n");
  std::printf("| %d | %d | %d | %llu | %llu | %llu / %llu | %llu |\n", kills, ran, intact,
              static_cast<unsigned long long>(acknowledged),
              static_cast<unsigned long long>(missing),
              static_cast<unsigned long long>(windows[windows.size() / 2]),
              static_cast<unsigned long long>(windows.back()),
              static_cast<unsigned long long>(unacked_but_stored.back()));
  std::printf("file after %d kills at %.0f records/s: %.1f MB\n", kills, rate, file_mb);
  fs::remove_all(dir);
  return (intact == kills && ran == kills && missing == 0) ? 0 : 1;
}
