#include "db/history_repository.hpp"

#include <gtest/gtest.h>

#include <set>

#include "tests/db/history_fixture.hpp"

namespace we::db {
namespace {

using fixtures::HistoryFixture;

TEST(HistoryRepository, RunsComeBackWithTheirVisitCountsAndFilters) {
  HistoryFixture fx;
  Database db(fx.path);
  HistoryRepository h(db);
  const auto all = h.runs({});
  ASSERT_EQ(all.rows.size(), 2u);
  EXPECT_FALSE(all.next_after);
  EXPECT_EQ(all.rows[0].run_key, "run-1");
  EXPECT_EQ(all.rows[0].status, "completed");
  EXPECT_EQ(all.rows[0].visits, 1);
  EXPECT_FALSE(all.rows[0].ended_utc.empty());
  HistoryQuery ring_b;
  ring_b.ring = "B";
  const auto b = h.runs(ring_b);
  ASSERT_EQ(b.rows.size(), 1u);
  EXPECT_EQ(b.rows[0].run_key, "run-2");
  const auto one = h.run(b.rows[0].id);
  ASSERT_TRUE(one);
  EXPECT_EQ(one->run_key, "run-2");
  EXPECT_FALSE(h.run(12345));
  HistoryQuery future;
  future.from_unix_s = static_cast<double>(std::time(nullptr)) + 3600;
  EXPECT_TRUE(h.runs(future).rows.empty());
}

// Keyset pages: walking them with next_after visits every row exactly
// once, in id order, with no page larger than asked.
TEST(HistoryRepository, KeysetPagesCoverEveryRowOnce) {
  HistoryFixture fx;
  Database db(fx.path);
  HistoryRepository h(db);
  HistoryQuery q;
  q.limit = 7;
  std::set<std::int64_t> seen;
  std::int64_t last = 0;
  int pages = 0;
  while (true) {
    const auto page = h.gas_samples(q);
    ++pages;
    EXPECT_LE(page.rows.size(), 7u);
    for (const auto& g : page.rows) {
      EXPECT_GT(g.id, last);
      last = g.id;
      EXPECT_TRUE(seen.insert(g.id).second);
    }
    if (!page.next_after) break;
    EXPECT_EQ(*page.next_after, page.rows.back().id);
    q.after_id = *page.next_after;
  }
  EXPECT_EQ(seen.size(), 1200u);
  EXPECT_EQ(pages, 1200 / 7 + 1);
  q = {};
  q.limit = 6;
  const auto first = h.fluxes(q);
  EXPECT_EQ(first.rows.size(), 6u);
  ASSERT_TRUE(first.next_after);
  q.after_id = *first.next_after;
  const auto second = h.fluxes(q);
  EXPECT_EQ(second.rows.size(), 6u);
  EXPECT_FALSE(second.next_after);  // exactly 12: no empty third page promised
}

TEST(HistoryRepository, FluxesAndSamplesAreTypedRowsOfTheirVisit) {
  HistoryFixture fx;
  Database db(fx.path);
  HistoryRepository h(db);
  HistoryQuery a;
  a.ring = "A";
  const auto visits = h.visits(a);
  ASSERT_EQ(visits.rows.size(), 1u);
  const auto& v = visits.rows[0];
  EXPECT_EQ(v.key, "run-1-A");
  EXPECT_EQ(v.status, "done");
  EXPECT_NEAR(*v.area_m2, 0.0318, 1e-12);
  EXPECT_NEAR(*v.lon_deg, 10.0, 0.001);
  EXPECT_EQ(*v.window_start_s, 20.0);
  const auto fluxes = h.fluxes_of(v.id);
  ASSERT_EQ(fluxes.size(), 6u);
  for (const auto& f : fluxes) {
    EXPECT_EQ(f.visit_id, v.id);
    EXPECT_EQ(f.best, f.model == "lm");
    EXPECT_EQ(f.p_value.has_value(), f.model == "lm");  // HM has no slope test: NULL
    EXPECT_DOUBLE_EQ(*f.flux, f.model == "lm" ? 0.5 : 0.55);
  }
  HistoryQuery samples = a;
  samples.limit = HistoryQuery::kMaxPage;
  const auto page = h.gas_samples(samples);
  ASSERT_EQ(page.rows.size(), 600u);
  for (const auto& g : page.rows) {
    EXPECT_EQ(g.visit_id, v.id);
    EXPECT_EQ(g.co2_ppm.has_value(), g.analyzer == "LI-7810");
  }
  EXPECT_THROW(h.gas_samples([] {
    HistoryQuery q;
    q.limit = HistoryQuery::kMaxPage + 1;
    return q;
  }()),
               std::invalid_argument);
}

TEST(HistoryRepository, EventsSinceASequenceNumber) {
  HistoryFixture fx;
  Database db(fx.path);
  HistoryRepository h(db);
  const auto all = h.events(0, 100);
  ASSERT_EQ(all.rows.size(), 2u);
  const auto later = h.events(all.rows[0].id, 100);
  ASSERT_EQ(later.rows.size(), 1u);
  EXPECT_EQ(later.rows[0].id, all.rows[1].id);
  EXPECT_EQ(later.rows[0].kind, "sampling");
  EXPECT_TRUE(h.events(all.rows[1].id, 100).rows.empty());
}

}  // namespace
}  // namespace we::db
